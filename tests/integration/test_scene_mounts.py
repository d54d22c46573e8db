"""simulation get_scene_objects and set_object_position with mounted
components, over real sockets (ledger CL-27, fixed; doc/compatibility.md,
Jointed components): an ATRV carrying a PTU with a PTUPosture and a Pose on
it (the scene's "parent", MORSE's ptu.append(...)), a Pose beside it, and a
KukaLWR with an ArmaturePose and a Gripper on its end effector, in lockstep
at 60 Hz.

* each mounted component is listed among its mount's children (in Blender
  under the PTU's TiltBase, the arm's end_effector: model parts, which
  morsim does not list), the others among the robot's; `details` still
  lists them all under the robot;
* the pose listed for the Pose on the PTU is the world pose its own
  sensor reads, the pan included; the one beside it does not turn;
* set_object_position puts the mounted Pose where it is told with the unit
  panned, and it turns with the unit from there; moving the PTU carries
  what is mounted on it.
"""

import math

import pytest

from conftest import component, scene

RATE = 60
PTU = [0.2, 0.0, 1.44]


def ticks(seconds):
    return round(seconds * RATE)


@pytest.fixture
def world(start_server):
    comps = [
        component("robot.ptu", "PTU", translate=PTU, properties={"Speed": 2.0}),
        component("robot.ptu.posture", "PTUPosture", parent="robot.ptu", translate=PTU),
        component("robot.ptu.pose", "Pose", parent="robot.ptu", translate=[0.3, 0.0, 1.5]),
        component("robot.base", "Pose", translate=PTU),
        component("robot.arm", "KukaLWR", translate=[0.5, 0.0, 0.9]),
        component("robot.arm.arm_pose", "ArmaturePose", parent="robot.arm",
                  translate=[0.5, 0.0, 0.9]),
        component("robot.arm.gripper", "Gripper", parent="robot.arm",
                  translate=[0.5, 0.0, 2.18]),
    ]
    srv = start_server(scene(comps, environment={"tick_rate": RATE, "relative_time": True}),
                       sync=True)
    srv.sync = srv.lockstep()
    srv.svc = srv.client()
    srv.sync.step(ticks(0.5))  # the robot settles
    return srv


def objects(world):
    return world.svc.call_ok("o", "simulation", "get_scene_objects")


def children(entry):
    kids, pos, quat = entry
    assert len(pos) == 3 and len(quat) == 4
    return kids


def pan_to(world, pan):
    c = world.client()
    c.send(f"a robot.ptu set_pan_tilt [{pan!r}, 0.0]\n")
    for _ in range(ticks(3.0)):
        world.sync.step(1)
        c.send("probe simulation list_robots\n")
        line = c.readline()
        if line.startswith("probe SUCCESS"):
            continue
        assert line == "a SUCCESS"
        assert c.readline().startswith("probe SUCCESS")
        break
    else:
        pytest.fail("set_pan_tilt did not finish")
    world.sync.step(2)
    got, tilt = world.svc.call_ok("g", "robot.ptu", "get_pan_tilt")
    assert abs(got - pan) < 0.011 and tilt == 0.0
    return got


def yaw_of(quat):
    x, y, z, w = quat
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def ptu_pose_entry(world):
    return children(children(objects(world)["robot"])["robot.ptu"])["robot.ptu.pose"]


def test_mounted_components_are_listed_under_their_mount(world):
    objs = objects(world)
    assert list(objs) == ["robot"]
    robot = children(objs["robot"])
    assert list(robot) == ["robot.ptu", "robot.base", "robot.arm"]
    ptu = children(robot["robot.ptu"])
    assert list(ptu) == ["robot.ptu.posture", "robot.ptu.pose"]
    assert all(children(e) == {} for e in ptu.values())
    arm = children(robot["robot.arm"])
    assert list(arm) == ["robot.arm.arm_pose", "robot.arm.gripper"]
    assert children(robot["robot.base"]) == {}
    details = world.svc.call_ok("d", "simulation", "details")
    assert list(details["robots"][0]["components"]) == [
        "robot.ptu", "robot.ptu.posture", "robot.ptu.pose", "robot.base", "robot.arm",
        "robot.arm.arm_pose", "robot.arm.gripper"]


def test_the_listed_pose_is_the_one_the_mounted_sensor_reads(world):
    at_rest = ptu_pose_entry(world)
    pan = pan_to(world, 0.9)
    entry = ptu_pose_entry(world)
    data = world.svc.call_ok("d", "robot.ptu.pose", "get_local_data")
    assert entry[1] == pytest.approx([data["x"], data["y"], data["z"]], abs=1e-9)
    assert yaw_of(entry[2]) == pytest.approx(data["yaw"], abs=1e-9)
    assert data["yaw"] == pytest.approx(pan, abs=1e-3)  # the robot stands straight
    # 0.1 m ahead of the unit's axis, turned by the pan about it
    base = children(objects(world)["robot"])["robot.base"]
    dx, dy = entry[1][0] - base[1][0], entry[1][1] - base[1][1]
    assert (dx, dy) == pytest.approx((0.1 * math.cos(pan), 0.1 * math.sin(pan)), abs=1e-3)
    assert entry[1] != pytest.approx(at_rest[1], abs=1e-3)
    assert yaw_of(base[2]) == pytest.approx(0.0, abs=1e-3)


def test_set_object_position_of_a_mounted_component(world):
    pan = pan_to(world, 0.9)
    base = children(objects(world)["robot"])["robot.base"][1]
    to = [base[0] + 0.5, base[1] - 0.25, base[2] + 0.5]
    assert world.svc.call("m", "simulation", "set_object_position", ["robot.ptu.pose", to]) \
        == "m SUCCESS"
    entry = ptu_pose_entry(world)
    assert entry[1] == pytest.approx(to, abs=1e-9)
    assert yaw_of(entry[2]) == pytest.approx(pan, abs=1e-3)  # its orientation kept
    world.sync.step(1)
    data = world.svc.call_ok("d", "robot.ptu.pose", "get_local_data")
    assert [data["x"], data["y"], data["z"]] == pytest.approx(to, abs=1e-6)
    # the pan back to 0 turns it by -pan about the unit's axis
    back = pan_to(world, 0.0)
    c, s = math.cos(back - pan), math.sin(back - pan)
    rx, ry = to[0] - base[0], to[1] - base[1]
    entry = ptu_pose_entry(world)
    assert entry[1] == pytest.approx([base[0] + c * rx - s * ry, base[1] + s * rx + c * ry, to[2]],
                                     abs=1e-3)
    assert yaw_of(entry[2]) == pytest.approx(back, abs=1e-3)


def test_moving_the_unit_carries_what_is_mounted_on_it(world):
    pan_to(world, 0.9)
    robot = children(objects(world)["robot"])
    ptu, pose = robot["robot.ptu"][1], children(robot["robot.ptu"])["robot.ptu.pose"][1]
    up = [ptu[0], ptu[1], ptu[2] + 0.5]
    assert world.svc.call("u", "simulation", "set_object_position", ["robot.ptu", up]) \
        == "u SUCCESS"
    robot = children(objects(world)["robot"])
    assert robot["robot.ptu"][1] == pytest.approx(up, abs=1e-9)
    moved = children(robot["robot.ptu"])["robot.ptu.pose"][1]
    assert moved == pytest.approx([pose[0], pose[1], pose[2] + 0.5], abs=1e-9)
    # the one beside it stays
    assert robot["robot.base"][1][2] == pytest.approx(ptu[2], abs=1e-6)
