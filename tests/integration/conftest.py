"""Fixtures for the integration tests: the real morsim-server over real TCP.

Locating the server (tests that need it skip with a reason otherwise):

* ``MORSIM_SERVER``: path of morsim-server (ctest sets it, together with
  ``MORSIM_LIBRARY`` and ``MORSIM_BUILD_DIR``);
* developer convenience only: if it is unset, the newest
  ``<repo>/build*/tools/morsim-server``.

Every server runs on free ports only: the service port is found by binding
port 0, every stream gets an explicit port hint that was free a moment
before, and the time-sync port is explicit too, so that several test files
can run in parallel and nothing touches MORSE's defaults (4000, 6000,
60000+). All traffic goes to 127.0.0.1.

Each server's stderr goes to a file in the test's tmp_path (a pipe could
fill up and block the server); ``Server.log()`` reads it back. Teardown
stops every server the test started and every client it opened. A server
the test quit (``Server.quit()``) or signalled (``Server.terminate()``)
must have exited with status 0 and printed nothing alarming; a server that
died on its own during a test fails the test at teardown, with its log.

Standard library only (plus pytest itself).
"""

import glob
import json
import os
import random
import re
import signal
import socket
import subprocess
import time

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
HOST = "127.0.0.1"
# Waits (deadlines, not durations) are multiplied by MORSIM_TEST_SLOW: CI
# sets it for the sanitizer stage, where everything runs several times
# slower and a loaded machine's scheduling adds the rest. A longer wait
# only lets a slow run pass; what is measured stays the same.
SLOW = max(1.0, float(os.environ.get("MORSIM_TEST_SLOW", "1") or 1))


def slow(seconds):
    """A wait of `seconds` on this machine (MORSIM_TEST_SLOW)."""
    return seconds * SLOW

# Lines a clean run never prints.
ALARMING = re.compile(r"\[ERROR\]|AddressSanitizer|UndefinedBehaviorSanitizer|runtime error|"
                      r"Segmentation|Assertion|Aborted|core dumped|LeakSanitizer", re.I)


def server_path():
    p = os.environ.get("MORSIM_SERVER")
    if p:
        return p if os.access(p, os.X_OK) else None
    found = [p for p in glob.glob(os.path.join(REPO, "build*", "tools", "morsim-server"))
             if os.access(p, os.X_OK)]
    return max(found, key=os.path.getmtime) if found else None


# Every port free_ports has handed out in this process: the kernel's port 0
# picks at random, so two calls (a service port, then a time-sync port) can
# get the same one back once the first probe socket is closed. A CI run saw
# exactly that: both were 50029, and the server could not bind the second.
_handed_out = set()


def free_ports(n):
    """n distinct ports that were free on 127.0.0.1 a moment ago, none of
    them handed out before by this process.

    All n sockets are held open together so the kernel cannot hand out the
    same port twice; a port is never one of MORSE's defaults.
    """
    socks, ports = [], []
    try:
        while len(ports) < n:
            s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
            s.bind((HOST, 0))
            port = s.getsockname()[1]
            socks.append(s)
            if port in (4000, 6000) or 4000 <= port <= 4010 or port >= 60000 or port in _handed_out:
                continue
            ports.append(port)
    finally:
        for s in socks:
            s.close()
    _handed_out.update(ports)
    return ports


def is_free(port):
    s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    try:
        s.bind((HOST, port))
        return True
    except OSError:
        return False
    finally:
        s.close()


def _ephemeral_range():
    try:
        with open("/proc/sys/net/ipv4/ip_local_port_range") as f:
            lo, hi = (int(x) for x in f.read().split())
        return lo, hi
    except (OSError, ValueError):
        return 32768, 60999


def free_block(n, tries=200):
    """A first port p such that p .. p+n-1 are all free now (below 60000).
    Blocks come from below the kernel's ephemeral range, which outgoing
    connections (other tests' thousands of clients) keep dotting with
    ports in use; random starts, so parallel tests rarely pick the same."""
    lo = _ephemeral_range()[0]
    rng = random.Random()
    for _ in range(tries):
        if lo - n > 10000:
            p = rng.randrange(10000, lo - n)
        else:
            p = free_ports(1)[0]
        reserved = any(p <= port < p + n for port in (4000, 4010, 6000, 8765))  # MORSE's, Foxglove's
        if p + n < 60000 and not reserved and all(is_free(p + i) for i in range(n)):
            return p
    raise RuntimeError(f"no block of {n} free ports found")


def component(name, ctype, port=None, services=True, frequency=None, **extra):
    c = {"name": name, "type": ctype, "services": services}
    c["stream"] = None if port is None else {"port": port}
    if frequency is not None:
        c["frequency"] = frequency
    c.update(extra)
    return c


def scene(components, robot="robot", rtype="ATRV", environment=None, robot_services=False):
    """A scene with one robot (doc/scene-format.md)."""
    s = {"morsim_scene": 1,
         "robots": [{"name": robot, "type": rtype, "services": robot_services,
                     "components": list(components)}]}
    if environment:
        s["environment"] = environment
    return s


def robots_scene(n, services=True, spacing=1.5):
    """n ATRVs r0 .. r<n-1> on a square grid `spacing` metres apart, each
    with a MotionVW r<i>.motion and a Pose r<i>.pose, no streams."""
    side = max(1, int(n ** 0.5 + 0.999999))
    robots = []
    for i in range(n):
        robots.append({"name": f"r{i}", "type": "ATRV", "services": False,
                       "pose": [(i % side) * spacing, (i // side) * spacing, 0.1, 0, 0, 0],
                       "components": [component(f"r{i}.motion", "MotionVW", services=services),
                                      component(f"r{i}.pose", "Pose", services=services)]})
    return {"morsim_scene": 1, "robots": robots}


def default_scene(pose_port, motion_port, pose_frequency=None, environment=None):
    """The server's default scene (robot, robot.pose, robot.motion, both
    streamed and with services) on explicit stream ports."""
    return scene([component("robot.pose", "Pose", pose_port, frequency=pose_frequency),
                  component("robot.motion", "MotionVW", motion_port)],
                 environment=environment)


class Client:
    """A line-oriented TCP client with timeouts everywhere."""

    def __init__(self, port, timeout=5.0, rcvbuf=None, connect_timeout=5.0):
        self.port = port
        self.timeout = timeout
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        if rcvbuf is not None:
            # Before connect, so that the advertised window is small too.
            self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, rcvbuf)
        self.sock.settimeout(connect_timeout)
        self.sock.connect((HOST, port))
        self.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self.sock.settimeout(timeout)
        self.buf = b""
        self.eof = False

    # -- sending
    def send(self, data):
        if isinstance(data, str):
            data = data.encode()
        self.sock.sendall(data)

    def send_slowly(self, data, pause=0.005):
        """One byte per send, with a pause: one TCP segment per byte."""
        if isinstance(data, str):
            data = data.encode()
        for i in range(len(data)):
            self.sock.sendall(data[i:i + 1])
            time.sleep(pause)

    # -- receiving
    def _fill(self, deadline):
        left = deadline - time.monotonic()
        if left <= 0:
            raise TimeoutError("timed out")
        self.sock.settimeout(left)
        try:
            chunk = self.sock.recv(65536)
        except socket.timeout:
            raise TimeoutError("timed out") from None
        if not chunk:
            self.eof = True
        self.buf += chunk
        return chunk

    def readline_bytes(self, timeout=None):
        """The next line, newline included; TimeoutError or EOFError."""
        deadline = time.monotonic() + slow(self.timeout if timeout is None else timeout)
        while b"\n" not in self.buf:
            if self.eof:
                raise EOFError(f"connection closed; unterminated data {self.buf[:200]!r}")
            try:
                self._fill(deadline)
            except TimeoutError:
                raise TimeoutError(f"no complete line within the timeout; have {self.buf[:200]!r}")
        line, _, self.buf = self.buf.partition(b"\n")
        return line + b"\n"

    def readline(self, timeout=None):
        """The next line as text, without its newline."""
        return self.readline_bytes(timeout).decode("utf-8")[:-1]

    def read_for(self, duration):
        """Everything that arrives within `duration` seconds (stops at EOF)."""
        deadline = time.monotonic() + duration
        while not self.eof:
            try:
                self._fill(deadline)
            except TimeoutError:
                break
            except (ConnectionResetError, BrokenPipeError):
                self.eof = True
        data, self.buf = self.buf, b""
        return data

    def expect_silence(self, duration):
        data = self.read_for(duration)
        assert data == b"", f"expected nothing, got {data[:300]!r}"

    def wait_eof(self, timeout=5.0):
        """True once the peer closed (EOF or reset) within timeout."""
        deadline = time.monotonic() + slow(timeout)
        while not self.eof:
            try:
                self._fill(deadline)
            except TimeoutError:
                return False
            except (ConnectionResetError, BrokenPipeError):
                self.eof = True
        return True

    # -- the service protocol
    def call(self, rid, comp, svc, params=None, timeout=None):
        line = f"{rid} {comp} {svc}"
        if params is not None:
            line += " " + (params if isinstance(params, str) else json.dumps(params))
        self.send(line + "\n")
        return self.readline(timeout)

    def call_ok(self, rid, comp, svc, params=None, timeout=None):
        """Calls and returns the decoded payload of a SUCCESS answer (None if bare)."""
        ans = self.call(rid, comp, svc, params, timeout)
        prefix = f"{rid} SUCCESS"
        assert ans == prefix or ans.startswith(prefix + " "), ans
        return json.loads(ans[len(prefix) + 1:]) if ans != prefix else None

    def step(self, n=1, timeout=None):
        """Lockstep: releases n ticks, returns the ack (tick, time)."""
        self.send("\n" if n == 1 else f"{n}\n")
        line = self.readline(timeout)
        m = re.fullmatch(r"(\d+) (\S+)", line)
        assert m, f"bad lockstep ack {line!r}"
        self.tick, self.time = int(m.group(1)), float(m.group(2))
        return self.tick, self.time

    def close(self):
        try:
            self.sock.close()
        except OSError:
            pass


def read_log(path):
    """A server's stderr so far, as text ("" before the file exists)."""
    try:
        with open(path, "rb") as f:
            return f.read().decode("utf-8", "replace")
    except FileNotFoundError:
        return ""


def wait_for_log(log, pattern, timeout, after=0, flags=0, who="log", tail=None):
    """The first match of pattern in log() (from offset `after`), waiting up
    to timeout s; AssertionError with the log (its last `tail` characters)."""
    deadline = time.monotonic() + slow(timeout)
    rx = re.compile(pattern, flags)
    while True:
        m = rx.search(log(), after)
        if m:
            return m
        if time.monotonic() > deadline:
            text = log()
            raise AssertionError(f"{who} never matched {pattern!r} within {timeout}s:\n"
                                 f"{text if tail is None else text[-tail:]}")
        time.sleep(0.02)


class Server:
    """One morsim-server process on free ports."""

    def __init__(self, binary, workdir, scene_obj=None, args=(), name="server", sync=False,
                 log_level="info"):
        self.binary = binary
        self.workdir = workdir
        self.scene = scene_obj
        self.args = list(args)
        self.name = name
        self.sync = sync
        self.log_level = log_level
        self.proc = None
        self.clients = []
        self.expect_exit = False  # quit or signalled by the test
        self.service_port = None
        self.stream_ports = {}
        self.stream_dirs = {}
        self.sync_port = None

    def start(self, timeout=10.0):
        os.makedirs(self.workdir, exist_ok=True)
        if isinstance(self.scene, (str, os.PathLike)):
            with open(self.scene) as f:  # a scene file: its port hints are used as they are
                self.scene = json.load(f)
        cmd = [self.binary, "--bind", HOST, "--log-level", self.log_level]
        if self.scene is not None:
            path = os.path.join(self.workdir, f"{self.name}.json")
            with open(path, "w") as f:
                json.dump(self.scene, f)
            cmd += ["--scene", path]
        want_port = not any(a.startswith("--port") for a in self.args)
        want_sync_port = self.sync and not any(a.startswith("--time-sync") for a in self.args)
        ports = free_ports(want_port + want_sync_port)
        if want_port:
            cmd += ["--port", str(ports.pop())]
        if want_sync_port:
            cmd += [f"--time-sync={ports.pop()}"]
        cmd += self.args
        self.cmd = cmd
        self.log_path = os.path.join(self.workdir, f"{self.name}.stderr")
        self.out_path = os.path.join(self.workdir, f"{self.name}.stdout")
        with open(self.log_path, "wb") as err, open(self.out_path, "wb") as out:
            self.proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=out, stderr=err)
        want_streams = 0
        if self.scene is not None:
            for r in self.scene.get("robots", []):
                for c in r.get("components", []):
                    want_streams += c.get("stream") is not None
        want_sync = self.sync or any(a.startswith("--time-sync") for a in self.args)
        deadline = time.monotonic() + slow(timeout)
        while True:
            log = self.log()
            m = re.search(r"Socket service manager now listening on port (\d+)\.", log)
            streams = re.findall(r"stream (\S+) \((IN|OUT)\) on port (\d+)", log)
            s = re.search(r"time-sync port listening on (\d+)", log)
            if m and len(streams) >= want_streams and (s or not want_sync):
                break
            if self.proc.poll() is not None:
                raise RuntimeError(f"morsim-server exited with {self.proc.returncode} at start:\n"
                                   f"{' '.join(cmd)}\n{log}")
            if time.monotonic() > deadline:
                raise RuntimeError(f"morsim-server did not start within {timeout}s:\n{log}")
            time.sleep(0.02)
        self.service_port = int(m.group(1))
        for nm, d, p in streams:
            self.stream_ports[nm] = int(p)
            self.stream_dirs[nm] = d
        self.sync_port = int(s.group(1)) if s else None
        # The ports are bound: wait until they accept. Not the sync port: a
        # connection there is a sync client, which would hold the world.
        for port in [self.service_port, *self.stream_ports.values()]:
            while True:
                try:
                    socket.create_connection((HOST, port), timeout=1).close()
                    break
                except OSError:
                    if time.monotonic() > deadline:
                        raise RuntimeError(f"port {port} never accepted\n{self.log()}")
                    time.sleep(0.02)
        return self

    def log(self):
        return read_log(self.log_path)

    def wait_log(self, pattern, timeout=5.0):
        return wait_for_log(self.log, pattern, timeout)

    def alive(self):
        return self.proc is not None and self.proc.poll() is None

    def client(self, port=None, **kw):
        c = Client(self.service_port if port is None else port, **kw)
        self.clients.append(c)
        return c

    def stream(self, name, **kw):
        return self.client(self.stream_ports[name], **kw)

    def sync_client(self, **kw):
        return self.client(self.sync_port, **kw)

    def lockstep(self, **kw):
        """A sync client that opened the lockstep extension (net/sync.c)."""
        c = self.sync_client(**kw)
        c.send("@lockstep\n")
        line = c.readline()
        m = re.fullmatch(r"@lockstep (\d+) (\S+)", line)
        assert m, f"bad lockstep handshake answer {line!r}"
        c.tick, c.time = int(m.group(1)), float(m.group(2))
        return c

    def quit(self, timeout=5.0):
        """`simulation quit`: the answer comes back, then the process exits 0."""
        self.expect_exit = True
        c = self.client()
        c.send("quit_1 simulation quit\n")
        ans = c.readline()
        rc = self.wait_exit(timeout)
        return ans, rc

    def terminate(self, timeout=5.0):
        self.expect_exit = True
        self.proc.send_signal(signal.SIGTERM)
        return self.wait_exit(timeout)

    def wait_exit(self, timeout=5.0):
        try:
            return self.proc.wait(timeout)
        except subprocess.TimeoutExpired:
            raise AssertionError(f"morsim-server did not exit within {timeout}s:\n{self.log()}")

    def stop(self):
        """Teardown: close clients, stop the process, report a bad exit."""
        for c in self.clients:
            c.close()
        if self.proc is None:
            return None
        problem = None
        rc = self.proc.poll()
        if rc is None:
            if self.expect_exit:
                try:
                    rc = self.proc.wait(5)
                except subprocess.TimeoutExpired:
                    problem = "did not exit after the test quit it"
            if rc is None:
                self.proc.send_signal(signal.SIGTERM)
                try:
                    self.proc.wait(5)
                except subprocess.TimeoutExpired:
                    self.proc.kill()
                    self.proc.wait(5)
                    problem = problem or "ignored SIGTERM for 5 s (killed)"
        elif rc != 0:
            problem = f"exited with status {rc}" + (" (the test did not stop it)" if not self.expect_exit else "")
        elif not self.expect_exit:
            problem = "exited on its own during the test (status 0)"
        if self.expect_exit and problem is None:
            try:
                with open(self.out_path, "rb") as f:
                    out = f.read().decode("utf-8", "replace")
            except OSError:
                out = ""
            bad = [l for l in (self.log() + out).splitlines() if ALARMING.search(l)]
            if bad:
                problem = "printed alarming lines: " + "; ".join(bad[:5])
        return problem


@pytest.fixture(scope="session")
def server_binary():
    p = server_path()
    if not p:
        pytest.skip("morsim-server not found: set MORSIM_SERVER (ctest does), or build "
                    "<repo>/build*/tools/morsim-server")
    return p


class ServerPool:
    """The servers one fixture started; finish() stops them all."""

    def __init__(self, binary, workdir):
        self.binary = binary
        self.workdir = workdir
        self.servers = []

    def start(self, scene=None, args=(), sync=False, name=None, log_level="info", timeout=10.0):
        """A started Server. `scene` is a dict or the path of a scene file
        (doc/scene-format.md). With scene=None, a default-like scene
        (robot.pose + robot.motion) on free stream ports is used, never the
        built-in default (which binds 60000+)."""
        if scene is None:
            p, m = free_ports(2)
            scene = default_scene(p, m)
        srv = Server(self.binary, self.workdir, scene, args, name or f"server{len(self.servers)}",
                     sync=sync, log_level=log_level)
        self.servers.append(srv)
        return srv.start(timeout)

    def finish(self):
        problems = []
        for srv in self.servers:
            problem = srv.stop()
            if problem:
                problems.append(f"{srv.name} ({' '.join(srv.cmd)}): {problem}\n"
                                f"--- log ---\n{srv.log()[-4000:]}")
        self.servers = []
        if problems:
            pytest.fail("\n".join(problems), pytrace=False)


@pytest.fixture
def start_server(server_binary, tmp_path):
    """start_server(scene=None, args=(), sync=False, ...) -> a started Server,
    stopped (and checked) at the end of the test. `sync=True` enables the
    time-sync port on a free port; `args` are extra morsim-server options."""
    pool = ServerPool(server_binary, str(tmp_path))
    yield pool.start
    pool.finish()


@pytest.fixture(scope="module")
def start_module_server(server_binary, tmp_path_factory):
    """The same, for servers shared by the tests of one module."""
    pool = ServerPool(server_binary, str(tmp_path_factory.mktemp("servers")))
    yield pool.start
    pool.finish()
