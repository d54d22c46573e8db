"""Hostile clients and a junk DDS publisher against a two-node cluster
(issue 15, doc/cluster.md): the bar of test_hostile.py ("nothing a client
sends can crash or stall it") for what crosses nodes.

Two real morsim-server processes, nodes a and b of one scene, on this
machine: Cyclone DDS on loopback only (CYCLONEDDS_URI: 127.0.0.1, no
multicast, unicast discovery of 127.0.0.1) on a private domain. Kinematic
ATRVs ra (owned by a) and rb (owned by b), each with a Pose and a MotionVW
(streamed, services) and rb with a Waypoint. A hostile client on node a:

* garbage and huge lines to the forwarded services of b's robot (bad
  parameters, binary bytes, 60 KB requests; a line past the 64 KiB limit,
  10 MiB without a newline);
* thousands of pipelined requests to b's components (async gotos among
  them), then a disconnect without reading; then thousands more that are
  read back;
* cancels of unknown ids, and of ids already answered;
* a flood of command lines (and garbage lines) on a's stream port for b's
  actuator rb.motion;
* many readers of b's rb.pose through a's stream port, connecting and
  leaving (some with a reset);
* a third process publishing junk on the cluster's three DDS topics
  (cluster_junk.c, built here from the build's idlc output, so its types
  are always the nodes' own; the cyclonedds Python package has no wheel
  for this Cyclone DDS and its source build needs a matching C install):
  unknown nodes,
  namesakes of a and b running "another scene", forged answers, junk
  requests, stream lines; skipped with its reason when the generated types
  or a C compiler are not there.

Every phase runs with ``ClusterWatch`` alongside: a well-behaved client on
each node asks `time now` there and the other node's Pose (forwarded), one
request at a time. Checked after each phase: both nodes alive and
answering, every well-behaved request answered exactly once (its own id,
nothing extra), each node's simulated time advanced (no timing: only that
ticks go on), and each node's RSS within RSS_BOUND of before the phase.
The module ends with `simulation quit` on a (a cluster-wide service: b
quits too), both exiting 0 without alarming lines (LeakSanitizer under
ASan). Bounded: every wait has a deadline; the whole file runs in well
under a minute.
"""

import json
import os
import re
import shutil
import socket
import subprocess
import threading
import time

import pytest

from conftest import ALARMING, HOST, Client, ServerPool, free_ports
from test_hostile import MIB, drain, rss, rst_close, sender

HERE = os.path.dirname(os.path.abspath(__file__))
DOMAIN = 201 + os.getpid() % 31  # private: never another test's (namespaced ones use 1-200)
RSS_BOUND = 64 * MIB
URI = ('<CycloneDDS xmlns="https://cdds.io/config"><Domain Id="any"><General>'
       '<Interfaces><NetworkInterface address="127.0.0.1"/></Interfaces>'
       '<AllowMulticast>false</AllowMulticast></General><Discovery>'
       '<ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>30'
       '</MaxAutoParticipantIndex><Peers><Peer address="127.0.0.1"/></Peers>'
       '<SPDPInterval>200ms</SPDPInterval></Discovery></Domain></CycloneDDS>')


def comp(name, ctype, port):
    return {"name": name, "type": ctype, "services": True, "stream": {"port": port}}


def cluster_scene():
    p = free_ports(5)
    return {
        "morsim_scene": 1,
        "environment": {"name": "empty", "relative_time": True},
        "cluster": {"nodes": ["a", "b"], "time": "lockstep", "lease": 2.0, "domain": DOMAIN},
        "robots": [
            {"name": "ra", "type": "ATRV", "node": "a", "kinematic": True, "pose": [0, 0, 0.1, 0, 0, 0],
             "components": [comp("ra.pose", "Pose", p[0]), comp("ra.motion", "MotionVW", p[1])]},
            {"name": "rb", "type": "ATRV", "node": "b", "kinematic": True, "pose": [5, 0, 0.1, 0, 0, 0],
             "components": [comp("rb.pose", "Pose", p[2]), comp("rb.motion", "MotionVW", p[3]),
                            {"name": "rb.wp", "type": "Waypoint", "services": True}]},
        ],
    }


def sim_time(c, rid):
    ans = c.call(rid, "time", "now", timeout=10.0)
    m = re.fullmatch(re.escape(rid) + r" SUCCESS (\S+)", ans)
    assert m, ans
    return float(m.group(1))


@pytest.fixture(scope="module")
def cluster(server_binary, tmp_path_factory):
    r = subprocess.run([server_binary, "--help"], capture_output=True, text=True, timeout=10)
    if "--cluster-domain" not in r.stdout + r.stderr:
        pytest.skip(f"{server_binary} has no cluster options")
    old = os.environ.get("CYCLONEDDS_URI")
    os.environ["CYCLONEDDS_URI"] = URI  # the servers inherit it
    pool = ServerPool(server_binary, str(tmp_path_factory.mktemp("cluster")))
    try:
        scene = cluster_scene()
        a = pool.start(scene, args=["--node", "a", "--cluster-domain", str(DOMAIN)], name="a", timeout=20)
        b = pool.start(scene, args=["--node", "b", "--cluster-domain", str(DOMAIN)], name="b", timeout=20)
        # Joined and ticking: both answer for the other's robot, time goes on.
        ca, cb = a.client(timeout=10.0), b.client(timeout=10.0)
        deadline = time.monotonic() + 20
        while True:
            ans = ca.call("j", "rb.pose", "get_local_data", timeout=10.0)
            if ans.startswith("j SUCCESS"):
                break
            assert time.monotonic() < deadline, f"the cluster did not form:\n{a.log()[-2000:]}\n{b.log()[-2000:]}"
            time.sleep(0.2)
        t0 = sim_time(cb, "t0")
        while sim_time(cb, "t1") <= t0:
            assert time.monotonic() < deadline, "b does not tick"
            time.sleep(0.05)
        yield a, b
        for s in (a, b):
            assert s.alive(), f"node {s.name} died:\n{s.log()[-3000:]}"
        # quit is for the whole cluster: a answers, both exit 0.
        ans, rc = a.quit(timeout=10.0)
        assert ans == "quit_1 SUCCESS", ans
        assert rc == 0, f"a exited {rc}:\n{a.log()[-3000:]}"
        b.expect_exit = True
        rcb = b.wait_exit(10.0)
        assert rcb == 0, f"b exited {rcb}:\n{b.log()[-3000:]}"
        # Nothing alarming but the junk's namesakes, which are [ERROR] lines
        # by design ("node a runs another scene: ignored").
        for s in (a, b):
            bad = [l for l in s.log().splitlines() if ALARMING.search(l) and "runs another scene" not in l]
            assert not bad, f"node {s.name}: {bad[:5]}"
            pool.servers.remove(s)
            problem = s.stop()
            assert problem is None or problem.startswith("printed alarming lines"), problem
    finally:
        pool.finish()
        if old is None:
            os.environ.pop("CYCLONEDDS_URI", None)
        else:
            os.environ["CYCLONEDDS_URI"] = old


class ClusterWatch:
    """Well-behaved clients on both nodes alongside the abuse, and both
    nodes' RSS. with ClusterWatch(a, b) as w: ...abuse...; w.check()."""

    def __init__(self, a, b, min_seconds=2.0, period=0.05):
        self.nodes = {"a": a, "b": b}
        self.other = {"a": "rb.pose", "b": "ra.pose"}  # the other node's component
        self.min_seconds, self.period = min_seconds, period
        self.times = {"a": [], "b": []}
        self.sent = {"a": 0, "b": 0}
        self.answered = {"a": 0, "b": 0}
        self.errors = []
        self._stop = threading.Event()

    def __enter__(self):
        self.clients = {n: Client(s.service_port, timeout=10.0) for n, s in self.nodes.items()}
        self.rss_before = {n: rss(s.proc.pid) for n, s in self.nodes.items()}
        self.t0 = time.monotonic()
        self.threads = [threading.Thread(target=self._run, args=(n,), daemon=True) for n in self.nodes]
        for t in self.threads:
            t.start()
        return self

    def _run(self, n):
        c = self.clients[n]
        i = 0
        while not self._stop.is_set():
            i += 1
            for rid, comp, svc in ((f"w{n}{i}", "time", "now"), (f"f{n}{i}", self.other[n], "get_local_data")):
                try:
                    c.send(f"{rid} {comp} {svc}\n")
                    self.sent[n] += 1
                    ans = c.readline(timeout=10.0)
                except Exception as e:  # noqa: BLE001 - reported by check()
                    self.errors.append(f"{n} {rid}: {type(e).__name__}: {e}")
                    return
                if not ans.startswith(f"{rid} SUCCESS "):
                    self.errors.append(f"{n} {rid}: answered {ans[:200]!r}")
                    return
                self.answered[n] += 1
                if comp == "time":
                    self.times[n].append(float(ans.split()[2]))
            time.sleep(self.period)

    def __exit__(self, *exc):
        left = self.min_seconds - (time.monotonic() - self.t0)
        if left > 0:
            time.sleep(left)
        self._stop.set()
        for t in self.threads:
            t.join(15)
        self.extra = {n: c.read_for(0.3) for n, c in self.clients.items()}
        for c in self.clients.values():
            c.close()
        time.sleep(0.3)  # let the servers free what the abuse left
        self.rss_after = {n: rss(s.proc.pid) if s.alive() else None for n, s in self.nodes.items()}
        return False

    def check(self):
        for n, s in self.nodes.items():
            assert s.alive(), f"node {n} died:\n{s.log()[-3000:]}"
        logs = "\n".join(f"--- {n}\n{s.log()[-1500:]}" for n, s in self.nodes.items())
        assert not self.errors, f"well-behaved clients: {self.errors}\n{logs}"
        for n in self.nodes:
            assert self.extra[n] == b"", f"node {n}: unexpected extra answers: {self.extra[n][:300]!r}"
            assert self.answered[n] == self.sent[n] >= 6, (n, self.answered[n], self.sent[n])
            t = self.times[n]
            assert t == sorted(t) and t[-1] > t[0], f"node {n}: time did not go on: {t[:3]}...{t[-3:]}"
            growth = self.rss_after[n] - self.rss_before[n]
            assert growth <= RSS_BOUND, f"node {n}: RSS grew by {growth / MIB:.1f} MiB"


def answers(c, ids, timeout=20.0):
    """Reads answers until every id in `ids` has one; {id: [lines]}.
    Fails on an answer whose id was not asked or a second answer."""
    got = {}
    want = set(ids)
    deadline = time.monotonic() + timeout
    while want - set(got):
        assert time.monotonic() < deadline, f"no answer for {sorted(want - set(got))[:10]} (of {len(want)})"
        line = c.readline(timeout=max(0.1, deadline - time.monotonic()))
        rid = line.split(" ", 1)[0]
        assert rid in want, f"an answer for nothing asked: {line[:200]!r}"
        assert rid not in got, f"a second answer for {rid}: {got[rid]!r} then {line[:200]!r}"
        got[rid] = line
    assert c.read_for(0.3) == b"", "answers beyond those asked"
    return got


def status(line):
    return line.split(" ", 2)[1]


def test_garbage_and_huge_lines_to_b_through_a(cluster):
    a, b = cluster
    with ClusterWatch(a, b) as w:
        c = a.client(timeout=10.0)
        lines = {
            "g1": b"g1 rb.wp goto [1, 2\n",
            "g2": b"g2 rb.motion set_speed {{{{\n",
            "g3": b"g3 rb.motion nosuch_service []\n",
            "g4": b"g4 rb.pose get_local_data [" + b"1, " * 15000 + b"1]\n",
            "g5": b"g5 rb.wp goto " + bytes(range(33, 127)) * 100 + b"\n",
            "g6": b"g6 rb.motion set_speed [\xff\xfe\x00]\n",
            "g7": b'g7 rb.pose get_local_data ["' + b"x" * 60000 + b'"]\n',
            "g8": b"g8 rb.wp goto [1e999, NaN, -Infinity]\n",
            "g9": b"g9 rb.nosuch get_status\n",
        }
        for line in lines.values():
            c.send(line)
        got = answers(c, lines)
        for line in got.values():
            assert status(line) == "FAILED", line[:300]
        # Past the line limit: refused here (never forwarded), then closed.
        c.send(b"g10 rb.motion set_speed [" + b"1," * 40000 + b"1]\n")
        assert c.readline(timeout=10.0).startswith("g10 FAILED "), "g10"
        closed, _ = drain(c.sock, 10.0)
        assert closed, "the connection of a too-long line stays open"
        # 10 MiB without a newline: closed before it is all taken.
        s = socket.create_connection((HOST, a.service_port), timeout=5)
        s.sendall(b"big rb.motion set_speed [")
        sender(s, b"1," * (5 * MIB), deadline=time.monotonic() + 15)
        closed, data = drain(s, 10.0)
        assert closed and data.startswith(b"big FAILED "), data[:200]
        s.close()
    w.check()


def test_pipelined_thousands_to_b_then_disconnect(cluster):
    a, b = cluster
    with ClusterWatch(a, b) as w:
        # Sent, never read, and the connection reset: b's work for it ends.
        s = socket.create_connection((HOST, a.service_port), timeout=5)
        burst = []
        for i in range(3000):
            if i % 100 == 0:
                burst.append(b"p%d rb.wp goto [%d, 3, 0]\n" % (i, 5 + i % 7))
            else:
                burst.append(b"p%d %s get_local_data\n" % (i, (b"rb.pose", b"rb.motion")[i % 2]))
        sender(s, b"".join(burst), deadline=time.monotonic() + 10)
        rst_close(s)
        # Then thousands read back: one answer each, gotos preempted by the
        # next, the last one cancelled.
        c = a.client(timeout=10.0)
        ids, out = [], []
        for i in range(2000):
            rid = f"q{i}"
            ids.append(rid)
            if i % 250 == 0:
                out.append(f"{rid} rb.wp goto [{6 + i % 5}, -2, 0]\n")
            else:
                out.append(f"{rid} rb.pose get_local_data\n")
        out.append("q1750 cancel\n")  # the last goto
        c.send("".join(out))
        got = answers(c, ids, timeout=40.0)
        gotos = [f"q{i}" for i in range(0, 2000, 250)]
        for rid in ids:
            want = "PREEMPTED" if rid in gotos else "SUCCESS"
            assert status(got[rid]) == want, got[rid][:200]
    w.check()


def test_cancels_of_unknown_ids(cluster):
    a, b = cluster
    with ClusterWatch(a, b) as w:
        c = a.client(timeout=10.0)
        out, ids = [], []
        for i in range(1000):
            out.append(f"u{i} cancel\n")
            if i % 100 == 0:
                ids.append(f"v{i}")
                out.append(f"v{i} rb.pose get_local_data\n")
        c.send("".join(out))
        answers(c, ids)
        # Cancels of what was answered already, and of b's ids on a: nothing.
        c.send("".join(f"{rid} cancel\n" for rid in ids) + "wp9 cancel\n")
        assert c.read_for(1.0) == b""
        # A cancel that does reach b: the goto it stops answers once.
        c.send("k1 rb.wp goto [9, 9, 0]\nk1 cancel\nk1 cancel\n")
        got = answers(c, ["k1"])
        assert status(got["k1"]) == "PREEMPTED", got
    w.check()


def test_command_flood_for_b_actuator_through_a(cluster):
    a, b = cluster
    cb = b.client(timeout=10.0)
    p0 = cb.call_ok("x0", "rb.pose", "get_local_data")
    with ClusterWatch(a, b) as w:
        s = socket.create_connection((HOST, a.stream_ports["rb.motion"]), timeout=5)
        junk = [b"{{{\n", b"not json\n", b'{"v": "fast"}\n', b"\xff\xfe\n", b'{"v": 1e999}\n']
        flood = b"".join((b'{"v": 0.5, "w": 0.2}\n' if i % 10 else junk[i // 10 % 5]) for i in range(20000))
        deadline = time.monotonic() + 10
        sender(s, flood, deadline=deadline)
        time.sleep(0.5)  # some ticks drive rb with it
        sender(s, b'{"v": 0.0, "w": 0.0}\n', deadline=deadline)
        time.sleep(0.5)
        s.close()
    w.check()
    # Driven through a, and stopped by the last line (latest wins): b's
    # own view of rb settles where it stopped.
    deadline = time.monotonic() + 10
    p1 = cb.call_ok("x1", "rb.pose", "get_local_data")
    while True:
        time.sleep(0.3)
        p2 = cb.call_ok("x2", "rb.pose", "get_local_data")
        if (p2["x"], p2["y"]) == (p1["x"], p1["y"]):
            break
        assert time.monotonic() < deadline, f"rb does not stop: {p1} -> {p2}"
        p1 = p2
    assert abs(p2["x"] - p0["x"]) + abs(p2["y"] - p0["y"]) > 0.05, f"rb never moved: {p0} -> {p2}"


def test_many_readers_of_b_pose_through_a(cluster):
    a, b = cluster
    port = a.stream_ports["rb.pose"]
    with ClusterWatch(a, b) as w:
        for rnd in range(6):
            socks = [socket.create_connection((HOST, port), timeout=5) for _ in range(50)]
            for i, s in enumerate(socks):
                if i % 5 == 0:  # some read a line: b's Pose, through a
                    s.settimeout(10)
                    data = b""
                    while b"\n" not in data:
                        chunk = s.recv(65536)
                        assert chunk, "a reader of rb.pose was closed"
                        data += chunk
                    rec = json.loads(data.split(b"\n", 1)[0])
                    assert {"x", "y", "z", "timestamp"} <= set(rec), rec
            for i, s in enumerate(socks):
                (rst_close if i % 2 else socket.socket.close)(s)
        # After them all, one reader still gets whole lines.
        r = Client(port, timeout=10.0)
        for _ in range(3):
            assert "x" in json.loads(r.readline(timeout=10.0))
        r.close()
    w.check()


def junk_binary(tmp_path):
    """cluster_junk built from the server's build (its idlc output), or a
    reason why not."""
    build = os.environ.get("MORSIM_BUILD_DIR")
    if not build:
        from conftest import server_path
        build = os.path.dirname(os.path.dirname(server_path() or ""))
    idl = os.path.join(build, "lib", "cluster_idl")
    if not os.path.exists(os.path.join(idl, "morsim_cluster.c")):
        return None, f"no generated cluster types in {idl}"
    cc = shutil.which(os.environ.get("CC", "cc")) or shutil.which("gcc") or shutil.which("clang")
    if not cc:
        return None, "no C compiler"
    flags = subprocess.run(["pkg-config", "--cflags", "--libs", "CycloneDDS"], capture_output=True, text=True)
    libs = flags.stdout.split() if flags.returncode == 0 else ["-lddsc"]
    out = str(tmp_path / "cluster_junk")
    r = subprocess.run([cc, "-O1", "-o", out, os.path.join(HERE, "cluster_junk.c"),
                        os.path.join(idl, "morsim_cluster.c"), "-I", idl, *libs],
                       capture_output=True, text=True, timeout=120)
    if r.returncode != 0:
        return None, f"cluster_junk does not build: {r.stderr[-500:]}"
    return out, None


def test_junk_on_the_cluster_topics(cluster, tmp_path):
    a, b = cluster
    junk, why = junk_binary(tmp_path)
    if junk is None:
        pytest.skip(why)
    with ClusterWatch(a, b, min_seconds=4.0) as w:
        r = subprocess.run([junk, str(DOMAIN), "4", str(os.getpid())], capture_output=True, text=True,
                           timeout=30, env=dict(os.environ, CYCLONEDDS_URI=URI))
        assert r.returncode == 0, r.stderr
        m = re.search(r"junk: (\d+) samples", r.stdout)
        assert m and int(m.group(1)) > 1000, r.stdout + r.stderr
    # It reached the nodes: each saw a namesake of the other "running
    # another scene" (said once).
    for s, other in ((a, "b"), (b, "a")):
        assert f"cluster: node {other} runs another scene: ignored" in s.log(), s.log()[-2000:]
    w.check()
    # The real nodes still forward both ways and ask each other's robots.
    ca, cb = a.client(timeout=10.0), b.client(timeout=10.0)
    ca.call_ok("after1", "rb.pose", "get_local_data")
    cb.call_ok("after2", "ra.pose", "get_local_data")
    ca.send("after3 rb.wp goto [4, 4, 0]\nafter3 cancel\n")
    assert status(answers(ca, ["after3"])["after3"]) == "PREEMPTED"
    for s in (a, b):
        bad = [l for l in s.log().splitlines() if ALARMING.search(l) and "another scene" not in l]
        assert not bad, bad[:5]
