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
        _configure_cluster(world, a)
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


def _configure_cluster(world, a):
    """`morsim run`'s cluster options (doc/cluster.md), after the scene so
    that they win over its "cluster" block, as morsim-server's do."""
    if a.node is not None:
        world.set_cluster_node(a.node)
    if a.cluster_domain is not None:
        world.set_cluster_domain(a.cluster_domain)
    if a.cluster_interface is not None:
        world.set_cluster_interfaces(a.cluster_interface)
    if a.cluster_time is not None:
        world.set_cluster_time(*a.cluster_time)
    if a.cluster_lease is not None:
        world.set_cluster_lease(a.cluster_lease)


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


# ------------------------------------------------------------ morsim cluster

# Node i of `morsim cluster` serves on BASE + i * CLUSTER_PORT_STEP (a
# server moves up to 10 ports on when its port is taken).
CLUSTER_PORT_STEP = 20
CLUSTER_DEFAULT_BASE = 4000
# After the first SIGINT/SIGTERM, or after one node failed, the others get
# this long to stop before they are killed.
CLUSTER_STOP_GRACE_S = 10.0


def find_server():
    """morsim-server, as the tests find it: $MORSIM_SERVER, else PATH, else
    the build tree ($MORSIM_BUILD_DIR, or the newest build*/ of the
    checkout these bindings are in). Raises Fatal."""
    import glob
    import shutil

    env = os.environ.get("MORSIM_SERVER")
    if env:
        if os.access(env, os.X_OK):
            return env
        raise Fatal("MORSIM_SERVER=%s is not an executable file" % env)
    found = shutil.which("morsim-server")
    if found:
        return found
    candidates = []
    build = os.environ.get("MORSIM_BUILD_DIR")
    if build:
        candidates.append(os.path.join(build, "tools", "morsim-server"))
    repo = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(
        os.path.abspath(__file__)))))
    candidates += sorted(glob.glob(os.path.join(repo, "build*", "tools", "morsim-server")),
                         key=os.path.getmtime, reverse=True)
    for c in candidates:
        if os.access(c, os.X_OK):
            return c
    raise Fatal("morsim-server not found: set MORSIM_SERVER, put it on PATH, or build it")


def _die_with_parent():
    """A preexec_fn for a node's process: SIGTERM when the launcher dies
    (Linux's PR_SET_PDEATHSIG), or None where there is no prctl. Looked up
    here, in the launcher: the child only calls it."""
    try:
        import ctypes

        prctl = ctypes.CDLL(None, use_errno=True).prctl
    except (OSError, AttributeError):  # not Linux: the launcher's own handlers still stop them
        return None
    return lambda: prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG


class ClusterLauncher:
    """One morsim-server per node on this machine; their output, a line at a
    time, prefixed with the node's name; SIGINT and SIGTERM forwarded to
    all; when one fails (a non-zero status, or killed by a signal it was
    not sent), the others are stopped and the launch fails."""

    def __init__(self, server, scene_path, nodes, base, flags, extra, out=None):
        self.server = server
        self.scene_path = scene_path
        self.nodes = nodes
        self.base = base
        self.flags = flags
        self.extra = extra
        self.out = out or sys.stdout
        self.procs = []
        self.readers = []
        self.lock = threading.Lock()
        self.stopping_since = None
        self.failed = None
        self.signals = []  # received, not yet reported

    def say(self, prefix, text):
        with self.lock:
            try:
                self.out.write("[%s] %s\n" % (prefix, text))
                self.out.flush()
            except (OSError, ValueError):  # our own stdout closed: keep the nodes running
                pass

    def command(self, i, node):
        return ([self.server, "--scene", self.scene_path, "--node", node,
                 "--port", str(self.base + i * CLUSTER_PORT_STEP)]
                + self.flags + self.extra)

    def _read(self, node, stream):
        for raw in iter(stream.readline, b""):
            self.say(node, raw.decode("utf-8", "replace").rstrip("\r\n"))
        stream.close()

    def start(self):
        import subprocess

        preexec = _die_with_parent()
        # Every process first, then the threads that read them: no fork
        # while another thread of ours runs.
        for i, node in enumerate(self.nodes):
            if self.stopping_since is not None:  # a signal came while starting
                break
            cmd = self.command(i, node)
            try:
                p = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                     stderr=subprocess.STDOUT, start_new_session=True,
                                     preexec_fn=preexec)
            except OSError as e:
                self.stop()
                raise Fatal("cannot start %s: %s" % (self.server, e)) from e
            self.procs.append(p)
            self.say("cluster", "node %s: pid %d, service port %d" % (
                node, p.pid, self.base + i * CLUSTER_PORT_STEP))
        for node, p in zip(self.nodes, self.procs):
            t = threading.Thread(target=self._read, args=(node, p.stdout),
                                 name="morsim-cluster-%s" % node, daemon=True)
            t.start()
            self.readers.append(t)

    def send(self, sig):
        for p in self.procs:
            if p.poll() is None:
                try:
                    os.kill(p.pid, sig)
                except ProcessLookupError:
                    pass

    def stop(self, sig=signal.SIGTERM):
        if self.stopping_since is None:
            self.stopping_since = time.monotonic()
        self.send(sig)

    def on_signal(self, signum, frame):
        # Only the forwarding here: the line is written by wait(), never
        # from a handler that may have interrupted a write.
        self.signals.append(signum)
        self.stop(signum)

    def wait(self):
        """Until every node has exited; the launch's exit status."""
        reported = set()
        while True:
            while self.signals:
                self.say("cluster", "%s: stopping every node"
                         % signal.Signals(self.signals.pop(0)).name)
            running = 0
            for node, p in zip(self.nodes, self.procs):
                rc = p.poll()
                if rc is None:
                    running += 1
                    continue
                if node in reported:
                    continue
                reported.add(node)
                if rc != 0:
                    how = ("killed by %s" % signal.Signals(-rc).name if rc < 0
                           else "exited with status %d" % rc)
                    if self.failed is None:
                        self.failed = node
                    self.say("cluster", "node %s %s%s" % (
                        node, how, "" if self.stopping_since else ": stopping the others"))
                    if self.stopping_since is None:
                        self.stop()
            if not running:
                break
            if (self.stopping_since is not None
                    and time.monotonic() - self.stopping_since > CLUSTER_STOP_GRACE_S):
                self.say("cluster", "nodes still running %.0f s after the stop: killing them"
                         % CLUSTER_STOP_GRACE_S)
                self.send(signal.SIGKILL)
                self.stopping_since = time.monotonic()
                if self.failed is None:
                    self.failed = "(killed)"
            time.sleep(0.05)
        for t in self.readers:
            t.join(5.0)
        return 1 if self.failed is not None else 0


def _cluster_time(text):
    """lockstep | free | free:K -> (mode, skew)."""
    from .world import CLUSTER_DEFAULT_SKEW, CLUSTER_FREE, CLUSTER_LOCKSTEP

    if text == "lockstep":
        return (CLUSTER_LOCKSTEP, CLUSTER_DEFAULT_SKEW)
    if text == "free":
        return (CLUSTER_FREE, CLUSTER_DEFAULT_SKEW)
    if text.startswith("free:"):
        try:
            k = int(text[5:])
        except ValueError:
            k = 0
        if 1 <= k <= 100000:
            return (CLUSTER_FREE, k)
    raise argparse.ArgumentTypeError("%r: lockstep, free or free:K (K from 1 to 100000)" % text)


def _node_list(text):
    import re

    nodes = text.split(",")
    for n in nodes:
        if not re.match(r"[A-Za-z0-9_-]{1,31}\Z", n):
            raise argparse.ArgumentTypeError(
                "invalid node name %r (1 to 31 bytes of A-Z, a-z, 0-9, '_' and '-')" % n)
    if len(set(nodes)) != len(nodes):
        raise argparse.ArgumentTypeError("a node is given twice in %r" % text)
    return nodes


def _cluster_server_flags(args):
    """The launcher's cluster options as morsim-server takes them."""
    flags = []
    if args.cluster_domain is not None:
        flags += ["--cluster-domain", str(args.cluster_domain)]
    if args.cluster_interface is not None:
        flags += ["--cluster-interface", args.cluster_interface]
    if args.cluster_time is not None:
        mode, skew = args.cluster_time
        flags += ["--cluster-time", "lockstep" if mode == 0 else "free:%d" % skew]
    if args.cluster_lease is not None:
        flags += ["--cluster-lease", repr(args.cluster_lease)]
    return flags


def cmd_cluster(args):
    """``morsim cluster SCENE --nodes a,b``: one morsim-server per node here."""
    import shutil
    import tempfile

    _setup_logging(args.log_level or "warning")
    tmpdir = None
    try:
        server = find_server()
        base = args.port if args.port is not None else CLUSTER_DEFAULT_BASE
        last = base + (len(args.nodes) - 1) * CLUSTER_PORT_STEP
        if base == 0:
            raise Fatal("--port 0: the launcher needs a base port (node i serves on BASE + %d i)"
                        % CLUSTER_PORT_STEP)
        if last > 65535:
            raise Fatal("--port %d: the last node's port would be %d, beyond 65535" % (base, last))
        if args.scene.endswith(".json"):
            if not os.path.isfile(args.scene):
                raise Fatal("no such scene: %s" % args.scene)
            scene_path = args.scene
        else:  # a builder script: every node loads the same document
            scene = build_scene(args.scene)
            tmpdir = tempfile.mkdtemp(prefix="morsim-cluster-")
            scene_path = os.path.join(tmpdir, "scene.json")
            with open(scene_path, "w", encoding="utf-8") as f:
                json.dump(scene, f)
        launcher = ClusterLauncher(server, scene_path, args.nodes, base,
                                   _cluster_server_flags(args), list(args.script_args))
        for s in (signal.SIGINT, signal.SIGTERM):
            signal.signal(s, launcher.on_signal)
        launcher.start()
        return launcher.wait()
    except Fatal as e:
        sys.stderr.write("[ERROR][MORSE] %s\n" % e)
        return 1
    finally:
        if tmpdir:
            shutil.rmtree(tmpdir, ignore_errors=True)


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


def _cluster_options(p):
    p.add_argument("--cluster-domain", type=_domain, metavar="N",
                   help="the cluster's DDS domain, 0 to 232 (default 0)")
    p.add_argument("--cluster-interface", metavar="LIST",
                   help="network interfaces for DDS: names or addresses, comma-separated "
                        "(default: Cyclone DDS's own choice)")
    p.add_argument("--cluster-time", type=_cluster_time, metavar="lockstep|free[:K]",
                   help="lockstep (default), or free running at most K ticks (default 5) "
                        "ahead of the slowest node")
    p.add_argument("--cluster-lease", type=_positive, metavar="S",
                   help="seconds of silence before a node counts as gone (0.1 to 60, "
                        "default 1)")


def _domain(text):
    v = int(text)
    if not 0 <= v <= 232:
        raise argparse.ArgumentTypeError("DDS domain out of range (0 to 232): %s" % text)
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
    r.add_argument("--node", metavar="NAME",
                   help="run as node NAME of a cluster (doc/cluster.md): step the robots it "
                        "owns, mirror the others (default: the whole scene here)")
    _cluster_options(r)
    r.set_defaults(func=cmd_run)

    k = sub.add_parser("cluster", help="run one scene as a cluster of nodes on this machine",
                       usage="morsim cluster [options] SCENE --nodes a,b[,...] "
                             "[-- MORSIM_SERVER_OPTIONS...]",
                       description="Start one morsim-server per node (node i serves on "
                                   "BASE + 20 i), all on the same scene (a .json scene, or a "
                                   "builder script built once), and print their output with "
                                   "each line prefixed by its node. SIGINT and SIGTERM go to "
                                   "every node; when one node fails the others are stopped. "
                                   "Options after `--` go to every morsim-server.",
                       epilog="doc/cluster.md")
    k.add_argument("scene", help="scene document (.json) or builder script (.py)")
    k.add_argument("--nodes", type=_node_list, required=True, metavar="a,b,...",
                   help="the nodes to start, one process each")
    k.add_argument("--port", type=_port, metavar="BASE",
                   help="node i's first service port is BASE + 20 i (default 4000)")
    _cluster_options(k)
    k.add_argument("--log-level", choices=LOG_LEVELS,
                   help="the launcher's own log level (the nodes': `-- --log-level L`)")
    k.set_defaults(func=cmd_cluster)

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
