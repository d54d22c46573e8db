"""``morsim`` command line: ``morsim run scene.py`` (also ``python3 -m morsim run``).

What ``morsim run`` prints (the lines MORSE's test harness waits for,
reference §6.1) and its exit statuses are documented in doc/python.md
("``morsim run``"), the EXIT STATUS of doc/morsim.1 says the same, and the
EXIT_* constants below are those statuses (test_cli checks all three agree).

How: SIGINT and SIGTERM are handled from the ``PID:`` line on by one
:class:`Signals`. While the builder script runs, the first one raises
:class:`Interrupted` in it; while the world is served, it stops the world;
a second one exits at once. The C loop runs in a worker thread
(``morsim_world_run`` releases the GIL); the main thread only waits and
handles signals, calling ``morsim_world_stop_async``. Non-daemon threads the
script leaves running get THREAD_GRACE_S once the world has stopped; then the
process exits without them, with a warning naming them.
"""

import argparse
import atexit
import json
import logging
import os
import random
import runpy
import signal
import sys
import threading
import time
import traceback

from . import __version__

LOG_LEVELS = ["error", "warning", "info", "debug"]

# Exit statuses of `morsim run` (doc/python.md lists them with their lines).
EXIT_OK = 0  # `simulation quit`, or a first signal while serving
EXIT_FATAL = 1  # one [ERROR][MORSE] line
EXIT_SIGNAL_BASE = 128  # + the signal number: a signal before the world served
EXIT_SECOND_SIGNAL = 130  # a second signal, at any time

# How long threads left by the script may run on once the world has stopped.
THREAD_GRACE_S = 1.0

_error_said = False


def _say(line):
    sys.stdout.write(line + "\n")
    sys.stdout.flush()


def _say_error(reason, from_signal_handler=False):
    """The [ERROR][MORSE] line; a run prints at most one."""
    global _error_said
    if _error_said:
        return
    _error_said = True
    line = "[ERROR][MORSE] %s" % reason
    if not from_signal_handler:
        _say(line)
        return
    # The handler may have interrupted a print: write past sys.stdout's
    # buffer, after whatever it holds.
    try:
        sys.stdout.flush()
    except Exception:
        pass
    os.write(1, (line + "\n").encode())


def _exit_now(status):
    """Leave without unwinding (no thread joins, no atexit), output flushed."""
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except Exception:  # e.g. a closed pipe: nothing more to say
            pass
    os._exit(status)


class Fatal(Exception):
    """A fatal error: reported as one [ERROR][MORSE] line."""


class Interrupted(BaseException):
    """Raised in the builder script by the first SIGINT or SIGTERM. A
    BaseException, so that a script's ``except Exception`` lets it through."""

    def __init__(self, signum):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


class Signals:
    """SIGINT and SIGTERM for a whole `morsim run`. The first signal calls
    ``on_first`` if set (the Runner stops the world), else raises
    :class:`Interrupted` if ``interrupting`` (the script is running), else is
    only recorded. The second exits at once."""

    def __init__(self):
        self.count = 0
        self.first = None
        self.on_first = None
        self.interrupting = True

    def install(self):
        for s in (signal.SIGINT, signal.SIGTERM):
            signal.signal(s, self._handle)

    def _handle(self, signum, frame):
        self.count += 1
        if self.count > 1:
            _say_error("second signal (%s): exiting at once" % signal.Signals(signum).name,
                       from_signal_handler=True)
            _exit_now(EXIT_SECOND_SIGNAL)
        self.first = signum
        if self.on_first is not None:
            self.on_first()
        elif self.interrupting:
            raise Interrupted(signum)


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
    except Interrupted:
        raise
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
    free; the main thread waits and turns the first signal into a stop."""

    def __init__(self, scene, args):
        self.scene = scene
        self.args = args
        self.world = None
        self.started = threading.Event()
        self.error = None
        self.stop_requested = False
        self.ports = {}
        self._lock = threading.Lock()

    def _configure(self, world):
        a = self.args
        if a.log_level:
            world.set_log_level(a.log_level)
        world.load_scene(json.dumps(self.scene))
        if a.fast:
            world.set_time_strategy("fast")
        if a.unthrottled:
            world.set_time_strategy("unthrottled")
        if a.kinematic:
            world.set_kinematic(True)
        if a.time_scale is not None:
            world.set_time_scale(a.time_scale)
        if a.bind:
            world.set_bind_address(a.bind)
        if a.port is not None:
            world.set_service_port(a.port)
        if a.view is not None:
            world.set_view_port(a.view)
        if a.record:
            world.record(a.record, a.record_compression)
            if sys.stderr.isatty():  # a status line, as morsim-server shows
                def progress(sim_time, _ticks, rtf, recorded, path=a.record):
                    sys.stderr.write("\r\033[Krecording %s: %.1f s simulated, %.2fx real time, "
                                     "%d messages" % (path, sim_time, rtf, recorded))
                    sys.stderr.flush()
                world.set_progress_callback(progress, 1.0)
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
            if self.args.view is not None:
                self.ports["view"] = world.view_port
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

    def stop(self):
        """Ask the world to stop (from the main thread's signal handler)."""
        with self._lock:
            self.stop_requested = True
            world = self.world
        if world is not None:
            world.stop_async()

    def run(self, signals):
        signals.on_first = self.stop
        t = threading.Thread(target=self._worker, name="morsim-world", daemon=True)
        t.start()
        while not self.started.wait(0.2):
            pass
        if self.error is not None:
            t.join()
            raise Fatal(_describe(self.error))
        if not t.is_alive() and self.error is None and self.stop_requested:
            _say("EXITING SIMULATION")
            return EXIT_OK
        _say("PORTS: " + " ".join("%s=%d" % kv for kv in sorted(self.ports.items())))
        _say("SCENE INITIALIZED")
        while t.is_alive():
            t.join(0.2)
        if self.error is not None:
            raise Fatal(_describe(self.error))
        _say("EXITING SIMULATION")
        return EXIT_OK


def _describe(e):
    return "%s: %s" % (type(e).__name__, e)


def _leftover_threads():
    return [t for t in threading.enumerate()
            if t is not threading.main_thread() and not t.daemon and t.is_alive()]


def _finish(status, signals):
    """Exit with `status`. Python's own exit would wait forever for non-daemon
    threads the script left running, and would reset the signal handlers to
    their defaults while it tears down (a late second signal then killed the
    process: status -2 or -15). So: leftover threads get THREAD_GRACE_S (or
    until a signal), then are named in a warning and abandoned; the atexit
    functions run with our handlers still in place; then the process exits."""
    threads = _leftover_threads()
    seen = signals.count
    deadline = time.monotonic() + THREAD_GRACE_S
    while threads and signals.count == seen and time.monotonic() < deadline:
        threads[0].join(min(0.05, max(0.0, deadline - time.monotonic())))
        threads = _leftover_threads()
    if threads:
        logging.getLogger("morsim").warning(
            "the builder script left %s running; exiting without waiting for %s",
            ", ".join("thread %r" % t.name for t in threads),
            "them" if len(threads) > 1 else "it")
    atexit._run_exitfuncs()
    _exit_now(status)


def _run(args, signals):
    from . import _lib

    _lib.load()
    scene = build_scene(args.scene, args.script_args)
    signals.install()  # again: the script may have installed its own handlers
    if signals.first is not None:  # the script caught the Interrupted and went on
        raise Interrupted(signals.first)
    return Runner(scene, args).run(signals)


def cmd_run(args):
    """Serves the scene, then exits the process (see _finish): never returns."""
    signals = Signals()
    signals.install()  # before the PID line: from then on a signal has its status
    _say("PID: %d" % os.getpid())
    _setup_logging(args.log_level or "info")
    if args.seed is not None:
        random.seed(args.seed)
    try:
        try:
            status = _run(args, signals)
        finally:
            signals.interrupting = False
            if signals.on_first is not None:
                signals.on_first = lambda: None  # the world has stopped
    except Interrupted as e:
        _say_error("interrupted by %s before the simulation started" % e)
        status = EXIT_SIGNAL_BASE + e.signum
    except Fatal as e:
        _say_error(str(e))
        status = EXIT_FATAL
    except Exception as e:  # e.g. the library cannot be loaded
        _say_error(_describe(e))
        status = EXIT_FATAL
    _finish(status, signals)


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


def cmd_components(args):
    """The library's catalogue (morsim_types_json): a summary, the JSON, or
    the Markdown of doc/components.md."""
    from . import _lib, catalogue

    try:
        doc = _lib.load().types_catalogue()
    except Exception as e:  # e.g. the library cannot be loaded
        sys.stderr.write("[ERROR][MORSE] %s\n" % _describe(e))
        return 1
    if args.json:
        sys.stdout.write(json.dumps(doc, indent=2) + "\n")
    elif args.markdown:
        sys.stdout.write(catalogue.markdown(doc))
    else:
        sys.stdout.write(catalogue.summary(doc))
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
                                   "Options override what the script configured.",
                       epilog="Output lines and exit statuses: morsim(1), doc/python.md.")
    r.add_argument("scene", help="builder script (.py) or scene document (.json)")
    pacing = r.add_mutually_exclusive_group()
    pacing.add_argument("--fast", action="store_true",
                        help="MORSE's Fixed Simulation Step: every tick advances exactly "
                             "1/rate, paced to wall time times the time scale")
    pacing.add_argument("--unthrottled", action="store_true",
                        help="fixed steps with no pacing; not a MORSE mode: as fast as the "
                             "CPU allows, for batch runs and benchmarks")
    r.add_argument("--kinematic", action="store_true",
                   help="every ground robot kinematic: its drive integrated on the ground plane, "
                   "no rigid-body solve (not a MORSE mode; doc/scene-format.md)")
    r.add_argument("--time-scale", type=_positive, metavar="X",
                   help="simulated seconds per real second (ignored by --unthrottled)")
    r.add_argument("--bind", metavar="ADDR", help="address every port binds to (default 127.0.0.1)")
    r.add_argument("--port", type=_port, metavar="N",
                   help="first service port tried (default 4000; 0: any free port)")
    r.add_argument("--view", type=_port, nargs="?", const=8765, metavar="PORT",
                   help="serve the live view for Foxglove and Lichtblick (Foxglove WebSocket "
                        "protocol, ws://ADDR:PORT; default 8765; 0: any free port)")
    r.add_argument("--record", metavar="FILE.mcap",
                   help="record the run to MCAP (doc/recording.md; `morsim replay` plays it)")
    r.add_argument("--record-compression", choices=["zstd", "lz4", "none"],
                   help="the recording's chunk compression (default zstd)")
    r.add_argument("--log-level", choices=LOG_LEVELS, help="log level (default info)")
    r.add_argument("--seed", type=int, metavar="N",
                   help="seed the simulation (morsim_world_set_seed) and Python's random "
                        "module before the script runs")
    r.set_defaults(func=cmd_run)

    from . import replay as _replay  # argparse only; the mcap package is imported lazily
    _replay.add_parser(sub)

    e = sub.add_parser("export", help="write the scene document of a builder script")
    e.add_argument("scene")
    e.add_argument("-o", "--output", help="output file (default stdout)")
    e.add_argument("--log-level", choices=LOG_LEVELS)
    e.set_defaults(func=cmd_export)

    t = sub.add_parser("types", help="list the component types the library implements")
    t.set_defaults(func=cmd_types)

    c = sub.add_parser("components", help="describe every type the library implements",
                       description="The library's catalogue (morsim_types_json): fields, "
                                   "properties, services and robot bodies of every type.")
    form = c.add_mutually_exclusive_group()
    form.add_argument("--json", action="store_true", help="the library's JSON, indented")
    form.add_argument("--markdown", action="store_true",
                      help="Markdown, as doc/components.md is generated")
    c.set_defaults(func=cmd_components)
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
