"""MORSE builder scripts with the jointed components (issue 11): the scenes
of MORSE's ptu_testing.py, armature_testing.py and gripper_testing.py run
with the one changed import line; `ptu.append(sensor)` and
`arm.append(gripper)` write the scene's "parent", so what is mounted moves
with the joints."""


import pytest

import morsim.builder as B
from morsim_testlib import payload

pytestmark = pytest.mark.usefixtures("fresh_scene")


PTU_TESTING = """\
from morsim.builder import *

ptu_x = 0.2020
ptu_z = 1.4400

robot = ATRV()

ptu = PTU()
ptu.add_stream('socket')
ptu.translate(x=ptu_x, z=ptu_z)
ptu.add_service('socket')
ptu.properties(Speed = 0.5)
robot.append(ptu)

posture = PTUPosture()
posture.add_stream('socket')
ptu.append(posture)

pose = Pose()
pose.add_service('socket')
ptu.append(pose)

chair = PassiveObject(prefix='RollingChair')
chair.translate(x=ptu_x, y=3, z=0.01)

env = Environment('empty', fastmode = True)
env.add_service('socket')
"""


def test_ptu_testing_scene(world):
    ns = {}
    exec(compile(PTU_TESTING, "ptu_testing.py", "exec"), ns)
    doc = ns["env"].scene()
    comps = {c["name"]: c for c in doc["robots"][0]["components"]}
    assert comps["robot.ptu.posture"]["parent"] == "robot.ptu"
    assert comps["robot.ptu.pose"]["parent"] == "robot.ptu"
    assert "parent" not in comps["robot.ptu"]
    world.load_scene(doc)
    world.start()
    details = payload(world.request("1 simulation details"))
    types = details["robots"][0]["components"]
    assert types["robot.ptu"]["type"] == "PTU" and types["robot.ptu.posture"]["type"] == "PTUPosture"
    conf = payload(world.request("2 robot.ptu get_configurations"))["configurations"]
    assert conf["Speed"] == 0.5 and conf["Tolerance"] == 0.01 and conf["Manual"] is False
    # (look_at_object is asynchronous: over sockets, tests/integration/test_joints.py)
    world.step(2)
    pose = payload(world.request("3 robot.ptu.pose get_local_data"))
    assert abs(pose["x"] - 0.2020) < 1e-3 and abs(pose["z"] - (1.44 + 0.1)) < 1e-2


GRIPPER_TESTING = """\
from morsim.builder import *

robot = ATRV('robot')

arm = KukaLWR()
robot.append(arm)
arm.translate(x=0.5, z=0.9)
arm.add_stream('socket')
arm.add_service('socket')

gripper = Gripper('gripper')
gripper.translate(z=1.28)
arm.append(gripper)
gripper.properties(Angle = 180.0, Distance=2.0)
gripper.add_service('socket')

arm_pose = ArmaturePose()
arm.append(arm_pose)
arm_pose.add_stream('socket')

tape1 = PassiveObject(prefix='BlackVideotape')
tape1.properties(Object = True, Graspable = True, Label = "BlackTape")
tape1.translate(x=5, y=0, z=0)

env = Environment('empty', fastmode=True)
env.add_service('socket')
"""


def test_gripper_testing_scene(world):
    ns = {}
    exec(compile(GRIPPER_TESTING, "gripper_testing.py", "exec"), ns)
    doc = ns["env"].scene()
    comps = {c["name"]: c for c in doc["robots"][0]["components"]}
    assert comps["robot.arm.gripper"]["parent"] == "robot.arm"
    assert comps["robot.arm.gripper"]["translate"] == [0.5, 0.0, 2.18]
    world.load_scene(doc)
    world.start()
    details = payload(world.request("1 simulation details"))
    assert details["robots"][0]["components"]["robot.arm"]["type"] == "Armature"  # as MORSE's
    assert payload(world.request("2 robot.arm get_joints")) == [f"kuka_{i}" for i in range(1, 8)]
    assert payload(world.request("3 robot.arm.gripper grab")) is None  # pointing up
    # the arm horizontal: tape1 (5, 0, 0) is 2 m beyond the gripper's reach (at x = 1.47)
    assert payload(world.request("4 robot.arm set_rotation [\"kuka_2\", -1.57]")) is None
    world.step(2)
    assert payload(world.request("5 robot.arm.gripper grab")) is None
    assert payload(world.request("6 simulation set_object_position [\"tape1\", [2.5, 0, 0]]")) is None
    world.step(2)
    assert payload(world.request("7 robot.arm.gripper grab")) == "tape1"
    assert payload(world.request("8 robot.arm.gripper release")) is True


def test_armature_of_the_kuka_model(world):
    """MORSE's Armature(model_name="kuka_lwr") is what KukaLWR() builds; no
    other armature model exists in morsim."""
    from morsim import errors

    ns = {}
    exec(compile("from morsim.builder import *\n"
                 "robot = ATRV()\n"
                 "arm = Armature(model_name='kuka_lwr')\n"
                 "robot.append(arm)\n"
                 "arm.add_service('socket')\n"
                 "env = Environment('empty')\n", "armature.py", "exec"), ns)
    doc = ns["env"].scene()
    assert doc["robots"][0]["components"][0]["type"] == "KukaLWR"
    assert doc["robots"][0]["components"][0]["name"] == "robot.arm"
    world.load_scene(doc)
    world.start()
    assert payload(world.request("1 robot.arm get_joints"))[0] == "kuka_1"
    with pytest.raises(errors.NotSupportedError, match="kuka_lwr"):
        B.Armature(model_name="my_arm")
    with pytest.raises(errors.NotSupportedError):
        B.Armature(armature_name="my_armature")
    with pytest.raises(errors.MorseBuilderError, match="either the name of an armature"):
        B.Armature()
