"""A MORSE builder script that mounts components on others (`ptu.append(...)`,
`pose.append(...)`, `arm.append(...)`), run with `from morsim.builder import *`:
`simulation get_scene_objects` lists each under what it is mounted on, as
MORSE listed Blender's hierarchy (ledger CL-27, fixed; doc/compatibility.md,
Jointed components), while `details` lists them all under the robot."""

import pytest

from morsim_testlib import payload

pytestmark = pytest.mark.usefixtures("fresh_scene")

SCRIPT = """\
from morsim.builder import *

robot = ATRV()

ptu = PTU()
ptu.translate(x=0.2, z=1.44)
ptu.add_service('socket')
robot.append(ptu)

cam = Pose('cam')
cam.translate(x=0.1, z=0.06)
ptu.append(cam)

tag = Pose('tag')
tag.translate(y=0.1)
cam.append(tag)

arm = KukaLWR()
arm.translate(x=0.5, z=0.9)
robot.append(arm)

gripper = Gripper('gripper')
gripper.translate(z=1.28)
arm.append(gripper)

odometry = Odometry()
robot.append(odometry)

env = Environment('empty', fastmode=True)
env.add_service('socket')
"""


def kids(entry):
    children, position, orientation = entry
    assert len(position) == 3 and len(orientation) == 4
    return children


def test_mounted_components_nest_in_get_scene_objects(world):
    ns = {}
    exec(compile(SCRIPT, "mounts.py", "exec"), ns)
    doc = ns["env"].scene()
    world.load_scene(doc)
    world.start()
    world.step(2)
    objs = payload(world.request("1 simulation get_scene_objects"))
    robot = kids(objs["robot"])
    assert sorted(robot) == ["robot.arm", "robot.odometry", "robot.ptu"]
    assert list(kids(robot["robot.ptu"])) == ["robot.ptu.cam"]
    cam = kids(robot["robot.ptu"])["robot.ptu.cam"]
    assert list(kids(cam)) == ["robot.ptu.cam.tag"]
    assert kids(kids(cam)["robot.ptu.cam.tag"]) == {}
    assert list(kids(robot["robot.arm"])) == ["robot.arm.gripper"]
    # the builder's poses: each relative to what it is mounted on (the robot
    # still settling: within a millimetre)
    ptu_at, cam_at, tag_at = robot["robot.ptu"][1], cam[1], kids(cam)["robot.ptu.cam.tag"][1]
    assert [cam_at[i] - ptu_at[i] for i in range(3)] == pytest.approx([0.1, 0.0, 0.06], abs=1e-3)
    assert [tag_at[i] - cam_at[i] for i in range(3)] == pytest.approx([0.0, 0.1, 0.0], abs=1e-3)
    details = payload(world.request("2 simulation details"))
    assert sorted(details["robots"][0]["components"]) == [
        "robot.arm", "robot.arm.gripper", "robot.odometry", "robot.ptu", "robot.ptu.cam",
        "robot.ptu.cam.tag"]
