"""The jointed components over real sockets (issue 11): PTU, PTUPosture,
KukaLWR (MORSE's Armature), ArmaturePose and Gripper in one lockstep
scene at 60 Hz, so that every figure is exact in ticks.

* set_pan_tilt with Speed 0.5 rad/s reaches 1 rad in the 2 s the speed
  gives, half way after 1 s, and PTUPosture reads it;
* look_at_point aims the unit: pan = atan2(dy, dx), tilt = -atan2(dz, d);
* a Pose mounted on the PTU ("parent") turns with it;
* KukaLWR set_rotation moves a joint, ArmaturePose reports it, a rotation
  beyond the joint's limit is clamped to it as MORSE does;
* the Gripper grabs the Graspable box in its reach and not the one out of
  it, carries it as the arm moves, and release drops it.
"""

import math

import pytest

from conftest import component, scene

RATE = 60

PTU = [0.2, 0.0, 1.44]  # the unit in the robot, as in MORSE's ptu_testing.py


def ticks(seconds):
    return round(seconds * RATE)


@pytest.fixture
def world(start_server):
    comps = [
        component("robot.ptu", "PTU", translate=PTU, properties={"Speed": 0.5}),
        component("robot.ptu.posture", "PTUPosture", parent="robot.ptu", translate=PTU),
        component("robot.ptu.pose", "Pose", parent="robot.ptu", translate=PTU),
        component("robot.base", "Pose", translate=PTU),
        component("robot.arm", "KukaLWR", translate=[0.5, 0.0, 0.9]),
        component("robot.arm.arm_pose", "ArmaturePose", parent="robot.arm",
                  translate=[0.5, 0.0, 0.9]),
        component("robot.arm.gripper", "Gripper", parent="robot.arm",
                  translate=[0.5, 0.0, 2.18], properties={"Angle": 180.0, "Distance": 2.0}),
    ]
    s = scene(comps, environment={"tick_rate": RATE, "relative_time": True})
    box = {"shape": "box", "size": [0.2, 0.1, 0.05], "mass": 0.2}
    s["objects"] = [
        dict(box, name="tape1", translate=[2.0, 0.0, 0.025],
             properties={"Graspable": True, "Label": "BlackTape"}),
        dict(box, name="tape2", translate=[-5.0, 0.0, 0.025], properties={"Graspable": True}),
    ]
    srv = start_server(s, sync=True)
    srv.sync = srv.lockstep()
    srv.svc = srv.client()
    srv.sync.step(ticks(0.5))  # everything settles
    return srv


def data(world, name):
    return world.svc.call_ok("d", name, "get_local_data")


def start_async(world, line):
    """Sends an async request on a client of its own; the sync request
    behind it on the same connection proves the server has read it."""
    c = world.client()
    c.send(line + "\n" + "sync simulation list_robots\n")
    assert c.readline().startswith("sync SUCCESS")
    return c


def run_until_answered(world, client, max_seconds):
    """Steps one tick at a time until `client` has its answer; (ticks, answer).
    After each tick a sync request on the same connection: its answer comes
    after the async one if that one was sent."""
    for n in range(1, ticks(max_seconds) + 1):
        world.sync.step(1)
        client.send("probe simulation list_robots\n")
        line = client.readline()
        if line.startswith("probe SUCCESS"):
            continue
        assert client.readline().startswith("probe SUCCESS")
        return n, line
    pytest.fail(f"no answer in {max_seconds} s")


def test_set_pan_tilt_at_speed_and_posture(world):
    c = start_async(world, "a robot.ptu set_pan_tilt [1.0, 0.0]")
    world.sync.step(ticks(1.0))
    # 0.5 rad/s: half way after one second
    assert abs(data(world, "robot.ptu.posture")["pan"] - 0.5) < 0.01
    n, answer = run_until_answered(world, c, 3.0)
    assert answer == "a SUCCESS"
    # the rest of the 2 s the speed gives (within the 0.01 rad tolerance)
    assert abs((ticks(1.0) + n) - ticks(2.0)) <= 3, n
    posture = data(world, "robot.ptu.posture")
    assert abs(posture["pan"] - 1.0) < 0.01 and abs(posture["tilt"]) < 1e-12
    pan, tilt = world.svc.call_ok("g", "robot.ptu", "get_pan_tilt")
    assert (pan, tilt) == (posture["pan"], posture["tilt"])
    # the Pose mounted on the unit turned with it; the one beside it did not
    assert abs(data(world, "robot.ptu.pose")["yaw"] - pan) < 1e-3
    assert abs(data(world, "robot.base")["yaw"]) < 1e-3


def test_look_at_point(world):
    base = data(world, "robot.base")
    x, y, z = base["x"], base["y"], base["z"]
    for target, pan, tilt in (((x + 1, y, z), 0.0, 0.0),
                              ((x, y + 1, z), math.pi / 2, 0.0),
                              ((x + 1, y - 1, z - 1), -math.pi / 4, math.atan2(1, math.sqrt(2)))):
        c = start_async(world, "l robot.ptu look_at_point " + str(list(target)))
        n, answer = run_until_answered(world, c, 6.0)
        assert answer == "l SUCCESS"
        got_pan, got_tilt = world.svc.call_ok("g", "robot.ptu", "get_pan_tilt")
        assert abs(got_pan - math.atan2(target[1] - y, target[0] - x)) < 0.015
        assert abs(got_pan - pan) < 0.015 and abs(got_tilt - tilt) < 0.015, (target, got_pan,
                                                                            got_tilt)
        pose = data(world, "robot.ptu.pose")
        assert abs(pose["yaw"] - got_pan) < 1e-3 and abs(pose["pitch"] - got_tilt) < 1e-3


def test_kuka_set_rotation_and_limits(world):
    assert world.svc.call_ok("j", "robot.arm", "get_joints") == [f"kuka_{i}" for i in range(1, 8)]
    assert world.svc.call_ok("1", "robot.arm", "set_rotation", ["kuka_2", 1.0]) is None
    world.sync.step(2)
    pose = data(world, "robot.arm.arm_pose")
    assert pose["kuka_2"] == 1.0
    assert all(pose[f"kuka_{i}"] == 0.0 for i in (1, 3, 4, 5, 6, 7))
    lo, hi = world.svc.call_ok("l", "robot.arm", "get_IK_limits", ["kuka_2"])
    assert (lo, hi) == (-2.0943961143493652, 2.0943961143493652)  # 120 degrees
    assert world.svc.call_ok("2", "robot.arm", "set_rotation", ["kuka_2", 4000]) is None
    world.sync.step(2)
    assert data(world, "robot.arm.arm_pose")["kuka_2"] == hi  # clamped, as MORSE's (2.09)
    assert world.svc.call("3", "robot.arm", "set_rotation", ["pipo", 0]) == \
        '3 FAILED "Joint <pipo> does not exist in armature robot.arm"'


def scene_position(world, name):
    return world.svc.call_ok("o", "simulation", "get_scene_objects")[name][1]


def test_gripper_grabs_in_reach_carries_and_drops(world):
    # pointing up: nothing is in the cone (tape1 is below the gripper)
    assert world.svc.call_ok("a", "robot.arm.gripper", "grab") is None
    # the arm horizontal towards -x: tape2 is 4.5 m off, out of reach
    assert world.svc.call_ok("1", "robot.arm", "set_rotations", [[math.pi, -1.57]]) is None
    world.sync.step(2)
    assert world.svc.call_ok("b", "robot.arm.gripper", "grab") is None
    # towards +x: tape1 is 1.4 m off, in reach
    assert world.svc.call_ok("2", "robot.arm", "set_rotation", ["kuka_1", 0.0]) is None
    world.sync.step(2)
    assert world.svc.call_ok("c", "robot.arm.gripper", "grab") == "tape1"
    assert world.svc.call_ok("d", "robot.arm.gripper", "grab") == "tape1"  # already held
    assert scene_position(world, "tape1")[2] < 0.1
    # the arm back up at RotationSpeed: the tape goes up with the gripper
    c = start_async(world, "r robot.arm rotate [\"kuka_2\", 0.0]")
    n, answer = run_until_answered(world, c, 5.0)
    assert answer == "r SUCCESS"
    lifted = scene_position(world, "tape1")
    assert lifted[2] > 2.0, lifted
    assert world.svc.call_ok("e", "robot.arm.gripper", "release") is True
    assert world.svc.call_ok("f", "robot.arm.gripper", "release") is None  # False: bare SUCCESS
    world.sync.step(ticks(2.0))
    dropped = scene_position(world, "tape1")
    assert dropped[2] < 0.1, dropped
    assert scene_position(world, "tape2") == pytest.approx([-5.0, 0.0, 0.025], abs=0.01)
