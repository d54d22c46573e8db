"""Hostile clients against the real morsim-server (issue 6).

Every test runs one kind of abuse against a server on free loopback ports
while a well-behaved client works alongside (``Watch``), and asserts three
things besides its own:

* the world keeps ticking: real-time pacing at 60 Hz, and the simulated
  time that `time now` reports (relative time) advances by at least 95 % of
  the wall-clock time of the test (measured over at least 3 s);
* every request of the well-behaved client (`<n> time now`, one at a time)
  is answered exactly once, with its own id, and nothing else arrives;
* memory stays bounded: the server's VmRSS (/proc/<pid>/status) after the
  abuse is within a generous bound of what it was before.

Each test ends with `simulation quit`: the server must exit 0 and print
nothing alarming, so under ASan+UBSan (MORSIM_SANITIZE=ON) LeakSanitizer's
report at exit fails the test too.

Results table and what each test sent: tests/README.md (set
MORSIM_HOSTILE_REPORT=<file> to get each check's measurements as JSON
lines). The ports: the
conftest's free-port helpers (never 4000, 6000 or 60000+), 127.0.0.1 only.
Standard library only (plus pytest). Everything is bounded in count and
time; the whole file runs in about two minutes.
"""

import json
import os
import re
import resource
import selectors
import signal
import socket
import struct
import subprocess
import sys
import threading
import time

import pytest

from conftest import HOST, Client, component, free_ports, server_path

RATE = 60
MIN_RATIO = 0.95
MIB = 1 << 20
RSS_BOUND = 64 * MIB  # generous: the service output cap alone is 8 MiB

# Under ASan the allocator keeps up to 256 MiB of freed memory in
# quarantine, which would swamp any RSS bound; 16 MiB still catches
# use-after-free of recent blocks. Only this test process's servers see it.
if "quarantine_size_mb" not in os.environ.get("ASAN_OPTIONS", ""):
    os.environ["ASAN_OPTIONS"] = ":".join(
        x for x in (os.environ.get("ASAN_OPTIONS", ""), "quarantine_size_mb=16") if x)

# 1,000 concurrent connections need more descriptors than the usual 1,024;
# servers started from here inherit the raised limit.
_soft, _hard = resource.getrlimit(resource.RLIMIT_NOFILE)
NOFILE = _hard if _hard == resource.RLIM_INFINITY else _hard
try:
    resource.setrlimit(resource.RLIMIT_NOFILE, (min(NOFILE, 65536), _hard))
except (ValueError, OSError):
    pass
NOFILE = resource.getrlimit(resource.RLIMIT_NOFILE)[0]


# ----------------------------------------------------------------- helpers

def hostile_scene(ports):
    """robot (ATRV) with robot.pose and robot.motion, streamed on `ports`,
    and robi (ATRV, 10 m away) with a Waypoint robi.wp; all with services."""
    pose_port, motion_port = ports
    return {"morsim_scene": 1, "robots": [
        {"name": "robot", "type": "ATRV", "services": False, "components": [
            component("robot.pose", "Pose", pose_port),
            component("robot.motion", "MotionVW", motion_port)]},
        {"name": "robi", "type": "ATRV", "services": True, "pose": [10, 0, 0.1, 0, 0, 0],
         "components": [component("robi.wp", "Waypoint")]},
    ]}


def start(start_server, sync=False, extra=()):
    return start_server(hostile_scene(free_ports(2)), args=["--relative-time", *extra], sync=sync)


def rss(pid):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) * 1024
    raise AssertionError("no VmRSS")


def finish(srv):
    """`simulation quit`: answered, exit status 0 (LeakSanitizer included)."""
    assert srv.alive(), f"the server died:\n{srv.log()[-3000:]}"
    ans, rc = srv.quit()
    assert ans == "quit_1 SUCCESS", ans
    assert rc == 0, f"exit status {rc}:\n{srv.log()[-3000:]}"


def rst_close(sock):
    """Closes with SO_LINGER 0: the peer gets a reset, not a FIN."""
    try:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
    except OSError:
        pass
    sock.close()


class Watch:
    """A well-behaved client alongside the abuse, and the server's RSS.

    with Watch(srv) as w: ...abuse...
    then w.check() asserts the three properties of the module docstring.
    """

    def __init__(self, srv, min_seconds=3.0, period=0.05, rss_bound=RSS_BOUND):
        self.srv = srv
        self.min_seconds = min_seconds
        self.period = period
        self.rss_bound = rss_bound
        self.samples = []  # (wall, sim)
        self.sent = 0
        self.errors = []
        self.extra = b""
        self._stop = threading.Event()

    def __enter__(self):
        self.client = Client(self.srv.service_port, timeout=5.0)
        self.srv.clients.append(self.client)
        self.rss_before = rss(self.srv.proc.pid)
        self.t0 = time.monotonic()
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()
        return self

    def _run(self):
        c = self.client
        i = 0
        while not self._stop.is_set():
            i += 1
            rid = f"wb{i}"
            try:
                t_send = time.monotonic()
                c.send(f"{rid} time now\n")
                self.sent += 1
                ans = c.readline(timeout=5.0)
                t_recv = time.monotonic()
            except Exception as e:  # noqa: BLE001 - reported by check()
                self.errors.append(f"{rid}: {type(e).__name__}: {e}")
                return
            m = re.fullmatch(r"(\S+) SUCCESS (\S+)", ans)
            if not m or m.group(1) != rid:
                self.errors.append(f"{rid}: answered {ans!r}")
                return
            self.samples.append(((t_send + t_recv) / 2, float(m.group(2))))
            time.sleep(self.period)

    def __exit__(self, *exc):
        left = self.min_seconds - (time.monotonic() - self.t0)
        if left > 0:
            time.sleep(left)
        self._stop.set()
        self.thread.join(10)
        self.wall = time.monotonic() - self.t0
        # Nothing more may come: each request had exactly one answer.
        self.extra = self.client.read_for(0.3)
        time.sleep(0.3)  # let the server free what the abuse left
        self.rss_after = rss(self.srv.proc.pid) if self.srv.alive() else None
        return False

    def ratio(self):
        (w0, s0), (w1, s1) = self.samples[0], self.samples[-1]
        return (s1 - s0) / (w1 - w0)

    def check(self):
        assert self.srv.alive(), f"the server died:\n{self.srv.log()[-3000:]}"
        assert not self.errors, f"well-behaved client: {self.errors}\n{self.srv.log()[-2000:]}"
        assert self.extra == b"", f"unexpected extra answers: {self.extra[:300]!r}"
        assert len(self.samples) == self.sent >= 10, (len(self.samples), self.sent)
        r = self.ratio()
        assert MIN_RATIO <= r <= 1.05, f"simulated/wall time ratio {r:.3f} over {self.wall:.1f} s"
        growth = self.rss_after - self.rss_before
        assert growth <= self.rss_bound, (
            f"RSS grew by {growth / MIB:.1f} MiB ({self.rss_before / MIB:.1f} -> "
            f"{self.rss_after / MIB:.1f} MiB)")
        report = os.environ.get("MORSIM_HOSTILE_REPORT")
        if report:  # one JSON line per check, for the table in tests/README.md
            with open(report, "a") as f:
                f.write(json.dumps({
                    "test": os.environ.get("PYTEST_CURRENT_TEST", "?").split(" ")[0],
                    "ratio": round(r, 4), "wall_s": round(self.wall, 2),
                    "requests": self.sent, "rss_before_mib": round(self.rss_before / MIB, 1),
                    "rss_after_mib": round(self.rss_after / MIB, 1)}) + "\n")
        return r, growth


def open_many(port, n, deadline):
    """n non-blocking sockets connected to port (all at once)."""
    sel = selectors.DefaultSelector()
    socks = []
    try:
        for _ in range(n):
            s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
            s.setblocking(False)
            err = s.connect_ex((HOST, port))
            assert err in (0, 115, 11), os.strerror(err)  # 0, EINPROGRESS, EAGAIN
            socks.append(s)
            sel.register(s, selectors.EVENT_WRITE)
        pending = len(socks)
        while pending:
            left = deadline - time.monotonic()
            assert left > 0, f"{pending} of {n} connections still pending"
            for key, _ in sel.select(min(left, 1.0)):
                err = key.fileobj.getsockopt(socket.SOL_SOCKET, socket.SO_ERROR)
                assert err == 0, os.strerror(err)
                sel.unregister(key.fileobj)
                pending -= 1
        return socks
    except BaseException:
        for s in socks:
            s.close()
        raise
    finally:
        sel.close()


def read_lines_from_all(socks, deadline, want=1):
    """Reads until each socket has `want` complete lines; returns them."""
    sel = selectors.DefaultSelector()
    bufs = {s: b"" for s in socks}
    for s in socks:
        sel.register(s, selectors.EVENT_READ)
    done = 0
    try:
        while done < len(socks):
            left = deadline - time.monotonic()
            assert left > 0, f"only {done} of {len(socks)} connections got {want} line(s)"
            for key, _ in sel.select(min(left, 1.0)):
                s = key.fileobj
                try:
                    chunk = s.recv(65536)
                except (BlockingIOError, InterruptedError):
                    continue
                assert chunk, f"EOF before {want} line(s): {bufs[s][:200]!r}"
                bufs[s] += chunk
                if bufs[s].count(b"\n") >= want:
                    sel.unregister(s)
                    done += 1
        return bufs
    finally:
        sel.close()


def sender(sock, data, chunk=65536, deadline=None):
    """Sends `data` until done, the peer closes, or the deadline; returns
    the bytes sent."""
    sent = 0
    sock.settimeout(1.0)
    while sent < len(data):
        if deadline and time.monotonic() > deadline:
            break
        try:
            sent += sock.send(data[sent:sent + chunk])
        except socket.timeout:
            continue
        except OSError:  # reset, broken pipe: the server closed us
            break
    return sent


def drain(sock, timeout):
    """Reads until EOF or reset (True) or the timeout (False); returns
    (closed, data)."""
    data = b""
    deadline = time.monotonic() + timeout
    sock.settimeout(0.2)
    while time.monotonic() < deadline:
        try:
            chunk = sock.recv(65536)
        except socket.timeout:
            continue
        except OSError:
            return True, data
        if not chunk:
            return True, data
        data += chunk
    return False, data


# ------------------------------------------------------ long lines, slowness

def test_10_mib_line_without_newline_to_the_service_port(start_server):
    srv = start(start_server)
    with Watch(srv) as w:
        s = socket.create_connection((HOST, srv.service_port), timeout=5)
        got = {}
        reader = threading.Thread(target=lambda: got.update(r=drain(s, 10.0)), daemon=True)
        reader.start()
        sent = sender(s, b"big " + b"x" * (10 * MIB), deadline=time.monotonic() + 10)
        reader.join(12)
        s.close()
    w.check()
    closed, data = got["r"]
    assert closed, "the server kept a connection whose line grew past 64 KiB"
    # It answered (if the reset did not eat the answer) and closed.
    if data:
        assert data.startswith(b'big FAILED "Malformed request! line longer than 65536'), data[:200]
        assert data.count(b"\n") == 1, data[:300]
    assert sent < 10 * MIB, "all 10 MiB were accepted"
    srv.wait_log(r"sent a line over 65536 bytes; closing it")
    finish(srv)


@pytest.mark.parametrize("name", ["robot.motion", "robot.pose"])
def test_10_mib_line_without_newline_to_a_stream_port(start_server, name):
    srv = start(start_server)
    with Watch(srv) as w:
        s = socket.create_connection((HOST, srv.stream_ports[name]), timeout=5)
        got = {}
        reader = threading.Thread(target=lambda: got.update(r=drain(s, 10.0)), daemon=True)
        reader.start()
        sent = sender(s, b'{"v": ' + b"1" * (10 * MIB), deadline=time.monotonic() + 10)
        if name == "robot.pose":
            s.close()  # a publisher ignores what readers send: it never closes them
        reader.join(12)
        s.close()
    w.check()
    if name == "robot.motion":
        assert got["r"][0], "the actuator kept a writer whose line grew past 1 MiB"
        assert sent < 10 * MIB, "all 10 MiB were accepted"
        srv.wait_log(r"robot\.motion: a stream line over 1048576 bytes; closing that writer")
    else:
        assert sent == 10 * MIB + 6, f"the publisher stopped reading after {sent} bytes"
    # The actuator still takes commands from a new writer.
    c = srv.stream("robot.motion")
    c.send('{"v": 0.0, "w": 0.0}\n')
    finish(srv)


def test_one_byte_per_second(start_server):
    """A request and a stream command trickle in a byte a second for 5 s,
    then the rest arrives: both take effect, nothing waits for them."""
    srv = start(start_server)
    svc_slow = srv.client()
    cmd_slow = srv.stream("robot.motion")
    req, cmd = b"slow1 simulation list_robots\n", b'{"v": 0.5, "w": 0.0}\n'
    with Watch(srv, min_seconds=5.5) as w:
        p0 = svc_slow.call_ok("p0", "robot.pose", "get_local_data")
        for i in range(5):
            svc_slow.send(req[i:i + 1])
            cmd_slow.send(cmd[i:i + 1])
            time.sleep(1.0)
        svc_slow.send(req[5:])
        cmd_slow.send(cmd[5:])
        ans = svc_slow.readline()
    w.check()
    assert ans == 'slow1 SUCCESS ["robi", "robot"]' or ans == 'slow1 SUCCESS ["robot", "robi"]', ans
    time.sleep(0.5)
    p1 = svc_slow.call_ok("p1", "robot.pose", "get_local_data")
    assert p1["x"] - p0["x"] > 0.1, f"the trickled command did not move the robot: {p0} {p1}"
    cmd_slow.send('{"v": 0.0}\n')
    finish(srv)


# ------------------------------------------------------------ non-readers

def test_client_that_never_reads_its_answers(start_server):
    """Pipelined `details` requests, never reading: once 256 KiB of answers
    are queued the server stops reading the client (backpressure), so the
    client's sending stalls and the server's memory stays flat; the world
    keeps ticking and the client loses nothing (it gets every answer once
    it reads, test_service_port.py's claim)."""
    srv = start(start_server)
    with Watch(srv) as w:
        s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
        s.connect((HOST, srv.service_port))
        batch = b"".join(b"n%d simulation details\n" % i for i in range(200))
        deadline = time.monotonic() + 6
        total = 0
        while time.monotonic() < deadline:
            n = sender(s, batch, deadline=deadline)
            total += n
            if n < len(batch):
                break
        # ~700 bytes of answer per ~25 bytes of request: without
        # backpressure, 30 MB of requests would be over 800 MB of answers
        assert total < 30 << 20, f"the server read {total} bytes of requests it could not answer"
        time.sleep(0.5)
        assert "dropping service client" not in srv.log(), srv.log()
        s.close()
    w.check()
    finish(srv)


def test_stream_reader_that_never_reads(start_server):
    """A pose reader with a 4 KiB receive buffer that never reads, for 4 s:
    a reader that keeps up still gets every tick's message."""
    srv = start(start_server)
    lazy = srv.stream("robot.pose", rcvbuf=4096)
    good = srv.stream("robot.pose")
    with Watch(srv, min_seconds=4.0) as w:
        data = good.read_for(4.0)
    w.check()
    ts = [json.loads(l)["timestamp"] for l in data.split(b"\n")[:-1]]
    assert ts == sorted(ts) and len(set(ts)) == len(ts), "messages out of order or repeated"
    # Nearly every tick's message arrives and none is held back: the lazy
    # reader costs the good one nothing. (Every single one, even when the
    # loop catches up several ticks at once, is test_streams.py's claim.)
    assert len(ts) >= MIN_RATIO * (ts[-1] - ts[0]) * RATE, (len(ts), ts[0], ts[-1])
    gaps = [(a, b) for a, b in zip(ts, ts[1:]) if b - a > 6 / RATE + 1e-9]
    assert gaps == [], f"the good reader went without messages for over 0.1 s: {gaps[:5]}"
    # The lazy reader got whole lines only, whatever it was sent.
    lazy.sock.settimeout(1)
    head = lazy.read_for(0.5)
    for line in head.split(b"\n")[:-1]:
        json.loads(line)
    finish(srv)


# -------------------------------------------------- many connections

def _rounds(srv, port, w, kind, rounds=3, n=1000):
    rss_rounds = []
    for r in range(rounds):
        deadline = time.monotonic() + 30
        socks = open_many(port, n, deadline)
        try:
            if kind == "service":
                for i, s in enumerate(socks):
                    s.send(b"c%d_%d time now\n" % (r, i))
                bufs = read_lines_from_all(socks, deadline)
                for i, s in enumerate(socks):
                    line = bufs[s].decode()
                    assert re.fullmatch(r"c%d_%d SUCCESS \S+\n" % (r, i), line), line
            else:
                bufs = read_lines_from_all(socks, deadline)
                for s in socks:
                    json.loads(bufs[s].split(b"\n")[0])
        finally:
            for i, s in enumerate(socks):
                if i % 2:
                    rst_close(s)
                else:
                    s.close()
        time.sleep(0.3)
        rss_rounds.append(rss(srv.proc.pid))
    return rss_rounds


@pytest.mark.parametrize("kind", ["service", "stream"])
def test_1000_concurrent_connections_opening_and_closing(start_server, kind):
    if NOFILE < 1200:
        pytest.skip(f"RLIMIT_NOFILE is {NOFILE}; 1,000 connections need more")
    srv = start(start_server)
    port = srv.service_port if kind == "service" else srv.stream_ports["robot.pose"]
    with Watch(srv, rss_bound=128 * MIB) as w:
        rss_rounds = _rounds(srv, port, w, kind)
    w.check()
    # No growth from one round to the next: what a round allocates, it frees.
    assert rss_rounds[-1] - rss_rounds[0] <= 16 * MIB, [x // MIB for x in rss_rounds]
    finish(srv)


# ----------------------------------------------------------- bad bytes

BAD_SERVICE_LINES = {
    "invalid_utf8": [
        b"u1 simulation details \xff\xfe\n",
        b"u2 time now \xc0\xaf\n",
        b"\xed\xa0\x80 time now\n",
        b"u4 robot.motion set_speed [\"\xf4\x90\x80\x80\", 1]\n",
    ],
    "nul": [
        b"z1 time now\x00\n",
        b"z2 time\x00 now\n",
        b"z3 robot.motion set_speed [1, \x00 2]\n",
        b"z4 robot.motion set_speed [\"\x00\", 2]\n",
    ],
    "deep_json": [
        b"d1 robot.motion set_speed " + b"[" * 10000 + b"]" * 10000 + b"\n",
        b"d2 simulation set_object_position " + b'{"a":' * 10000 + b"1" + b"}" * 10000 + b"\n",
    ],
    "non_finite": [
        b"e1 robot.motion set_speed [1e999, 0]\n",
        b"e2 robot.motion set_speed [0, -1e999]\n",
        b"e3 robi.wp goto [1e999, 0, 0]\n",
        b"e4 time sleep [1e999]\n",
        b"e5 time set_time_scale [1e999]\n",
        b'e6 simulation set_object_position ["robot", [1e999, 0, 0]]\n',
    ],
}


@pytest.mark.parametrize("group", list(BAD_SERVICE_LINES))
def test_bad_bytes_and_numbers_as_service_params(start_server, group):
    """Invalid UTF-8, NUL bytes, JSON nested 10,000 deep, 1e999: every line
    is refused with one FAILED answer (valid UTF-8, its own id, a JSON
    string), pipelined, and the world carries on."""
    lines = BAD_SERVICE_LINES[group]
    srv = start(start_server)
    c = srv.client()
    with Watch(srv) as w:
        c.send(b"".join(lines))
        answers = [c.readline_bytes(timeout=5) for _ in lines]
        extra = c.read_for(0.3)
    w.check()
    assert extra == b"", extra[:200]
    wrong = []
    for sent, ans in zip(lines, answers):
        ans.decode("utf-8")  # every answer is valid UTF-8 (ids with bad bytes are masked)
        rid = sent.split(b" ", 1)[0].replace(b"\xed\xa0\x80", b"???")
        if not ans.startswith(rid + b' FAILED "'):
            wrong.append((sent[:50], ans[:120]))
            continue
        assert isinstance(json.loads(ans.split(b" ", 2)[2]), str), ans
    assert wrong == [], f"accepted (sent, answer): {wrong}"
    finish(srv)


def test_huge_finite_numbers_as_service_params(start_server):
    """1e308 is a finite number, so it passes the type check; the world must
    survive acting on it (set_speed, goto, set_object_position)."""
    srv = start(start_server)
    c = srv.client()
    with Watch(srv) as w:
        for i, (comp, svc, params) in enumerate([
                ("robot.motion", "set_speed", [1e308, 0]),
                ("robot.motion", "set_speed", [0, 1e308]),
                ("simulation", "set_object_position", ["robot", [1e10, 0, 0.1]]),
                ("simulation", "set_object_position", ["robot", [1e308, -1e308, 1e308]])]):
            ans = c.call(f"h{i}", comp, svc, params)
            assert ans.startswith(f"h{i} "), ans
            time.sleep(0.3)
            assert srv.alive(), f"died after {comp} {svc} {params}:\n{srv.log()[-2000:]}"
        c.call("h9", "simulation", "reset_objects")
    w.check()
    finish(srv)


BAD_STREAM_LINES = [
    b'{"v": "\xff\xfe", "w": 0}\n',
    b'{"v\xc0\xaf": 1}\n',
    b'{"v": 0.1, "w": 0\x00}\n',
    b"\x00\x00\x00\n",
    b'{"a": ' * 10000 + b"1" + b"}" * 10000 + b"\n",
    b"[" * 10000 + b"]" * 10000 + b"\n",
    b'{"v": 1e999}\n',
    b'{"w": -1e999}\n',
    b'{"v": 1e308, "w": 1e308}\n',
    b'{"v": NaN, "w": Infinity}\n',
]


@pytest.mark.parametrize("control", ["Velocity", "Position"])
def test_invalid_utf8_nul_deep_json_and_huge_numbers_as_stream_commands(start_server, control):
    """Each line to robot.motion, in both of MotionVW's control types
    (Position moves the body by v/f and w/f itself): dropped or merged, and
    the world carries on."""
    srv = start(start_server)
    svc = srv.client()
    assert svc.call("cp", "robot.motion", "set_property", ["ControlType", control]) == "cp SUCCESS"
    writer = srv.stream("robot.motion")
    with Watch(srv) as w:
        for line in BAD_STREAM_LINES:
            writer.send(line)
            time.sleep(0.1)  # one line per tick or so: each one is acted on
            assert srv.alive(), f"died after the stream line {line[:60]!r}:\n{srv.log()[-2000:]}"
        writer.send(b'{"v": 0.0, "w": 0.0}\n')
    w.check()
    svc.call("r", "simulation", "reset_objects")
    p = svc.call_ok("p", "robot.pose", "get_local_data")
    assert all(isinstance(p[k], float) and abs(p[k]) < 1e6 for k in ("x", "y", "z")), p
    finish(srv)


# -------------------------------------------------------- every service

SIMULATION_SERVICES = ["activate", "deactivate", "details", "get_all_stream_ports",
                       "get_scene_objects", "get_stream_port", "list_robots", "list_streams",
                       "quit", "reset_objects", "restore_dynamics", "set_log_level",
                       "set_object_dynamics", "set_object_position", "set_object_visibility",
                       "suspend_dynamics", "terminate", "set_camarafp_far_clip",
                       "set_camarafp_position", "get_camarafp_position", "get_camarafp_transform",
                       "set_camarafp_transform", "get_camarafp_projection_matrix",
                       "set_camarafp_projection_matrix"]
TIME_SERVICES = ["now", "mode", "statistics", "set_time_scale", "sleep"]
NEVER_RUN = {("simulation", "quit"), ("simulation", "terminate")}
MAX_ARITY = 7


def test_every_service_with_every_wrong_arity(start_server):
    """Every service of `details` plus the simulation and time services,
    with 0..7 parameters (all null, so a right arity fails on the type and
    nothing runs): exactly one answer each, FAILED unless the service takes
    no parameters; the arities refused as "wrong # of parameters" or
    "parameters expected" are exactly those outside a [required, all]
    range; nothing is "not registered"."""
    srv = start(start_server)
    c = srv.client()
    details = c.call_ok("d", "simulation", "details")
    targets = [("simulation", s) for s in SIMULATION_SERVICES] + [("time", s) for s in TIME_SERVICES]
    for robot in details["robots"]:
        for s in robot.get("services", []):
            targets.append((robot["name"], s))
        for fqn, comp in robot["components"].items():
            for s in comp.get("services", []):
                targets.append((fqn, s))
    assert len(targets) > 30
    registered = set(targets)
    lines, keys = [], []
    for comp, svc in targets:
        for k in range(MAX_ARITY + 1):
            if k == 0 and (comp, svc) in NEVER_RUN:
                continue
            rid = f"a{len(lines)}"
            params = "[" + ", ".join(["null"] * k) + "]"
            lines.append(f"{rid} {comp} {svc} {params}\n")
            keys.append((rid, comp, svc, k))
    wrong_arity = {}
    with Watch(srv) as w:
        answers = []
        for i in range(0, len(lines), 50):  # pipelined, 50 at a time
            c.send("".join(lines[i:i + 50]))
            answers += [c.readline(timeout=10) for _ in lines[i:i + 50]]
        assert c.read_for(0.3) == b""
    w.check()
    problems = []
    for (rid, comp, svc, k), ans in zip(keys, answers):
        rid2, status, *rest = ans.split(" ", 2)
        if rid2 != rid:
            problems.append(f"{rid}: answered as {ans!r}")
            continue
        text = json.loads(rest[0]) if rest else None
        if status == "FAILED" and "has not been registered" in text:
            if (comp, svc) in registered:
                problems.append(f"{comp} {svc}: not registered")
            continue
        if status == "SUCCESS":
            if k != 0:
                problems.append(f"{comp} {svc} with {k} nulls succeeded: {ans}")
            continue
        if status != "FAILED":
            problems.append(f"{rid}: {ans}")
            continue
        wrong = "wrong # of parameters" in text or "parameters expected" in text
        wrong_arity.setdefault((comp, svc), []).append((k, wrong))
    for (comp, svc), res in wrong_arity.items():
        ok = [k for k, wrong in res if not wrong]
        if ok and ok != list(range(ok[0], ok[-1] + 1)):
            problems.append(f"{comp} {svc}: accepted arities {ok} are not one range")
        if all(not wrong for _, wrong in res):
            problems.append(f"{comp} {svc}: no arity refused among 0..{MAX_ARITY}")
    assert problems == [], "\n".join(problems)
    finish(srv)


# ---------------------------------------------- disconnects, half-closes

def test_disconnect_while_async_requests_are_pending(start_server):
    """200 clients each start a `time sleep` and a Waypoint `goto`, then go
    away (FIN or reset): no answer goes to a closed handle, nothing leaks,
    and the next client's requests are answered exactly once."""
    srv = start(start_server)
    with Watch(srv) as w:
        for i in range(200):
            s = socket.create_connection((HOST, srv.service_port), timeout=5)
            s.sendall(b"s%d time sleep [0.05]\ng%d robi.wp goto [%d, 30, 0]\n" % (i, i, 10 + i % 7))
            if i % 3 == 0:
                time.sleep(0.02)  # sometimes the sleep has started ticking
            if i % 2:
                rst_close(s)
            else:
                s.close()
        time.sleep(0.5)  # orphaned sleeps would fire now
    w.check()
    c = srv.client()
    # A tolerance of 1 km: it arrives on the next tick, wherever the
    # orphaned gotos took the robot.
    c.send("q1 robi.wp goto [10, 0, 0, 1000]\nq2 time sleep [0.1]\n")
    got = sorted([c.readline(timeout=5), c.readline(timeout=5)])
    assert got == ['q1 SUCCESS "Arrived"', "q2 SUCCESS"], got
    c.expect_silence(0.5)
    finish(srv)


def test_half_closed_client_gets_its_sync_answers(start_server):
    srv = start(start_server)
    with Watch(srv) as w:
        for i in range(20):
            s = socket.create_connection((HOST, srv.service_port), timeout=5)
            s.sendall(b"h1 time mode\nh2 simulation list_robots\nh3 robi.wp get_status\n")
            s.shutdown(socket.SHUT_WR)
            closed, data = drain(s, 5)
            s.close()
            assert closed, f"not closed after the answers: {data!r}"
            lines = data.decode().split("\n")
            assert lines[-1] == "" and len(lines) == 4, data
            assert [l.split(" ")[0] for l in lines[:3]] == ["h1", "h2", "h3"], data
            assert all(l.split(" ")[1] == "SUCCESS" for l in lines[:3]), data
    w.check()
    finish(srv)


def test_half_closed_client_gets_its_async_answer(start_server):
    """`time sleep` then shutdown(SHUT_WR): the answer is owed, so the
    connection must stay until it is sent."""
    srv = start(start_server)
    s = socket.create_connection((HOST, srv.service_port), timeout=5)
    s.sendall(b"h4 time sleep [0.3]\n")
    s.shutdown(socket.SHUT_WR)
    closed, data = drain(s, 5)
    s.close()
    assert data == b"h4 SUCCESS\n", f"closed={closed}, got {data!r}"
    finish(srv)


# --------------------------------------------------------- time sync

SYNC_CLIENT = r"""
import socket, sys, time
s = socket.create_connection(("127.0.0.1", int(sys.argv[1])))
print("connected", flush=True)
time.sleep(60)
"""


def sim_now(c):
    return float(c.call_ok("t", "time", "now"))


@pytest.mark.parametrize("how", ["sigkill", "reset"])
def test_sync_client_that_vanishes(start_server, how):
    """A time-sync client connects and stays silent (ticks wait for it, as
    in MORSE), then vanishes without a clean close: its process is killed
    with SIGKILL, or its socket is reset (SO_LINGER 0). The world must run
    free again at its paced rate."""
    srv = start(start_server, sync=True)
    c = srv.client()
    if how == "sigkill":
        proc = subprocess.Popen([sys.executable, "-c", SYNC_CLIENT, str(srv.sync_port)],
                                stdout=subprocess.PIPE, stdin=subprocess.DEVNULL)
        try:
            assert proc.stdout.readline() == b"connected\n"
            srv.wait_log(r"sync client connected")
            t0 = sim_now(c)
            time.sleep(0.5)
            assert sim_now(c) - t0 < 0.05, "ticks ran while a silent sync client was connected"
        finally:
            proc.send_signal(signal.SIGKILL)
            proc.wait(5)
    else:
        s = socket.create_connection((HOST, srv.sync_port), timeout=5)
        srv.wait_log(r"sync client connected")
        t0 = sim_now(c)
        time.sleep(0.5)
        assert sim_now(c) - t0 < 0.05, "ticks ran while a silent sync client was connected"
        rst_close(s)
    srv.wait_log(r"sync client gone: the world runs free", timeout=5)
    with Watch(srv) as w:
        pass
    w.check()
    finish(srv)


# ------------------------------------------------------ access control

def _library_env(lib):
    """The environment for a plain python that loads `lib`: a sanitized
    libmorsim needs its ASan runtime preloaded, whether it names the shared
    runtime (gcc, or clang with -shared-libsan) or leaves the symbols to the
    executable (clang's default static runtime)."""
    env = dict(os.environ)

    def run(*cmd):
        try:
            return subprocess.run(cmd, capture_output=True, text=True, timeout=10).stdout
        except (OSError, subprocess.SubprocessError):
            return ""

    rt = None
    m = re.search(r"(libclang_rt\.asan-x86_64\.so|libasan\.so\.\d+)\s+=>\s+(\S+)", run("ldd", lib))
    if m:
        rt = m.group(2)
    elif re.search(r"\bU __asan_init\b", run("nm", "-D", "--undefined-only", lib)):
        for cc, name in (("clang", "libclang_rt.asan-x86_64.so"), ("gcc", "libasan.so")):
            path = run(cc, f"-print-file-name={name}").strip()
            if os.path.isabs(path) and os.path.exists(path):
                rt = path
                break
    if rt:
        env["LD_PRELOAD"] = rt
        env["ASAN_OPTIONS"] = env.get("ASAN_OPTIONS", "") + ":detect_leaks=0"
    return env


LIMIT_HOST = r"""
import ctypes, sys
lib = ctypes.CDLL(sys.argv[1])
lib.morsim_world_new.argtypes = [ctypes.POINTER(ctypes.c_void_p)]
for name in ("morsim_world_start", "morsim_world_run", "morsim_world_service_port"):
    getattr(lib, name).argtypes = [ctypes.c_void_p]
lib.morsim_world_free.argtypes = [ctypes.c_void_p]
lib.morsim_world_free.restype = None
lib.morsim_world_errmsg.argtypes = [ctypes.c_void_p]
lib.morsim_world_errmsg.restype = ctypes.c_char_p
for name in ("morsim_world_set_service_port", "morsim_world_set_max_connections",
             "morsim_world_set_relative_time"):
    getattr(lib, name).argtypes = [ctypes.c_void_p, ctypes.c_int]
lib.morsim_robot_add.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_char_p]
w = ctypes.c_void_p()
assert lib.morsim_world_new(ctypes.byref(w)) == 0
assert lib.morsim_world_set_service_port(w, int(sys.argv[2])) == 0
assert lib.morsim_world_set_max_connections(w, int(sys.argv[3])) == 0
assert lib.morsim_world_set_relative_time(w, 1) == 0
assert lib.morsim_robot_add(w, b"ATRV", b"robot") == 0
rc = lib.morsim_world_start(w)
if rc != 0:
    print("start failed", rc, lib.morsim_world_errmsg(w), flush=True)
    sys.exit(1)
print("PORT", lib.morsim_world_service_port(w), flush=True)
rc = lib.morsim_world_run(w)
lib.morsim_world_free(w)
sys.exit(0 if rc == 0 else 1)
"""


def test_connection_limit_refuses_clearly(tmp_path):
    """morsim-server has no flag for the limit (morsim_world_set_max_connections
    and the scene format have no way to set it from outside), so this test
    drives the library through ctypes: limit 4, the fifth client gets a
    FAILED line naming the limit and EOF; once one leaves, a new one is
    accepted."""
    lib = os.environ.get("MORSIM_LIBRARY")
    if not lib or not os.path.exists(lib):
        pytest.skip("MORSIM_LIBRARY is not set (ctest sets it)")
    port = free_ports(1)[0]
    err = open(tmp_path / "limit.stderr", "wb")
    proc = subprocess.Popen([sys.executable, "-c", LIMIT_HOST, lib, str(port), "4"],
                            stdout=subprocess.PIPE, stderr=err, stdin=subprocess.DEVNULL,
                            env=_library_env(lib))
    clients = []
    try:
        line = proc.stdout.readline().decode()
        assert line == f"PORT {port}\n", (line, (tmp_path / "limit.stderr").read_text())
        for i in range(4):
            c = Client(port)
            clients.append(c)
            assert c.call(f"k{i}", "time", "mode") == f'k{i} SUCCESS "Best Effort"'
        extra = Client(port)
        clients.append(extra)
        refused = extra.readline()
        assert refused == ' FAILED "Connection refused: the simulator\'s connection limit is reached"'
        assert extra.wait_eof(5)
        clients[0].close()
        time.sleep(0.2)
        again = Client(port)
        clients.append(again)
        assert again.call("k9", "time", "mode") == 'k9 SUCCESS "Best Effort"'
        assert again.call("q", "simulation", "quit") == "q SUCCESS"
        assert proc.wait(10) == 0
    finally:
        for c in clients:
            c.close()
        if proc.poll() is None:
            proc.kill()
            proc.wait(5)
        err.close()
    log = (tmp_path / "limit.stderr").read_text(errors="replace")
    assert "refusing a connection: the limit of 4 connections is reached" in log, log


def _listening(ports):
    """{port: [local addresses]} of listening TCP sockets, from /proc/net."""
    found = {}
    for path, v6 in (("/proc/net/tcp", False), ("/proc/net/tcp6", True)):
        try:
            rows = open(path).read().splitlines()[1:]
        except FileNotFoundError:
            continue
        for row in rows:
            f = row.split()
            local, state = f[1], f[3]
            if state != "0A":  # LISTEN
                continue
            addr, port = local.split(":")
            port = int(port, 16)
            if port in ports:
                if v6:
                    a = "v6:" + addr
                else:
                    a = socket.inet_ntoa(struct.pack("<I", int(addr, 16)))
                found.setdefault(port, []).append(a)
    return found


def _run_plain(tmp_path, args, scene_obj):
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(scene_obj))
    log = tmp_path / "plain.stderr"
    proc = subprocess.Popen([server_path(), "--scene", str(path), "--relative-time", *args],
                            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                            stderr=open(log, "wb"))
    return proc, log


def _wait_for(log, proc, pattern, timeout=10):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        text = log.read_text(errors="replace")
        if re.search(pattern, text):
            return text
        assert proc.poll() is None, text
        time.sleep(0.05)
    raise AssertionError(log.read_text(errors="replace"))


def test_every_port_binds_loopback_by_default(tmp_path):
    if not server_path():
        pytest.skip("morsim-server not found")
    svc, pose_p, motion_p, sync_p = free_ports(4)
    proc, log = _run_plain(tmp_path, ["--port", str(svc), f"--time-sync={sync_p}"],
                           hostile_scene((pose_p, motion_p)))
    try:
        text = _wait_for(log, proc, r"time-sync port listening on \d+")
        assert "WARNING" not in text, text
        ports = {svc, pose_p, motion_p, sync_p}
        found = _listening(ports)
        assert set(found) == ports, (found, text)
        assert all(v == ["127.0.0.1"] for v in found.values()), found
    finally:
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(10) == 0


def test_binding_another_address_is_a_logged_warning(tmp_path):
    """An explicit --bind other than loopback's name is allowed and logged as
    a warning. 127.0.0.2 (loopback too, on Linux) stands in for a real
    interface so that nothing is exposed to the network."""
    if not server_path():
        pytest.skip("morsim-server not found")
    svc, pose_p, motion_p = free_ports(3)
    proc, log = _run_plain(tmp_path, ["--port", str(svc), "--bind", "127.0.0.2"],
                           hostile_scene((pose_p, motion_p)))
    try:
        text = _wait_for(log, proc, r"stream robot\.pose \(OUT\) on port \d+")
        assert re.search(r"\[WARNING\] binding 127\.0\.0\.2: .*no authentication", text), text
        found = _listening({svc, pose_p, motion_p})
        assert all(v == ["127.0.0.2"] for v in found.values()) and len(found) == 3, found
    finally:
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(10) == 0
