"""Helpers shared by the Python tests (a module of its own, not conftest,
so that importing it never picks up another directory's conftest.py).

Locating the built C side (tests that need it skip with a reason otherwise):

* ``MORSIM_LIBRARY``: path of libmorsim.so.0 (ctest sets it);
* ``MORSIM_SERVER``: path of morsim-server (ctest sets it);
* developer convenience only: if they are unset, the newest
  ``<repo>/build-*/lib/libmorsim.so.0`` and ``<repo>/build-*/tools/morsim-server``.

pymorse 1.4 (the real MORSE client) is installed from PyPI into a virtual
environment under /tmp on first use (``requirements-pymorse.txt``); set
``MORSIM_PYMORSE_PYTHON`` to an interpreter that already has it to skip
that step.
"""

import fcntl
import glob
import json
import os
import random
import re
import signal
import socket
import subprocess
import sys
import threading
import time

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
BINDINGS = os.path.join(REPO, "bindings", "python")
EXAMPLES = os.path.join(REPO, "examples")

if BINDINGS not in sys.path:
    sys.path.insert(0, BINDINGS)


def _newest(pattern):
    found = [p for p in glob.glob(os.path.join(REPO, pattern)) if os.path.exists(p)]
    return max(found, key=os.path.getmtime) if found else None


def library_path():
    p = os.environ.get("MORSIM_LIBRARY")
    if p:
        return p if os.path.exists(p) else None
    return _newest("build-*/lib/libmorsim.so.0")


def server_path():
    p = os.environ.get("MORSIM_SERVER")
    if p:
        return p if os.path.exists(p) else None
    return _newest("build-*/tools/morsim-server")


def _library_loads(path):
    """The library exists and exports the entry points the bindings need."""
    import ctypes

    try:
        lib = ctypes.CDLL(path)
        return all(hasattr(lib, n) for n in ("morsim_world_new", "morsim_world_load_scene",
                                               "morsim_world_run", "morsim_type_count"))
    except OSError:
        return False


# ---------------------------------------------------------------- ports

def _bindable(port):
    s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    try:
        s.bind(("127.0.0.1", port))
        return True
    except OSError:
        return False
    finally:
        s.close()


def free_port_block(n, lo=20000, hi=45000):
    """A base port such that base..base+n-1 are free on 127.0.0.1 now. Random
    so that tests running in parallel rarely pick the same block (and the
    server moves to the next free port anyway when a hint is taken)."""
    rng = random.Random(os.getpid() ^ int(time.time() * 1000))
    for _ in range(200):
        base = rng.randrange(lo, hi - n)
        if all(_bindable(base + i) for i in range(n)):
            return base
    raise RuntimeError("no block of %d free ports" % n)


# -------------------------------------------------------- morsim run

def sanitizer_preload(library):
    """The ASan/UBSan runtimes (as ldd names them) that an uninstrumented
    Python must preload to load a sanitized libmorsim (CI's sanitizer stage);
    [] for a normal build."""
    if not library:
        return []
    try:
        out = subprocess.run(["ldd", library], capture_output=True, text=True, timeout=30).stdout
    except (OSError, subprocess.SubprocessError):
        return []
    return [m.group(1) for m in re.finditer(r"lib(?:a|ub)san\.so[.\d]* => (\S+)", out)]


def payload(answer):
    """The JSON payload of a SUCCESS answer line ``<id> SUCCESS [<json>]``
    (None when it has none); any other status fails the test."""
    rid, status, *rest = answer.rstrip("\n").split(" ", 2)
    assert status == "SUCCESS", answer
    return json.loads(rest[0]) if rest else None


def run_script(text, name):
    """The scene document a MORSE builder script `text` (shown as file
    `name`) builds: its ``env.scene()``."""
    ns = {}
    exec(compile(text, name, "exec"), ns)
    return ns["env"].scene()


def run_script_no_streams(text, name, streams_expected=False):
    """run_script's scene with every component's stream dropped (no port of
    MORSE's 60000+ is bound in a test) and its services on, so that a test
    commands by request where MORSE's used streams. streams_expected: every
    component must have had its add_stream."""
    doc = run_script(text, name)
    for r in doc["robots"]:
        for c in r["components"]:
            if streams_expected:
                assert c.get("stream") is not None, c["name"]  # the script's add_stream
            c["stream"] = None
            c["services"] = True
    return doc


class MorsimRun:
    """``python -m morsim run`` as a subprocess, with its stdout followed."""

    def __init__(self, scene, args=(), env=None, python=None, cwd=None):
        self.lines = []
        self._cv = threading.Condition()
        e = dict(os.environ)
        e["PYTHONPATH"] = BINDINGS + os.pathsep + e.get("PYTHONPATH", "")
        e["PYTHONUNBUFFERED"] = "1"
        e.pop("PYENV_VERSION", None)
        if env:
            e.update(env)
        runtimes = sanitizer_preload(e.get("MORSIM_LIBRARY"))
        if runtimes and "LD_PRELOAD" not in e:
            e["LD_PRELOAD"] = ":".join(runtimes)
            e["ASAN_OPTIONS"] = "detect_leaks=0:abort_on_error=1"  # the interpreter's leaks
        cmd = [python or sys.executable, "-m", "morsim", "run", scene] + list(args)
        self.cmd = cmd
        self.proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                     env=e, cwd=cwd or REPO, text=True)
        self.stderr_lines = []
        self._followers = [
            threading.Thread(target=self._follow, args=(self.proc.stdout, self.lines), daemon=True),
            threading.Thread(target=self._follow, args=(self.proc.stderr, self.stderr_lines),
                             daemon=True)]
        for t in self._followers:
            t.start()

    def _follow(self, stream, sink):
        for line in stream:
            with self._cv:
                sink.append(line.rstrip("\n"))
                self._cv.notify_all()
        with self._cv:
            self._cv.notify_all()

    def wait_for(self, pattern, timeout=30.0):
        """The first stdout line matching ``pattern`` (regex), or fail."""
        rx = re.compile(pattern)
        deadline = time.monotonic() + timeout
        with self._cv:
            while True:
                for line in self.lines:
                    if rx.search(line):
                        return line
                left = deadline - time.monotonic()
                if left <= 0 or (self.proc.poll() is not None and not self._pending_output()):
                    raise AssertionError("no line matching %r within %ss; stdout=%r stderr=%r rc=%r"
                                         % (pattern, timeout, self.lines, self.stderr_lines[-30:],
                                            self.proc.poll()))
                self._cv.wait(min(left, 0.2))

    def _pending_output(self):
        return any(t.is_alive() for t in self._followers)

    def started(self, timeout=30.0):
        self.wait_for(r"^SCENE INITIALIZED$", timeout)
        line = self.wait_for(r"^PORTS: ", 5.0)
        ports = dict(kv.split("=") for kv in line.split()[1:])
        return {k: int(v) for k, v in ports.items()}

    def wait(self, timeout=30.0):
        try:
            return self.proc.wait(timeout)
        except subprocess.TimeoutExpired:
            self.kill()
            raise AssertionError("morsim run did not exit within %ss; stdout=%r stderr=%r"
                                 % (timeout, self.lines, self.stderr_lines[-30:]))

    def kill(self):
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(10)

    def output(self):
        for t in self._followers:
            t.join(5)
        with self._cv:
            return list(self.lines), list(self.stderr_lines)


# ------------------------------------------------------ python versions

def pyenv_pythons(min_version=(3, 8)):
    """{version: interpreter} for the pyenv versions installed (>= min)."""
    out = {}
    try:
        root = subprocess.run(["pyenv", "root"], capture_output=True, text=True,
                              timeout=20).stdout.strip()
        names = subprocess.run(["pyenv", "versions", "--bare"], capture_output=True, text=True,
                               timeout=20).stdout.split()
    except (OSError, subprocess.SubprocessError):
        return out
    for v in names:
        m = re.match(r"^(\d+)\.(\d+)\.(\d+)$", v)
        if not m or tuple(int(x) for x in m.groups()[:2]) < min_version:
            continue
        exe = os.path.join(root, "versions", v, "bin", "python")
        if os.access(exe, os.X_OK):
            out[v] = exe
    return out


REQUIRED_VERSIONS = ("3.11.7", "3.12.1", "3.13.0")


# -------------------------------------------------------------- pymorse

def pymorse_python(python=None):
    """An interpreter that can ``import pymorse`` (1.4 from PyPI), made on
    first use as a venv under /tmp; pytest.skip if it cannot be installed."""
    explicit = os.environ.get("MORSIM_PYMORSE_PYTHON")
    if explicit and python is None:
        return explicit
    python = python or sys.executable
    ver = subprocess.run([python, "-c", "import sys; print('%d.%d.%d' % sys.version_info[:3])"],
                         capture_output=True, text=True, timeout=60).stdout.strip()
    venv = "/tmp/morsim-test-pymorse-%s" % ver
    exe = os.path.join(venv, "bin", "python")
    req = os.path.join(HERE, "requirements-pymorse.txt")
    os.makedirs("/tmp", exist_ok=True)
    with open(venv + ".lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        ok = os.access(exe, os.X_OK) and subprocess.run(
            [exe, "-W", "ignore", "-c", "import pymorse"], capture_output=True,
            timeout=60).returncode == 0
        if not ok:
            r = subprocess.run([python, "-m", "venv", "--clear", venv], capture_output=True,
                               text=True, timeout=300)
            if r.returncode != 0:
                pytest.skip("cannot create a venv for pymorse: %s" % r.stderr[-500:])
            r = subprocess.run([exe, "-m", "pip", "install", "-q", "--disable-pip-version-check",
                                "--retries", "1", "--timeout", "20",
                                "-r", req], capture_output=True, text=True, timeout=600)
            if r.returncode != 0:
                pytest.skip("cannot install pymorse 1.4 from PyPI: %s" % r.stderr[-800:])
    return exe
