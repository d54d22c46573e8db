"""Kinematic robots over the real server and real sockets (issue 13; the
model: doc/scene-format.md, "Kinematic robots").

Every world runs in lockstep (the time-sync port's `@lockstep`), so every
figure is exact in ticks: a kinematic ATRV driven by MotionVW over its
stream ends where v * t says, its Pose and Odometry agree, a laser and a
Proximity on another robot see it, two driven into each other stop
touching, `morsim-server --kinematic` makes every ground robot kinematic,
and the same scene and seed give the same bits.
"""

import json
import math
import time

import pytest

from conftest import component, free_ports

RATE = 60
DISC = math.hypot(0.57, 0.335)  # the disc around an ATRV's footprint


def robot(name, pose, components=(), kinematic=True, properties=None):
    r = {"name": name, "type": "ATRV", "pose": list(pose), "services": False,
         "components": list(components)}
    if kinematic is not None:
        r["kinematic"] = kinematic
    if properties:
        r["properties"] = properties
    return r


def world(start_server, robots, environment="empty", args=()):
    s = {"morsim_scene": 1,
         "environment": {"name": environment, "tick_rate": RATE, "relative_time": True},
         "robots": robots}
    srv = start_server(s, sync=True, args=list(args))
    srv.sync = srv.lockstep()
    srv.svc = srv.client()
    return srv


def data(srv, name):
    return srv.svc.call_ok("d", name, "get_local_data")


def drive(srv, port, v, w):
    """A MotionVW command over its stream, in effect from the next tick:
    the world is held by the lockstep client, so nothing ticks while the
    server reads it."""
    c = srv.client(port)
    c.send(json.dumps({"v": v, "w": w}) + "\n")
    time.sleep(0.3)
    return c


def test_driven_over_its_stream_ends_where_v_t_says(start_server):
    mport = free_ports(1)[0]
    srv = world(start_server, [robot("robot", [1, 2, 0.1, 0, 0, 0], [
        component("robot.pose", "Pose"), component("robot.odo", "Odometry"),
        component("robot.motion", "MotionVW", mport)])])
    p0 = data(srv, "robot.pose")
    c = drive(srv, mport, 1.0, 0.0)
    srv.sync.step(3 * RATE)
    p = data(srv, "robot.pose")
    assert p["x"] - p0["x"] == pytest.approx(3.0, abs=1e-9)
    assert p["y"] == pytest.approx(2.0, abs=1e-12)
    assert p["z"] == pytest.approx(0.1, abs=1e-12)
    # an arc: v = 0.5, w = 0.25 for 4 s, radius 2, a turn of 1 rad
    c.send(json.dumps({"v": 0.5, "w": 0.25}) + "\n")
    time.sleep(0.3)
    srv.sync.step(4 * RATE)
    q = data(srv, "robot.pose")
    assert q["x"] - p["x"] == pytest.approx(2 * math.sin(1.0), abs=1e-9)
    assert q["y"] - p["y"] == pytest.approx(2 * (1 - math.cos(1.0)), abs=1e-9)
    assert q["yaw"] == pytest.approx(1.0, abs=1e-9)
    # Odometry (from the start, in the start frame) agrees with Pose
    odo = data(srv, "robot.odo")
    assert odo["x"] == pytest.approx(q["x"] - p0["x"], abs=1e-6)
    assert odo["y"] == pytest.approx(q["y"] - p0["y"], abs=1e-6)
    assert odo["yaw"] == pytest.approx(q["yaw"], abs=1e-6)
    # a zero command stops it at once
    c.send(json.dumps({"v": 0.0, "w": 0.0}) + "\n")
    time.sleep(0.3)
    srv.sync.step(2)
    r = data(srv, "robot.pose")
    srv.sync.step(RATE)
    assert data(srv, "robot.pose") == dict(r, timestamp=data(srv, "robot.pose")["timestamp"])


def test_laser_and_proximity_see_a_kinematic_robot(start_server):
    mport = free_ports(1)[0]
    srv = world(start_server, [
        robot("a", [0, 0, 0.1, 0, 0, 0], [
            component("a.sick", "Sick", pose=[0, 0, 0.3, 0, 0, 0], properties={"laser_range": 30.0}),
            component("a.prox", "Proximity", properties={"Track": "Catch_me", "Range": 20.0})],
            kinematic=False),
        robot("b", [4, 0, 0.1, 0, 0, 0], [component("b.pose", "Pose"),
                                          component("b.motion", "MotionVW", mport)],
              properties={"Catch_me": True}),
    ])
    srv.sync.step(12)
    scan = data(srv, "a.sick")
    # the middle ray (straight ahead) hits b's rear face, 4 - 0.57 m away
    assert scan["range_list"][90] == pytest.approx(4 - 0.57, abs=1e-3)
    assert data(srv, "a.prox")["near_objects"]["b"] == pytest.approx(4.0, abs=1e-3)
    # b drives away 2 m: both see it where it is
    drive(srv, mport, 1.0, 0.0)
    srv.sync.step(2 * RATE)
    drive(srv, mport, 0.0, 0.0)
    srv.sync.step(12)
    assert data(srv, "b.pose")["x"] == pytest.approx(6.0, abs=1e-9)
    assert data(srv, "a.sick")["range_list"][90] == pytest.approx(6 - 0.57, abs=1e-3)
    assert data(srv, "a.prox")["near_objects"]["b"] == pytest.approx(6.0, abs=1e-3)


def test_two_driven_into_each_other_do_not_overlap(start_server):
    pa, pb = free_ports(2)
    srv = world(start_server, [
        robot("a", [-3, 0, 0.1, 0, 0, 0], [component("a.pose", "Pose"),
                                           component("a.motion", "MotionVW", pa)]),
        robot("b", [3, 0, 0.1, 0, 0, math.pi], [component("b.pose", "Pose"),
                                                  component("b.motion", "MotionVW", pb)]),
    ])
    drive(srv, pa, 1.0, 0.0)
    drive(srv, pb, 1.0, 0.0)
    for _ in range(6):
        srv.sync.step(RATE)
        a, b = data(srv, "a.pose"), data(srv, "b.pose")
        assert math.hypot(a["x"] - b["x"], a["y"] - b["y"]) >= 2 * DISC - 1e-6
    # they met after about 2.3 s and have been pressing since: touching, each
    # pushed back by half, not through
    assert a["x"] == pytest.approx(-DISC, abs=1e-6)
    assert b["x"] == pytest.approx(DISC, abs=1e-6)


def test_a_kinematic_robot_stops_at_walls_and_boxes(start_server):
    """indoors-1/boxes: RedBox (a dynamic 1 x 1 x 1.8 m box) has its near
    face on the plane x = -7.0; a static wall of the scene's `objects` at
    y = 3 (its face at y = 2.9). The robot stops at both, pushing neither."""
    pa, pb = free_ports(2)
    s = {"morsim_scene": 1,
         "environment": {"name": "indoors-1/boxes", "tick_rate": RATE, "relative_time": True},
         "robots": [robot("robot", [-4.5, 0, 0.1, 0, 0, math.pi], [
             component("robot.pose", "Pose"), component("robot.motion", "MotionVW", pa)]),
             robot("side", [-2.0, 0, 0.1, 0, 0, math.pi / 2], [
                 component("side.pose", "Pose"), component("side.motion", "MotionVW", pb)])],
         "objects": [{"name": "wall", "shape": "box", "size": [4, 0.2, 1],
                      "pose": [-2.0, 3.0, 0.5, 0, 0, 0]}]}
    srv = start_server(s, sync=True)
    srv.sync = srv.lockstep()
    srv.svc = srv.client()
    srv.sync.step(RATE)  # the boxes settle
    box0 = srv.svc.call_ok("b", "simulation", "get_scene_objects")["RedBox"]
    drive(srv, pa, 1.0, 0.0)
    drive(srv, pb, 1.0, 0.0)
    srv.sync.step(5 * RATE)
    p = data(srv, "robot.pose")
    assert p["x"] - 0.57 == pytest.approx(-7.0, abs=0.02)
    assert p["y"] == pytest.approx(0.0, abs=0.01)  # the settled box is a little turned
    box1 = srv.svc.call_ok("b", "simulation", "get_scene_objects")["RedBox"]
    assert box1[1] == pytest.approx(box0[1], abs=1e-3)  # not pushed
    q = data(srv, "side.pose")
    assert q["y"] + 0.57 == pytest.approx(2.9, abs=1e-6)  # the ATRV's front at the wall
    assert q["x"] == pytest.approx(-2.0, abs=1e-6)


def test_server_flag_makes_every_ground_robot_kinematic(start_server):
    """With --kinematic, a robot without "kinematic" in the scene is one:
    it stops the very tick its drive ends, where a dynamic ATRV brakes over
    several ticks, and it drives exactly v * t."""
    mport = free_ports(1)[0]
    srv = world(start_server, [robot("robot", [0, 0, 0.1, 0, 0, 0], [
        component("robot.pose", "Pose"), component("robot.motion", "MotionVW", mport)],
        kinematic=None)], args=["--kinematic"])
    drive(srv, mport, 0.7, 0.0)
    srv.sync.step(RATE)
    assert data(srv, "robot.pose")["x"] == pytest.approx(0.7, abs=1e-9)


def crowd_scene(n=30):
    robots = []
    ports = free_ports(n)
    for i in range(n):
        a = 2 * math.pi * i / n
        robots.append(robot(f"r{i}", [8 * math.cos(a), 8 * math.sin(a), 0.1, 0, 0, a + math.pi], [
            component(f"r{i}.pose", "Pose"), component(f"r{i}.motion", "MotionVW", ports[i])]))
    return robots, ports


def test_same_scene_same_seed_same_bits(start_server):
    """30 robots driven to the centre of a ring (a crowd), twice: the same
    poses to the last bit."""
    runs = []
    for _ in range(2):
        robots, ports = crowd_scene()
        srv = world(start_server, robots, args=["--seed", "7"])
        clients = []
        for i, port in enumerate(ports):
            c = srv.client(port)
            c.send(json.dumps({"v": 1.0, "w": 0.1 * (i % 3 - 1)}) + "\n")
            clients.append(c)
        time.sleep(0.5)
        srv.sync.step(10 * RATE)
        poses = []
        for i in range(len(ports)):
            p = data(srv, f"r{i}.pose")
            poses.append((p["x"], p["y"], p["yaw"]))
        runs.append(poses)
        srv.quit()
    assert runs[0] == runs[1]
    # and they crowd without passing through each other (one pass of pushes
    # a step: a few centimetres at most)
    pts = runs[0]
    worst = max(2 * DISC - math.hypot(p[0] - q[0], p[1] - q[1])
                for i, p in enumerate(pts) for q in pts[i + 1:])
    assert worst < 0.1


def test_semantic_camera_and_collision_see_kinematic_robots(start_server):
    """A SemanticCamera on a dynamic robot sees a kinematic robot tagged
    Object; a Collision on a kinematic robot (0.7 m ahead, 0.2 m up, as
    MORSE's collision_testing.py) driven against a static crate reports it."""
    cport, mport = free_ports(2)
    camera = component("a.camera", "SemanticCamera", translate=[0.3, 0.0, 0.2],
                       rotate=[math.pi / 2, math.pi, math.pi / 2])
    s = {"morsim_scene": 1,
         "environment": {"name": "empty", "tick_rate": RATE, "relative_time": True},
         "robots": [robot("a", [0, 0, 0.1, 0, 0, 0], [camera], kinematic=False),
                    robot("b", [4, -1, 0.1, 0, 0, 0], [],
                          properties={"Object": True, "Label": "kin b"}),
                    robot("c", [0, 10, 0.1, 0, 0, 0], [
                        component("c.motion", "MotionVW", mport),
                        component("c.collision", "Collision", cport, pose=[0.7, 0, 0.2, 0, 0, 0],
                                  properties={"only_objects_with_property": "obstacle"})])],
         "objects": [{"name": "crate", "shape": "box", "size": [1, 1, 1.8],
                      "translate": [3.0, 10, 0.9], "properties": {"obstacle": 1}}]}
    srv = start_server(s, sync=True)
    srv.sync = srv.lockstep()
    srv.svc = srv.client()
    srv.sync.step(4)
    objs = data(srv, "a.camera")["visible_objects"]
    assert [o["name"] for o in objs] == ["kin b"]
    assert objs[0]["position"][:2] == pytest.approx([4.0, -1.0], abs=1e-9)
    drive(srv, mport, 1.0, 0.0)
    srv.sync.step(3 * RATE)
    rec = data(srv, "c.collision")
    assert rec["collision"] is True and rec["objects"] == "crate", rec
    det = srv.svc.call_ok("d", "simulation", "get_scene_objects")
    assert det["c"][1][0] == pytest.approx(2.5 - 0.57, abs=1e-6)
