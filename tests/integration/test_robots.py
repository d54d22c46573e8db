"""MORSE's ground robots over the real morsim-server (issue 11): ATRV,
Pioneer3DX, B21, SegwayRMP400, Morsy, Jido, PatrolBot and FakeRobot, the
MotionVWDiff actuator, and the builder's set_friction and set_mass.

Each world runs in lockstep (the time-sync port's `@lockstep` extension),
so every figure is in simulated ticks, whatever the machine's load.
Commands go through services, which the server answers between ticks.
"""

import json
import math
import os
import subprocess

import pytest

from conftest import HOST, component, free_ports, server_path

RATE = 60

# Where each robot's origin rests on the ground: reference 4.4's start
# heights (z0), MORSE's tests' readings for the SegwayRMP400 (its .blend is
# unreadable: doc/compatibility.md).
REST_Z = {"ATRV": 0.10, "Pioneer3DX": 0.10, "B21": 0.0, "SegwayRMP400": 0.20, "Morsy": 0.0,
          "Jido": 0.0, "PatrolBot": 0.17}


def start(start_server, robots):
    s = {"morsim_scene": 1, "environment": {"tick_rate": RATE, "relative_time": True},
         "robots": robots}
    srv = start_server(s, args=["--fast"], sync=True)
    srv.sync = srv.lockstep()
    srv.svc = srv.client()
    return srv


def robot(name, rtype, comps, **keys):
    r = {"name": name, "type": rtype, "services": False, "components": comps}
    r.update(keys)
    return r


def pose(srv, name):
    return srv.svc.call_ok("p", name, "get_local_data")


def ticks(seconds):
    return round(seconds * RATE)


def test_each_robot_rests_at_its_start_height(start_server):
    robots = [robot(f"r{i}", t, [component(f"r{i}.pose", "Pose")], translate=[3.0 * i, 0, 0])
              for i, t in enumerate(REST_Z)]
    robots.append(robot("fake", "FakeRobot", [component("fake.pose", "Pose")],
                        pose=[-5.0, 2.0, 1.5, 0, 0, 0.25]))
    srv = start(start_server, robots)
    srv.sync.step(ticks(2.0))
    for i, t in enumerate(REST_Z):
        p = pose(srv, f"r{i}.pose")
        assert abs(p["z"] - REST_Z[t]) < 0.005, (t, p)
        assert abs(p["x"] - 3.0 * i) < 0.005 and abs(p["y"]) < 0.005, (t, p)
        assert abs(p["pitch"]) < 0.01 and abs(p["roll"]) < 0.01, (t, p)
    # the FakeRobot has no body: no gravity, its builder pose exactly
    p = pose(srv, "fake.pose")
    assert (p["x"], p["y"], p["z"]) == (-5.0, 2.0, 1.5), p
    assert abs(p["yaw"] - 0.25) < 1e-12, p


def test_pioneer3dx_driven_by_motion_vw_diff(start_server):
    srv = start(start_server, [robot("robot", "Pioneer3DX",
                                     [component("robot.pose", "Pose"),
                                      component("robot.motion", "MotionVWDiff")])])
    srv.sync.step(ticks(0.5))
    p0 = pose(srv, "robot.pose")
    assert abs(p0["z"] - 0.10) < 0.005, p0
    assert srv.svc.call_ok("1", "robot.motion", "set_speed", [0.5, 0.0]) is None
    srv.sync.step(ticks(2.0))
    p = pose(srv, "robot.pose")
    assert abs(p["x"] - p0["x"] - 1.0) < 0.05, p
    assert abs(p["y"]) < 0.02 and abs(p["yaw"]) < 0.02, p
    assert srv.svc.call_ok("2", "robot.motion", "stop") is None
    srv.sync.step(ticks(0.5))
    p1 = pose(srv, "robot.pose")
    assert abs(p1["x"] - p["x"]) < 0.02, (p, p1)  # the stopped wheels hold it
    assert srv.svc.call_ok("3", "robot.motion", "set_speed", [0.0, 0.5]) is None
    srv.sync.step(ticks(2.0))
    p2 = pose(srv, "robot.pose")
    assert abs(p2["yaw"] - p1["yaw"] - 1.0) < 0.05, (p1, p2)
    assert math.hypot(p2["x"] - p1["x"], p2["y"] - p1["y"]) < 0.02, (p1, p2)


def test_segway_driven_by_its_stream(start_server):
    """MORSE's segway_vw.py: v = 1 for 2 s covers 2 m; its Pose 0.1 below
    the origin reads 0.10 at rest."""
    port, = free_ports(1)
    srv = start(start_server, [robot("robot", "SegwayRMP400",
                                     [component("robot.pose", "Pose", translate=[0, 0, -0.1]),
                                      component("robot.motion", "MotionVWDiff", port)],
                                     translate=[0, 0, 0.1])])
    srv.sync.step(ticks(1.0))
    p0 = pose(srv, "robot.pose")
    assert abs(p0["z"] - 0.10) < 0.01, p0
    motion = srv.stream("robot.motion")
    motion.send(json.dumps({"v": 1.0, "w": 0.0}) + "\n")
    for _ in range(ticks(1.0)):  # the server reads it between ticks
        srv.sync.step(1)
        if pose(srv, "robot.pose")["x"] > p0["x"] + 1e-6:
            break
    else:
        pytest.fail("the stream's command never drove the robot")
    x_start = pose(srv, "robot.pose")["x"]
    srv.sync.step(ticks(2.0))
    p = pose(srv, "robot.pose")
    assert abs(p["x"] - x_start - 2.0) < 0.05, (x_start, p)


def test_fakerobot_carries_sensors_and_ignores_motion(start_server):
    srv = start(start_server, [
        robot("fake", "FakeRobot", [component("fake.pose", "Pose", translate=[1.0, 0, 0]),
                                    component("fake.clock", "Clock"),
                                    component("fake.motion", "MotionVW"),
                                    component("fake.teleport", "Teleport")],
              pose=[2.0, 3.0, 4.0, 0, 0, math.pi / 2])])
    srv.sync.step(ticks(1.0))
    p = pose(srv, "fake.pose")
    assert abs(p["x"] - 2.0) < 1e-9 and abs(p["y"] - 4.0) < 1e-9 and p["z"] == 4.0, p
    assert abs(p["yaw"] - math.pi / 2) < 1e-12, p
    t0 = pose(srv, "fake.clock")["timestamp"]
    assert t0 >= 1.0, t0
    srv.sync.step(6)
    assert abs(pose(srv, "fake.clock")["timestamp"] - t0 - 0.1) < 1e-9
    # a MotionVW has no body to drive: nothing moves, nothing breaks
    assert srv.svc.call_ok("1", "fake.motion", "set_speed", [1.0, 1.0]) is None
    srv.sync.step(ticks(1.0))
    q = pose(srv, "fake.pose")
    assert (q["x"], q["y"], q["z"]) == (p["x"], p["y"], p["z"]), (p, q)
    # a Teleport moves its pose
    assert srv.svc.call_ok("2", "fake.teleport", "translate", [0.0, 0.0, 1.0]) is None
    srv.sync.step(2)
    q = pose(srv, "fake.pose")
    assert abs(q["z"] - 5.0) < 1e-9, q
    # set_object_position and reset_objects, as on any robot
    assert srv.svc.call_ok("3", "simulation", "deactivate", ["fake.teleport"]) is None
    assert srv.svc.call_ok("4", "simulation", "set_object_position", ["fake", [10, 0, 0]]) is None
    srv.sync.step(1)
    q = pose(srv, "fake.pose")
    assert abs(q["x"] - 10.0) < 1e-9 and abs(q["y"] - 1.0) < 1e-9, q
    srv.svc.call_ok("5", "simulation", "reset_objects")
    srv.sync.step(1)
    q = pose(srv, "fake.pose")
    assert abs(q["x"] - 2.0) < 1e-9 and abs(q["y"] - 4.0) < 1e-9 and q["z"] == 4.0, q


def test_motion_vw_diff_on_an_atrv_is_a_clear_error_at_start(tmp_path):
    """MORSE crashed (the ATRV has no apply_vw_wheels)."""
    binary = server_path()
    if not binary:
        pytest.skip("morsim-server not built")
    scene = {"morsim_scene": 1,
             "robots": [robot("robot", "ATRV", [component("robot.motion", "MotionVWDiff")])]}
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(scene))
    port, = free_ports(1)
    r = subprocess.run([binary, "--bind", HOST, "--port", str(port), "--scene", str(path)],
                       stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=30)
    assert r.returncode != 0
    assert "differential-drive" in r.stderr and "ATRV" in r.stderr, r.stderr
    assert "robot.motion" in r.stderr, r.stderr


def test_set_friction_brakes_a_driven_atrv(start_server):
    """MORSE's friction_testing.py: two ATRVs driven at 1 m/s for 2 s,
    friction 0 covers 2.0 m, friction 5 about 1.4 m (reference 4.4); the
    default friction (0.5) covers 2.0 m, as MotionVW's tests expect."""
    comps = lambda n: [component(f"{n}.pose", "Pose"), component(f"{n}.motion", "MotionVW")]
    srv = start(start_server, [
        robot("robot1", "ATRV", comps("robot1"), translate=[0, -1, 0], properties={"friction": 0}),
        robot("robot2", "ATRV", comps("robot2"), translate=[0, 1, 0], properties={"friction": 5}),
        robot("robot3", "ATRV", comps("robot3"), translate=[0, 3, 0])])
    srv.sync.step(ticks(0.5))
    x0 = {n: pose(srv, f"{n}.pose")["x"] for n in ("robot1", "robot2", "robot3")}
    for n in x0:
        assert abs(x0[n]) < 0.01, (n, x0)
        assert srv.svc.call_ok("1", f"{n}.motion", "set_speed", [1.0, 0.0]) is None
    srv.sync.step(ticks(2.0))
    for n in x0:
        assert srv.svc.call_ok("2", f"{n}.motion", "stop") is None
    srv.sync.step(ticks(0.5))
    x = {n: pose(srv, f"{n}.pose")["x"] - x0[n] for n in x0}
    assert abs(x["robot1"] - 2.0) < 0.1, x
    assert abs(x["robot2"] - 1.4) < 0.1, x
    assert abs(x["robot3"] - 2.0) < 0.01, x


def test_set_mass_changes_what_a_force_does(start_server):
    """The builder's set_mass: the same 20 N pushes a 40 kg ATRV half as far
    as a 20 kg one (NoGravity robots in the air: no ground friction)."""
    ports = free_ports(2)
    fly = {"NoGravity": True}
    srv = start(start_server, [
        robot("light", "ATRV", [component("light.pose", "Pose"),
                                component("light.push", "ExternalForce", ports[0])],
              pose=[0, 0, 2, 0, 0, 0], properties=dict(fly)),
        robot("heavy", "ATRV", [component("heavy.pose", "Pose"),
                                component("heavy.push", "ExternalForce", ports[1])],
              pose=[0, 5, 2, 0, 0, 0], properties=dict(fly, mass=40.0))])
    for n in ("light", "heavy"):
        srv.stream(f"{n}.push").send('{"force": [20.0, 0.0, 0.0], "torque": [0.0, 0.0, 0.0]}\n')
    for _ in range(ticks(1.0)):
        srv.sync.step(1)
        if pose(srv, "light.pose")["x"] > 1e-9 and pose(srv, "heavy.pose")["x"] > 1e-9:
            break
    else:
        pytest.fail("the pushes never arrived")
    x0 = {n: pose(srv, f"{n}.pose")["x"] for n in ("light", "heavy")}
    srv.sync.step(ticks(1.0))
    d = {n: pose(srv, f"{n}.pose")["x"] - x0[n] for n in x0}
    assert d["light"] > 0.3, d  # about a = 1 m/s^2 (damping takes a little)
    assert abs(d["light"] / d["heavy"] - 2.0) < 0.1, d


def test_fakerobot_in_scene_services(start_server):
    """Services that read a robot's body take a FakeRobot's builder pose:
    get_scene_objects, distance_and_view (it sees an ATRV; nothing sees it,
    it has no collision shape), set_object_dynamics answers as on any
    robot."""
    srv = start(start_server, [
        robot("fake", "FakeRobot", [], pose=[0.0, 0.0, 0.3, 0, 0, 0]),
        robot("robot", "ATRV", [component("robot.pose", "Pose")], translate=[3.0, 0, 0])])
    srv.sync.step(ticks(0.5))
    objs = srv.svc.call_ok("1", "simulation", "get_scene_objects")
    assert objs["fake"][1] == [0.0, 0.0, 0.3] and objs["fake"][2] == [0.0, 0.0, 0.0, 1.0], objs
    d, seen = srv.svc.call_ok("2", "communication", "distance_and_view", ["fake", "robot"])
    assert abs(d - math.hypot(3.0, 0.2)) < 0.01 and seen is True, (d, seen)
    d2, seen2 = srv.svc.call_ok("3", "communication", "distance_and_view", ["robot", "fake"])
    assert abs(d2 - d) < 1e-9 and seen2 is False, (d2, seen2)
    assert (srv.svc.call("4", "simulation", "set_object_dynamics", ["fake", False])
            == srv.svc.call("4", "simulation", "set_object_dynamics", ["robot", False]))
    assert "fake" in srv.svc.call_ok("5", "simulation", "list_robots")


def test_pioneer3dx_arc_as_morses_test(start_server):
    """MORSE's pionner3dx_testing.py: v = 1, w = -pi/4 for 2 s ends at
    (4/pi, -4/pi) heading -pi/2 (a quarter circle of radius 4/pi)."""
    srv = start(start_server, [robot("robot", "Pioneer3DX",
                                     [component("robot.pose", "Pose"),
                                      component("robot.motion", "MotionVWDiff")])])
    srv.sync.step(ticks(0.5))
    assert srv.svc.call_ok("1", "robot.motion", "set_speed", [1.0, -math.pi / 4]) is None
    srv.sync.step(ticks(2.0))
    assert srv.svc.call_ok("2", "robot.motion", "stop") is None
    srv.sync.step(ticks(0.5))
    p = pose(srv, "robot.pose")
    assert abs(p["x"] - 4 / math.pi) < 0.1 and abs(p["y"] + 4 / math.pi) < 0.1, p
    assert abs(p["yaw"] + math.pi / 2) < 0.1, p
    assert abs(p["z"] - 0.10) < 0.005, p
