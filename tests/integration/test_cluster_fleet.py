"""Fleets across cluster nodes (doc/cluster.md "Fleets", doc/fleet-streams.md)
over real morsim-server processes in network namespaces (cluster_net.py, as
test_cluster.py).

Two nodes, a and b, joined by a link with 5 ms delay and 5 % loss, each
owning two kinematic ATRVs (ra0, ra1 on a; rb0, rb1 on b), all members of
fleet `swarm` (sensor pose, actuator motion):

* the fleet's streams have the same ports on both nodes;
* a client on a reads swarm.pose and gets every member, drives b's members
  through a's swarm.motion and sees them move; every record of b's members
  on a is byte for byte the record b's own fleet line carries for the same
  tick, and, in lockstep, exactly one tick older than a's line (a's own
  members are of a's tick);
* bad records for b's members are refused on a (rate-limited warnings, as
  a local line's), a record with a key of the wrong type is logged by b's
  actuator;
* b killed: a logs it, a's line goes on with a's own members only, and a
  command for b's member is refused with a warning naming node b.

Root only (namespaces); skipped when the server has no cluster options.
Bounded: every wait has a deadline.
"""

import json
import os
import sys
import threading
import time

import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cluster_net  # noqa: E402
from cluster_net import Net  # noqa: E402
import test_cluster as tc  # noqa: E402  (its Node and Cluster, not its tests)

pytestmark = pytest.mark.skipif(cluster_net.available() is not None,
                                reason=str(cluster_net.available()))

RATE = tc.RATE
DT = 1.0 / RATE
FLEET_POSE, FLEET_MOTION = 47131, 47132


def fleet_scene():
    robots = []
    for node, x0 in (("a", 0.0), ("b", 5.0)):
        for k in range(2):
            name = f"r{node}{k}"
            robots.append({
                "name": name, "type": "ATRV", "node": node, "kinematic": True, "services": False,
                "pose": [x0, 3.0 * k, 0.1, 0, 0, 0],
                "components": [{"name": f"{name}.pose", "type": "Pose", "services": True},
                               {"name": f"{name}.motion", "type": "MotionVW", "services": True}]})
    return {
        "morsim_scene": 1,
        "environment": {"name": "empty", "tick_rate": RATE, "relative_time": True},
        "cluster": {"nodes": ["a", "b"], "time": "lockstep", "lease": tc.LEASE,
                    "domain": tc.DOMAIN},
        "robots": robots,
        "fleets": [{"name": "swarm", "robots": "r*", "sensor": "pose", "actuator": "motion",
                    "sensor_port": FLEET_POSE, "actuator_port": FLEET_MOTION}],
    }


@pytest.fixture
def fleet_cluster(cluster_binary, tmp_path):
    # A lossy link: a state may then come before the fleet records of its
    # tick (retransmitted), which the lockstep wait must hold the tick for.
    net = Net(["a", "b"], delay_ms=5, loss=0.05, seed=5).open()
    cl = None
    problems = []
    try:
        cl = tc.Cluster(net, cluster_binary, str(tmp_path / "cluster"), fleet_scene())
        cl.start()
        yield cl
    finally:
        try:
            if cl is not None:
                problems = cl.finish()
        finally:
            net.close()
    if problems:
        pytest.fail("\n".join(problems), pytrace=False)


cluster_binary = tc.cluster_binary


def read_both(clients, duration):
    """Whole JSON lines from each client, read at the same time."""
    out = [None] * len(clients)

    def run(i):
        out[i] = tc.read_lines(clients[i], duration)

    threads = [threading.Thread(target=run, args=(i,)) for i in range(len(clients))]
    for t in threads:
        t.start()
    for t in threads:
        t.join(duration + 15)
    assert all(o is not None for o in out)
    return out


def tick(t):
    return round(t / DT)


def test_fleet_spans_nodes(fleet_cluster):
    cl = fleet_cluster
    a, b = cl.svc["a"], cl.svc["b"]
    for c in (a, b):
        fleets = c.call_ok("f", "simulation", "list_fleets")
        assert fleets["swarm"]["streams"] == {"swarm.pose": FLEET_POSE, "swarm.motion": FLEET_MOTION}
        assert c.call_ok("r", "simulation", "fleet_robots", ["swarm"]) == ["ra0", "ra1", "rb0", "rb1"]
        assert tc.stream_port(c, "swarm.pose") == FLEET_POSE

    pose_a = cl["a"].client(FLEET_POSE)
    pose_b = cl["b"].client(FLEET_POSE)
    motion_a = cl["a"].client(FLEET_MOTION)
    drive = {"ra0": {"v": 0.5, "w": 0.0}, "rb0": {"v": 1.0, "w": 0.0}, "rb1": {"v": 0.0, "w": 0.5}}
    motion_a.send(json.dumps(drive) + "\n")
    lines_a, lines_b = read_both([pose_a, pose_b], 3.0)
    assert len(lines_a) >= RATE and len(lines_b) >= RATE, (len(lines_a), len(lines_b))

    # After the first few lines (the readers' requests reaching the other
    # node), every line has every member.
    full_a = [l for l in lines_a if sorted(l["robots"]) == ["ra0", "ra1", "rb0", "rb1"]]
    assert len(full_a) >= len(lines_a) - 5, [sorted(l["robots"]) for l in lines_a[:8]]
    full_b = [l for l in lines_b if sorted(l["robots"]) == ["ra0", "ra1", "rb0", "rb1"]]
    assert len(full_b) >= len(lines_b) - 5, [sorted(l["robots"]) for l in lines_b[:8]]

    # The lag, exactly: in lockstep, the other node's members are of the
    # tick before the line's, this node's of the line's own.
    for l in full_a:
        for r in ("ra0", "ra1"):
            assert tick(l["robots"][r]["timestamp"]) == tick(l["timestamp"]), l
        for r in ("rb0", "rb1"):
            assert tick(l["robots"][r]["timestamp"]) == tick(l["timestamp"]) - 1, l
    for l in full_b:
        for r in ("rb0", "rb1"):
            assert tick(l["robots"][r]["timestamp"]) == tick(l["timestamp"]), l
        for r in ("ra0", "ra1"):
            assert tick(l["robots"][r]["timestamp"]) == tick(l["timestamp"]) - 1, l

    # b's members on a are b's own records (same tick: the same values).
    own_b = {(r, tick(rec["timestamp"])): rec for l in lines_b for r, rec in l["robots"].items()
             if r.startswith("rb")}
    common = 0
    for l in full_a:
        for r in ("rb0", "rb1"):
            key = (r, tick(l["robots"][r]["timestamp"]))
            if key in own_b:
                assert l["robots"][r] == own_b[key], (r, l["robots"][r], own_b[key])
                common += 1
    assert common >= RATE, common
    # And a's members on b are a's.
    own_a = {(r, tick(rec["timestamp"])): rec for l in lines_a for r, rec in l["robots"].items()
             if r.startswith("ra")}
    assert any((r, tick(l["robots"][r]["timestamp"])) in own_a for l in full_b for r in ("ra0", "ra1"))
    for l in full_b:
        for r in ("ra0", "ra1"):
            key = (r, tick(l["robots"][r]["timestamp"]))
            if key in own_a:
                assert l["robots"][r] == own_a[key]

    # Driven through a: rb0 moved along x at 1 m/s, rb1 turned, ra0 moved.
    # The speeds are measured from the first line where each robot moves:
    # the command reaches b some ticks after a's first full line (the link's
    # delay and loss; more ticks under a sanitizer), and a's own before its
    # first tick after the send.
    def moving(r, x0):
        return next(l for l in full_a if l["robots"][r]["x"] > x0 + 1e-9)

    last_line = full_a[-1]
    last = last_line["robots"]
    for r, x0, v in (("rb0", 5.0, 1.0), ("ra0", 0.0, 0.5)):
        first_line = moving(r, x0)
        span = last_line["timestamp"] - first_line["timestamp"]
        assert span > 1.5, (r, first_line["timestamp"], last_line["timestamp"])
        # The first moving line has moved by at most a tick: 2 ticks' slack.
        assert last[r]["x"] - first_line["robots"][r]["x"] == pytest.approx(v * span, abs=2 * DT), r
    assert abs(last["rb1"]["yaw"] - full_a[0]["robots"]["rb1"]["yaw"]) > 0.3
    assert last["rb1"]["x"] == pytest.approx(5.0, abs=0.05)
    assert last["ra1"]["x"] == pytest.approx(0.0, abs=1e-9)
    # b's own Pose agrees (its service on b).
    motion_a.send(json.dumps({"rb0": {"v": 0.0, "w": 0.0}, "rb1": {"v": 0.0, "w": 0.0},
                              "ra0": {"v": 0.0, "w": 0.0}}) + "\n")
    time.sleep(0.5)
    x_b = tc.data(b, "rb0.pose")["x"]
    line = tc.read_lines(pose_a, 0.5)[-1]
    assert line["robots"]["rb0"]["x"] == pytest.approx(x_b, abs=1e-9)

    # Bad records for b's members: refused on a as a local line's are.
    after_a = len(cl["a"].log())
    motion_a.send(json.dumps({"rb0": 5, "rb1": [1]}) + "\n")
    cl["a"].wait_log(r"fleet swarm\.motion: 2 record\(s\) that are not JSON objects skipped "
                     r"\(first: robot 'rb0'\)", after=after_a)
    after_b = len(cl["b"].log())
    motion_a.send(json.dumps({"rb1": {"v": "fast"}}) + "\n")
    cl["b"].wait_log(r"rb1\.motion: stream message", after=after_b)
    # Rate-limited as any fleet's warnings: of 12 at once, 5 are logged.
    after_a = len(cl["a"].log())
    motion_a.send((json.dumps({"rb0": "x"}) + "\n") * 12)
    cl["a"].wait_log(r"no more like it this simulated second", after=after_a)
    logged = cl["a"].log()[after_a:].count("that are not JSON objects skipped")
    assert logged <= 5 * 2, logged  # at most 5 per simulated second (the burst may cross one)

    # b killed: reported, a's line goes on with a's members.
    after_a = len(cl["a"].log())
    cl["b"].kill()
    cl["a"].wait_log(r"cluster: node b is gone", timeout=tc.LEASE + 10, after=after_a)
    time.sleep(2 * DT)
    lines = tc.read_lines(pose_a, 1.5)
    # (Lines queued before b was gone may come first.)
    own = [i for i, l in enumerate(lines) if sorted(l["robots"]) == ["ra0", "ra1"]]
    assert own, lines[-1]
    lines = lines[own[0]:]
    assert len(lines) >= RATE // 2
    assert all(sorted(l["robots"]) == ["ra0", "ra1"] for l in lines), [sorted(l["robots"]) for l in lines]
    assert lines[-1]["timestamp"] > lines[0]["timestamp"]
    motion_a.send(json.dumps({"ra0": {"v": 1.0, "w": 0.0}, "rb0": {"v": 1.0, "w": 0.0}}) + "\n")
    cl["a"].wait_log(r"fleet swarm\.motion: 1 record\(s\) for robots of node b, which is gone, "
                     r"skipped \(first: robot 'rb0'\)", after=after_a)
    lines = tc.read_lines(pose_a, 1.0)
    assert lines[-1]["robots"]["ra0"]["x"] > lines[0]["robots"]["ra0"]["x"] + 0.5
