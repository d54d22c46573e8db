"""``morsim`` command line: ``morsim run scene.py`` (also ``python3 -m morsim run``).

``morsim run`` prints, on stdout and flushed, the lines MORSE's test harness
waits for (reference §6.1):

* ``PID: <pid>`` first;
* ``PORTS: service=<port>[ sync=<port>]``, the ports actually bound (a
  morsim addition: a busy port moves to the next free one);
* ``SCENE INITIALIZED`` once the world has started and every port listens;
* ``EXITING SIMULATION`` when the world has stopped (``simulation quit``,
  SIGINT or SIGTERM);
* a line starting with ``[ERROR][MORSE]`` before exiting with status 1 on a
  fatal error (an exception in the builder script, a scene the library
  rejects, busy ports...).

The C loop runs in a worker thread (``morsim_world_run`` releases the GIL);
the main thread only waits and handles signals, calling
``morsim_world_stop_async``. A second signal exits at once (status 130).
"""

import argparse
import json
import logging
import os
import random
import runpy
import signal
import sys
import threading
import traceback

from . import __version__

LOG_LEVELS = ["error", "warning", "info", "debug"]


def _say(line):
    sys.stdout.write(line + "\n")
    sys.stdout.flush()


class Fatal(Exception):
    """A fatal error: reported as one [ERROR][MORSE] line."""


def _setup_logging(level):
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter("[morsim][%(levelname)s] %(name)s: %(message)s"))
    root = logging.getLogger("morsim")
    root.handlers[:] = [handler]
    root.setLevel(getattr(logging, level.upper()))
    root.propagate = False


def build_scene(path, script_args=()):
    """Run a builder script (or read a .json scene) and return the scene
    document. Raises Fatal with a one-line reason."""
    if path.endswith(".json"):
        try:
            with open(path, encoding="utf-8") as f:
                scene = json.load(f)
        except (OSError, ValueError) as e:
            raise Fatal("cannot read scene %s: %s" % (path, e)) from e
        return scene
    from . import builder

    builder.reset_scene()
    if not os.path.isfile(path):
        raise Fatal("no such scene script: %s" % path)
    saved_argv, saved_path = sys.argv[:], sys.path[:]
    sys.argv = [path] + list(script_args)
    sys.path.insert(0, os.path.dirname(os.path.abspath(path)))
    try:
        namespace = runpy.run_path(path, run_name="__main__")
    except SystemExit as e:
        if e.code not in (None, 0):
            raise Fatal("the builder script exited with status %r" % (e.code,)) from e
        namespace = {}
    except BaseException as e:
        traceback.print_exc(file=sys.stderr)
        raise Fatal("builder script %s failed: %s: %s" % (path, type(e).__name__, e)) from e
    finally:
        sys.argv, sys.path[:] = saved_argv, saved_path
    env = builder.current_environment()
    if env is None:
        raise Fatal("the builder script %s created no Environment (add env = Environment('empty'))"
                    % path)
    try:
        env.name_from_namespace(namespace)
        return env.scene()
    except Exception as e:
        raise Fatal("%s: %s" % (type(e).__name__, e)) from e


class Runner:
    """Serves one scene: the world lives in a worker thread from creation to
    free; the main thread waits and forwards signals."""

    def __init__(self, scene, args):
        self.scene = scene
        self.args = args
        self.world = None
        self.started = threading.Event()
        self.error = None
        self.stop_requested = False
        self.signals = 0
        self.ports = {}
        self._lock = threading.Lock()

    def _configure(self, world):
        a = self.args
        if a.log_level:
            world.set_log_level(a.log_level)
        world.load_scene(json.dumps(self.scene))
        if a.fast:
            world.set_time_strategy("fast")
        if a.time_scale is not None:
            world.set_time_scale(a.time_scale)
        if a.bind:
            world.set_bind_address(a.bind)
        if a.port is not None:
            world.set_service_port(a.port)
        if a.seed is not None:
            try:
                world.set_seed(a.seed)
            except AttributeError as e:  # a library older than the bindings
                logging.getLogger("morsim").warning("--seed: %s; only Python's random "
                                                    "module is seeded", e)

    def _worker(self):
        from .world import World

        world = None
        try:
            world = World()
            self._configure(world)
            world.start()
            self.ports = {"service": world.service_port}
            try:
                self.ports["sync"] = world.sync_port
            except Exception:  # time-sync off
                pass
            with self._lock:
                self.world = world
                stop = self.stop_requested
            self.started.set()
            if not stop:
                world.run()
        except BaseException as e:  # reported by the main thread
            self.error = e
        finally:
            with self._lock:
                self.world = None
            if world is not None:
                world.close()
            self.started.set()

    def _on_signal(self, signum, frame):
        self.signals += 1
        if self.signals > 1:
            _say("[morsim] second signal: exiting now")
            os._exit(130)
        with self._lock:
            self.stop_requested = True
            world = self.world
        if world is not None:
            world.stop_async()

    def run(self):
        for s in (signal.SIGINT, signal.SIGTERM):
            signal.signal(s, self._on_signal)
        t = threading.Thread(target=self._worker, name="morsim-world", daemon=True)
        t.start()
        while not self.started.wait(0.2):
            pass
        if self.error is not None:
            t.join()
            raise Fatal(_describe(self.error))
        if not t.is_alive() and self.error is None and self.stop_requested:
            _say("EXITING SIMULATION")
            return 0
        _say("PORTS: " + " ".join("%s=%d" % kv for kv in sorted(self.ports.items())))
        _say("SCENE INITIALIZED")
        while t.is_alive():
            t.join(0.2)
        if self.error is not None:
            raise Fatal(_describe(self.error))
        _say("EXITING SIMULATION")
        return 0


def _describe(e):
    return "%s: %s" % (type(e).__name__, e)


def cmd_run(args):
    _say("PID: %d" % os.getpid())
    _setup_logging(args.log_level or "info")
    if args.seed is not None:
        random.seed(args.seed)
    try:
        from . import _lib

        _lib.load()
        scene = build_scene(args.scene, args.script_args)
        return Runner(scene, args).run()
    except Fatal as e:
        _say("[ERROR][MORSE] %s" % e)
        return 1
    except Exception as e:  # e.g. the library cannot be loaded
        _say("[ERROR][MORSE] %s" % _describe(e))
        return 1


def cmd_export(args):
    _setup_logging(args.log_level or "warning")
    try:
        scene = build_scene(args.scene, args.script_args)
    except Fatal as e:
        sys.stderr.write("[ERROR][MORSE] %s\n" % e)
        return 1
    except Exception as e:
        sys.stderr.write("[ERROR][MORSE] %s\n" % _describe(e))
        return 1
    text = json.dumps(scene, indent=2) + "\n"
    if args.output and args.output != "-":
        with open(args.output, "w", encoding="utf-8") as f:
            f.write(text)
    else:
        sys.stdout.write(text)
    return 0


def cmd_types(args):
    from . import _lib

    lib = _lib.load()
    for name, kind in lib.registered_types():
        print("%-8s %s" % (kind, name))
    return 0


def _port(text):
    v = int(text)
    if not 0 <= v <= 65535:
        raise argparse.ArgumentTypeError("port out of range: %s" % text)
    return v


def _positive(text):
    v = float(text)
    if not v > 0:
        raise argparse.ArgumentTypeError("must be positive: %s" % text)
    return v


def make_parser():
    p = argparse.ArgumentParser(prog="morsim", description="Run MORSE builder scenes on morsim.")
    p.add_argument("--version", action="version", version="morsim %s" % __version__)
    sub = p.add_subparsers(dest="command", required=True)

    r = sub.add_parser("run", help="run a builder script (or a .json scene) and serve it",
                       usage="morsim run [options] SCENE [-- SCRIPT_ARGS...]",
                       description="Run a MORSE-style builder script (or a scene .json) and "
                                   "serve it until `simulation quit`, SIGINT or SIGTERM. "
                                   "Arguments after `--` become the script's sys.argv[1:]. "
                                   "Options override what the script configured.")
    r.add_argument("scene", help="builder script (.py) or scene document (.json)")
    r.add_argument("--fast", action="store_true",
                   help="run ticks as fast as possible (MORSE's FixedSimulationStep)")
    r.add_argument("--time-scale", type=_positive, metavar="X",
                   help="simulated seconds per real second when pacing to real time")
    r.add_argument("--bind", metavar="ADDR", help="address every port binds to (default 127.0.0.1)")
    r.add_argument("--port", type=_port, metavar="N",
                   help="first service port tried (default 4000; 0: any free port)")
    r.add_argument("--log-level", choices=LOG_LEVELS, help="log level (default info)")
    r.add_argument("--seed", type=int, metavar="N",
                   help="seed the simulation (morsim_world_set_seed) and Python's random "
                        "module before the script runs")
    r.set_defaults(func=cmd_run)

    e = sub.add_parser("export", help="write the scene document of a builder script")
    e.add_argument("scene")
    e.add_argument("-o", "--output", help="output file (default stdout)")
    e.add_argument("--log-level", choices=LOG_LEVELS)
    e.set_defaults(func=cmd_export)

    t = sub.add_parser("types", help="list the component types the library implements")
    t.set_defaults(func=cmd_types)
    return p


def main(argv=None):
    """``morsim <command> [options] SCENE [-- script arguments]``."""
    argv = list(sys.argv[1:] if argv is None else argv)
    script_args = []
    if "--" in argv:
        i = argv.index("--")
        argv, script_args = argv[:i], argv[i + 1:]
    args = make_parser().parse_args(argv)
    args.script_args = script_args
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
