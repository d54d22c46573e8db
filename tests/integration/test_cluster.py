"""The cluster (issue 15, doc/cluster.md) over real processes in network
namespaces (cluster_net.py): one morsim-server per node, each in its own
namespace, Cyclone DDS between them over the emulated link (delay, loss,
cut), clients inside a node's namespace on its 127.0.0.1 ports.

Two nodes, a and b, each owning one kinematic ATRV (ra on a, rb on b):

* a client on a lists both robots, drives rb through a (rb.motion's stream
  port on a), reads rb.pose's stream on a and gets B's own values (each of
  a's lines is one of b's at the same timestamp, and a line b wrote at a
  timestamp is on a too within a tick); pymorse connected to a does the
  same;
* async requests for rb through a keep their ids: a goto answers on a's
  connection, a client of b preempts it, a cancel from a stops rb on b;
* ra's Proximity on a sees rb (a ghost there) where b says it is;
* lockstep with 20 ms one-way link delay: a's and b's own times (their
  own robot's Pose timestamp) never more than one tick apart (bracketed:
  a, b, a), time goes on, and b stopped (SIGSTOP, within the lease) holds
  a within a tick;
* free-running with k = 5 under 5 % loss: never more than 5 ticks apart,
  and a stopped b holds a within 5;
* b killed with SIGKILL: a logs it, naming b, within the lease plus slack,
  answers a request for rb with a FAILED line naming node b, and keeps
  ticking and answering; b started again rejoins at the cluster's tick;
* the link to b cut past the lease: both report the other gone and go on;
  the link back: both back, in lockstep again.

Root only (namespaces); skipped when the server has no cluster options.
Bounded: every wait has a deadline.
"""

import json
import math
import os
import re
import signal
import subprocess
import sys
import time

import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cluster_net  # noqa: E402
from cluster_net import Net  # noqa: E402
from conftest import ALARMING, Client, read_log, slow, wait_for_log  # noqa: E402

pytestmark = pytest.mark.skipif(cluster_net.available() is not None,
                                reason=str(cluster_net.available()))

RATE = 20                   # ticks a second: slow enough for 2 shared cores and 20 ms links
DT = 1.0 / RATE
LEASE = 1.0                 # seconds of silence before a node counts as gone
SVC = 47100                 # every node's service port, inside its own namespace
PORTS = {"ra.pose": 47111, "ra.motion": 47112, "ra.prox": 47113,
         "rb.pose": 47121, "rb.motion": 47122}
DOMAIN = 1 + os.getpid() % 200  # parallel runs never meet (nor could they: own namespaces)


@pytest.fixture(scope="module")
def cluster_binary(server_binary):
    r = subprocess.run([server_binary, "--help"], capture_output=True, text=True, timeout=10)
    if "--cluster-domain" not in r.stdout + r.stderr:
        pytest.skip(f"{server_binary} has no cluster options")
    return server_binary


def comp(name, ctype, **extra):
    port = PORTS.get(name)
    c = {"name": name, "type": ctype, "services": True,
         "stream": None if port is None else {"port": port}}
    c.update(extra)
    return c


def cluster_scene(time_mode="lockstep", skew=None, lease=LEASE):
    cl = {"nodes": ["a", "b"], "time": time_mode, "lease": lease, "domain": DOMAIN}
    if skew is not None:
        cl["skew"] = skew
    return {
        "morsim_scene": 1,
        "environment": {"name": "empty", "tick_rate": RATE, "relative_time": True},
        "cluster": cl,
        "robots": [
            {"name": "ra", "type": "ATRV", "node": "a", "kinematic": True, "services": False,
             "pose": [0, 0, 0.1, 0, 0, 0],
             "components": [comp("ra.pose", "Pose"), comp("ra.motion", "MotionVW"),
                            comp("ra.prox", "Proximity",
                                 properties={"Track": "Catch_me", "Range": 10.0})]},
            {"name": "rb", "type": "ATRV", "node": "b", "kinematic": True, "services": False,
             "pose": [3, 0, 0.1, 0, 0, 0], "properties": {"Catch_me": True},
             "components": [comp("rb.pose", "Pose"), comp("rb.motion", "MotionVW"),
                            comp("rb.wp", "Waypoint")]},
        ],
    }


class Node:
    """One morsim-server inside a node's namespace."""

    def __init__(self, net, name, binary, scene_path, workdir, args=(), uri=True):
        self.net, self.name, self.binary, self.uri = net, name, binary, uri
        self.scene_path, self.workdir, self.args = scene_path, workdir, list(args)
        self.proc = None
        self.runs = 0
        self.clients = []
        self.killed = False

    def start(self, timeout=20.0):
        self.runs += 1
        self.log_path = os.path.join(self.workdir, f"{self.name}.{self.runs}.stderr")
        self.cmd = [self.binary, "--bind", "127.0.0.1", "--port", str(SVC),
                    "--scene", self.scene_path, "--node", self.name,
                    "--cluster-domain", str(DOMAIN), "--log-level", "info", *self.args]
        with open(self.log_path, "wb") as err:
            self.proc = self.net.popen(self.name, self.cmd, uri=self.uri,
                                       stdout=subprocess.DEVNULL, stderr=err)
        self.killed = False
        deadline = time.monotonic() + slow(timeout)
        while not re.search(r"Socket service manager now listening on port \d+\.", self.log()):
            if self.proc.poll() is not None:
                raise RuntimeError(f"node {self.name} exited with {self.proc.returncode}:\n"
                                   f"{' '.join(self.cmd)}\n{self.log()}")
            if time.monotonic() > deadline:
                raise RuntimeError(f"node {self.name} did not start within {timeout}s:\n{self.log()}")
            time.sleep(0.05)
        return self

    def log(self):
        return read_log(self.log_path)

    def wait_log(self, pattern, timeout=10.0, after=0):
        return wait_for_log(self.log, pattern, timeout, after, re.M, who=f"node {self.name}'s log",
                            tail=4000)

    def client(self, port=SVC, timeout=10.0):
        with self.net.inside(self.name):
            c = Client(port, timeout=timeout)
        self.clients.append(c)
        return c

    def kill(self):
        self.proc.send_signal(signal.SIGKILL)
        self.proc.wait(5)
        self.killed = True
        for c in self.clients:
            c.close()
        self.clients = []

    def stop(self):
        """SIGTERM; a problem (str) unless it exits 0 without alarming lines."""
        for c in self.clients:
            c.close()
        if self.proc is None or self.killed:
            return None
        if self.proc.poll() is not None:
            return f"exited on its own with {self.proc.returncode}"
        self.proc.send_signal(signal.SIGTERM)
        try:
            rc = self.proc.wait(10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait(5)
            return "ignored SIGTERM for 10 s (killed)"
        if rc != 0:
            return f"exited with {rc} on SIGTERM"
        bad = [l for l in self.log().splitlines() if ALARMING.search(l)]
        return "alarming lines: " + "; ".join(bad[:5]) if bad else None


class Cluster:
    def __init__(self, net, binary, workdir, scene, args=(), uri=True):
        self.net = net
        os.makedirs(workdir, exist_ok=True)
        self.scene_path = os.path.join(workdir, "scene.json")
        with open(self.scene_path, "w") as f:
            json.dump(scene, f)
        self.nodes = {n: Node(net, n, binary, self.scene_path, workdir, args, uri)
                      for n in net.nodes}
        self.svc = {}

    def start(self):
        for n in self.nodes.values():
            n.start()
        for name, n in self.nodes.items():
            self.svc[name] = n.client()
        for name in self.nodes:  # every node ticks: the cluster has formed
            wait_time_past(self.svc[name], 3 * DT, timeout=30)
        return self

    def __getitem__(self, name):
        return self.nodes[name]

    def finish(self):
        problems = []
        for n in self.nodes.values():
            p = n.stop()
            if p:
                problems.append(f"node {n.name} ({' '.join(n.cmd)}): {p}\n--- log ---\n"
                                f"{n.log()[-3000:]}")
        return problems


@pytest.fixture
def cluster(cluster_binary, tmp_path):
    """cluster(delay_ms=0, loss=0, **scene options) -> a started two-node Cluster."""
    made = []

    def make(delay_ms=0, loss=0.0, args=(), uri=True, **scene_kw):
        net = Net(["a", "b"], delay_ms=delay_ms, loss=loss, seed=3).open()
        made.append([net, None])
        cl = Cluster(net, cluster_binary, str(tmp_path / f"cluster{len(made)}"),
                     cluster_scene(**scene_kw), args, uri)
        made[-1][1] = cl
        return cl.start()

    yield make
    problems = []
    for net, cl in made:
        try:
            if cl is not None:
                problems += cl.finish()
        finally:
            net.close()
    left = set(cluster_net._ns_list())
    assert not any(ns in left for net, _ in made for ns in net.ns.values()), left
    if problems:
        pytest.fail("\n".join(problems), pytrace=False)


# -- helpers

def now(c, rid="t"):
    return c.call_ok(rid, "time", "now")


def wait_time_past(c, t, timeout=10.0):
    deadline = time.monotonic() + slow(timeout)
    while True:
        v = now(c)
        if v is not None and v >= t:  # (a node that has not joined yet answers no time)
            return v
        if time.monotonic() > deadline:
            raise AssertionError(f"time stayed at {v} (< {t}) for {timeout}s")
        time.sleep(0.05)


def wait_until(pred, timeout=10.0, what="condition"):
    deadline = time.monotonic() + slow(timeout)
    while not pred():
        if time.monotonic() > deadline:
            raise AssertionError(f"{what} not met within {timeout}s")
        time.sleep(0.05)


def data(c, name, rid="d"):
    return c.call_ok(rid, name, "get_local_data")


def stream_port(c, name):
    return c.call_ok("p", "simulation", "get_stream_port", [name])


def read_lines(c, duration):
    """Whole JSON lines that arrive within duration seconds."""
    raw = c.read_for(duration)
    whole = raw[:raw.rfind(b"\n") + 1]  # a line cut by the deadline is left out
    return [json.loads(line) for line in whole.split(b"\n") if line.strip()]


def local_time(cl, node):
    """A node's own simulated time: the timestamp of its own robot's Pose
    (read every tick), so not whatever cluster time `time now` answers."""
    return data(cl.svc[node], f"r{node}.pose", rid="lt")["timestamp"]


def skew_ticks(cl, samples=20, pause=0.1):
    """The largest tick distance between a and b that a bracket proves: a's
    own time, then b's, then a's again; at b's answer a was between its two
    answers, so b's distance to a is at least its distance to that interval."""
    worst = 0
    for _ in range(samples):
        for x, y in (("a", "b"), ("b", "a")):
            x1 = local_time(cl, x)
            yv = local_time(cl, y)
            x2 = local_time(cl, x)
            assert x2 >= x1
            worst = max(worst, round(max(0.0, x1 - yv, yv - x2) / DT))
        time.sleep(pause)
    return worst


def held_by_stopped_b(cl, k, stop_s):
    """b's process stopped (SIGSTOP) for stop_s seconds, shorter than the
    lease: a may run at most k ticks past where b stopped, so it stops
    ticking. Returns (a's plateau, b's time right after SIGCONT)."""
    b = cl["b"].proc
    b.send_signal(signal.SIGSTOP)
    try:
        time.sleep(stop_s * 0.6)
        a_mid = local_time(cl, "a")
        time.sleep(stop_s * 0.4)
        a_end = local_time(cl, "a")
    finally:
        b.send_signal(signal.SIGCONT)
    b_after = local_time(cl, "b")  # >= where b stopped
    assert a_end == a_mid, (a_mid, a_end)  # a waits for b
    assert round((a_end - b_after) / DT) <= k, (a_end, b_after)
    return a_end, b_after


# -- the tests

def test_a_client_on_a_sees_and_drives_b_robot(cluster):
    cl = cluster()
    a, b = cl.svc["a"], cl.svc["b"]
    for c in (a, b):
        assert sorted(c.call_ok("l", "simulation", "list_robots")) == ["ra", "rb"]
        names = sorted(r["name"] for r in c.call_ok("d", "simulation", "details")["robots"])
        assert names == ["ra", "rb"]
    # rb's pose through a is b's own.
    pb_on_b = data(b, "rb.pose")
    assert pb_on_b["x"] == pytest.approx(3.0, abs=1e-9)
    pb_on_a = data(a, "rb.pose")
    assert pb_on_a["x"] == pytest.approx(3.0, abs=1e-9)

    # Streams through a: rb.pose's lines and rb.motion's commands.
    pose_port_a = stream_port(a, "rb.pose")
    motion_port_a = stream_port(a, "rb.motion")
    pose_a = cl["a"].client(pose_port_a)
    pose_b = cl["b"].client(stream_port(b, "rb.pose"))
    motion = cl["a"].client(motion_port_a)
    motion.send(json.dumps({"v": 1.0, "w": 0.0}) + "\n")
    lines_a = read_lines(pose_a, 2.0)
    lines_b = read_lines(pose_b, 0.5)
    motion.send(json.dumps({"v": 0.0, "w": 0.0}) + "\n")
    assert len(lines_a) >= RATE, lines_a[:3]
    # It moved (driven through a), along x at 1 m/s.
    assert lines_a[-1]["x"] > lines_a[0]["x"] + 0.5, (lines_a[0], lines_a[-1])
    # Every line a gave is one b gave for the same timestamp, or within a tick of
    # one of b's (b's reader joined later; compare where both have lines).
    by_t = {round(l["timestamp"] / DT): l for l in lines_b}
    common = [l for l in lines_a if round(l["timestamp"] / DT) in by_t]
    assert common, (lines_a[-3:], lines_b[:3])
    for l in common:
        mine = by_t[round(l["timestamp"] / DT)]
        for k in ("x", "y", "z", "yaw"):
            assert l[k] == pytest.approx(mine[k], abs=1.0 * DT + 1e-9), (l, mine)
    # Stopped: a and b agree on where rb is, within a tick of motion.
    time.sleep(0.5)
    pa, pb = data(a, "rb.pose"), data(b, "rb.pose")
    assert pa["x"] == pytest.approx(pb["x"], abs=1.0 * DT + 1e-9)
    assert pb["x"] > 3.5
    # The owner's own robot on a is untouched.
    assert data(a, "ra.pose")["x"] == pytest.approx(0.0, abs=1e-9)


def wait_status(c, want, timeout=10.0):
    wait_until(lambda: c.call_ok("s", "rb.wp", "get_status") == want, timeout=timeout,
               what=f"rb.wp {want}")


def test_async_requests_to_b_robot_through_a(cluster):
    """Forwarded async requests keep their ids: goto answers on a's
    connection when b's robot arrives; a local client on b preempts a's
    goto (PREEMPTED back on a); a cancel on a stops it on b."""
    cl = cluster()
    a, b = cl.svc["a"], cl.svc["b"]
    c1 = cl["a"].client(timeout=15)
    c1.send("g1 rb.wp goto [6, 0, 0, 0.2, 2.0]\n")
    assert c1.readline() == 'g1 SUCCESS "Arrived"'
    assert data(b, "rb.pose")["x"] == pytest.approx(6.0, abs=0.2 + 0.05)
    # Preempted by a client of b itself.
    c1.send("g2 rb.wp goto [20, 0, 0]\n")
    wait_status(b, "Transit")
    c2 = cl["b"].client(timeout=15)
    c2.send("g2 rb.wp goto [6, 2, 0, 0.3, 2.0]\n")  # the same id, another client and node
    assert c1.readline() == "g2 PREEMPTED"
    assert c2.readline() == 'g2 SUCCESS "Arrived"'
    c1.expect_silence(0.3)
    # Cancelled from a: it stops on b where it was.
    c1.send("g3 rb.wp goto [6, 20, 0]\n")
    wait_status(a, "Transit")
    time.sleep(0.5)
    c1.send("g3 cancel\n")
    assert c1.readline() == "g3 PREEMPTED"
    time.sleep(0.3)
    y0 = data(b, "rb.pose")["y"]
    time.sleep(1.0)
    assert data(b, "rb.pose")["y"] == pytest.approx(y0, abs=1e-6)
    assert y0 < 6.0
    c1.expect_silence(0.2)


def test_proximity_on_a_sees_b_robot(cluster):
    cl = cluster()
    a, b = cl.svc["a"], cl.svc["b"]
    deadline = time.monotonic() + 10
    while True:
        near = data(a, "ra.prox")["near_objects"]
        if "rb" in near:
            break
        assert time.monotonic() < deadline, near
        time.sleep(0.1)
    assert near["rb"] == pytest.approx(3.0, abs=1e-3)
    # rb driven away on b (its own stream there): a's sensor follows.
    motion = cl["b"].client(stream_port(b, "rb.motion"))
    motion.send(json.dumps({"v": 2.0, "w": 0.0}) + "\n")
    time.sleep(1.0)
    motion.send(json.dumps({"v": 0.0, "w": 0.0}) + "\n")
    time.sleep(0.7)
    xb = data(b, "rb.pose")["x"]
    assert xb > 4.0
    near = data(a, "ra.prox")["near_objects"]
    assert near.get("rb") == pytest.approx(math.hypot(xb, 0.0), abs=2.0 * DT + 1e-3), near


def test_pymorse_on_a_drives_b_robot(cluster, tmp_path):
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                                    "python"))
    from morsim_testlib import pymorse_python
    python = pymorse_python()
    cl = cluster()
    script = tmp_path / "pym.py"
    script.write_text(
        "import json, sys, time, warnings\n"
        "warnings.simplefilter('ignore')\n"
        "import pymorse\n"
        "m = pymorse.Morse(port=int(sys.argv[1]))\n"
        "robots = sorted(m.rpc('simulation', 'list_robots'))\n"
        "p0 = m.rb.pose.get(timeout=10)\n"
        "m.rb.motion.publish({'v': 1.0, 'w': 0.0})\n"
        "time.sleep(1.5)\n"
        "m.rb.motion.publish({'v': 0.0, 'w': 0.0})\n"
        "time.sleep(0.5)\n"
        "p1 = m.rb.pose.get_local_data().result(timeout=10)\n"
        "m.close(wait_publishers=False)\n"
        "print(json.dumps({'robots': robots, 'p0': p0, 'p1': p1}))\n")
    r = cl.net.run("a", [python, "-W", "ignore", str(script), str(SVC)], timeout=60)
    assert r.returncode == 0, r.stdout + r.stderr
    got = json.loads(r.stdout.strip().splitlines()[-1])
    assert got["robots"] == ["ra", "rb"]
    assert got["p1"]["x"] > got["p0"]["x"] + 0.5, got
    pb = data(cl.svc["b"], "rb.pose")
    assert pb["x"] == pytest.approx(got["p1"]["x"], abs=DT + 1e-9)


def test_lockstep_holds_with_20ms_link_delay(cluster):
    cl = cluster(delay_ms=20, time_mode="lockstep", lease=3.0, args=["--cluster-time", "lockstep"])
    t0 = local_time(cl, "a")
    assert skew_ticks(cl, samples=15) <= 1
    assert local_time(cl, "a") > t0 + 10 * DT  # it went on
    # b stopped: a stops within a tick of it; then both go on.
    held_by_stopped_b(cl, 1, 1.0)
    t1 = local_time(cl, "a")
    wait_until(lambda: local_time(cl, "a") > t1 + 5 * DT)
    assert skew_ticks(cl, samples=5) <= 1
    assert cl.net.stats()["forwarded"] > 0


def test_free_running_stays_within_5_ticks_under_5_percent_loss(cluster):
    cl = cluster(loss=0.05, time_mode="free", skew=5, lease=3.0,
                 args=["--cluster-time", "free:5"])
    t0 = local_time(cl, "b")
    assert skew_ticks(cl, samples=20) <= 5
    assert local_time(cl, "b") > t0 + 10 * DT
    held_by_stopped_b(cl, 5, 1.5)
    t1 = local_time(cl, "a")
    wait_until(lambda: local_time(cl, "a") > t1 + 5 * DT)
    assert skew_ticks(cl, samples=5) <= 5
    st = cl.net.stats()
    assert st["lost"] > 0, st  # the loss was real


def test_b_killed_is_reported_on_a_and_b_rejoins(cluster):
    cl = cluster()
    a = cl.svc["a"]
    assert data(a, "rb.pose")["x"] == pytest.approx(3.0, abs=1e-9)
    mark = len(cl["a"].log())
    cl["b"].kill()
    t_kill = time.monotonic()
    m = cl["a"].wait_log(r"^.*\bnode b\b.*\bgone\b.*$", timeout=LEASE + 5.0, after=mark)
    noticed = time.monotonic() - t_kill
    assert noticed <= LEASE + 5.0, noticed
    # A request for b's robot: FAILED, naming node b.
    ans = a.call("g1", "rb.pose", "get_local_data")
    assert ans.startswith("g1 FAILED"), ans
    assert re.search(r"\bnode b\b", ans), ans
    # a goes on: ticks and answers.
    t1 = now(a)
    wait_time_past(a, t1 + 10 * DT, timeout=10)
    assert sorted(a.call_ok("l", "simulation", "list_robots")) == ["ra", "rb"]
    assert data(a, "ra.pose")["x"] == pytest.approx(0.0, abs=1e-9)
    # b's ghost stays where it was last seen: a's Proximity still sees it there.
    wait_until(lambda: "rb" in data(a, "ra.prox")["near_objects"], what="rb seen")
    assert data(a, "ra.prox")["near_objects"]["rb"] == pytest.approx(3.0, abs=1e-3)
    # b again, same scene: it rejoins at the cluster's tick.
    tick_before = round(now(a) / DT)
    mark = len(cl["a"].log())
    cl["b"].start()
    cl["a"].wait_log(r"^.*\bnode b\b.*\b(back|here)\b.*$", timeout=20, after=mark)
    b = cl.svc["b"] = cl["b"].client()
    wait_until(lambda: now(b) is not None and local_time(cl, "b") > 0, timeout=20,
               what="b joined and ticked")
    # b's own clock goes on from the cluster's tick, not from 0.
    assert round(local_time(cl, "b") / DT) >= tick_before, (local_time(cl, "b"), tick_before)
    deadline = time.monotonic() + 10
    while True:
        ans = a.call("g2", "rb.pose", "get_local_data")
        if ans.startswith("g2 SUCCESS"):
            break
        assert time.monotonic() < deadline, ans
        time.sleep(0.2)
    assert skew_ticks(cl, samples=5) <= 1


def test_partition_past_the_lease_and_healed(cluster):
    """The link to b cut (the process alive) for longer than the lease: a
    reports b gone, answers FAILED for rb and goes on ticking; the link
    back: each sees the other back, rb answers through a again and the
    nodes are in lockstep again."""
    cl = cluster()
    a = cl.svc["a"]
    mark_a, mark_b = len(cl["a"].log()), len(cl["b"].log())
    cl.net.isolate("b")
    cl["a"].wait_log(r"^.*\bnode b\b.*\bgone\b.*$", timeout=LEASE + 5.0, after=mark_a)
    cl["b"].wait_log(r"^.*\bnode a\b.*\bgone\b.*$", timeout=LEASE + 5.0, after=mark_b)
    ans = a.call("p1", "rb.pose", "get_local_data")
    assert ans.startswith("p1 FAILED") and re.search(r"\bnode b\b", ans), ans
    t = local_time(cl, "a")
    wait_until(lambda: local_time(cl, "a") > t + 5 * DT, what="a ticks alone")
    mark_a = len(cl["a"].log())
    cl.net.reconnect("b")
    cl["a"].wait_log(r"^.*\bnode b\b.*\b(back|here)\b.*$", timeout=15, after=mark_a)
    wait_until(lambda: a.call("p2", "rb.pose", "get_local_data").startswith("p2 SUCCESS"),
               what="rb answers through a")
    # Apart, each ran alone and they drifted as the load let them (each
    # re-anchors its pacing when late); together again, the one ahead waits
    # while the other catches up at one tick a step, so lockstep comes back
    # after that many steps, and then holds.
    wait_until(lambda: skew_ticks(cl, samples=1, pause=0) <= 1, timeout=15, what="lockstep again")
    assert skew_ticks(cl, samples=5) <= 1


def test_cluster_interface_option_with_cyclone_defaults(cluster):
    """No CYCLONEDDS_URI: --cluster-interface names the link, and Cyclone's
    own discovery (multicast, carried by the emulator) forms the cluster."""
    cl = cluster(uri=False, args=["--cluster-interface", cluster_net.LINK])
    a, b = cl.svc["a"], cl.svc["b"]
    assert sorted(a.call_ok("l", "simulation", "list_robots")) == ["ra", "rb"]
    assert data(a, "rb.pose")["x"] == pytest.approx(3.0, abs=1e-9)
    assert data(b, "ra.pose")["x"] == pytest.approx(0.0, abs=1e-9)
    assert skew_ticks(cl, samples=5) <= 1
