"""MORSE builder scripts with the perception sensors and the noise
modifiers (issue 12): MORSE's semantic_camera_testing.py scene runs with
the one changed import line and reads what MORSE's test asserts (BlueBox
from (0, 0) at yaw 5 pi / 4, RedBox relative from (-5, 0) at yaw pi); the
camera's pre-rotation and rotate() permutation; OdometryNoise through
MORSE's alter(classpath=...)."""

import math

import pytest

import morsim.builder as B
from morsim_testlib import payload, run_script

pytestmark = pytest.mark.usefixtures("fresh_scene")


# MORSE's testing/base/semantic_camera_testing.py setUpEnv (the robot
# placed where the test teleports it).
SEMANTIC_TESTING = """\
from morsim.builder import *
import math

robot = ATRV()
robot.translate(x=%(x)r)
robot.rotate(z=%(yaw)r)
camera = SemanticCamera()
%(props)s
robot.append(camera)
camera.translate(x=0.3, z=0.762)
camera.add_stream('socket')
motion = Teleport()
robot.append(motion)
motion.add_stream('socket')
env = Environment('indoors-1/boxes')
env.add_service('socket')
"""


def semantic(world, x, yaw, props=""):
    doc = run_script(SEMANTIC_TESTING % {"x": x, "yaw": yaw, "props": props},
                     "semantic_camera_testing.py")
    cam = doc["robots"][0]["components"][0]
    assert cam["type"] == "SemanticCamera"
    assert cam["rotate"] == pytest.approx([math.pi / 2, math.pi, math.pi / 2])
    world.load_scene(doc)
    world.start()
    world.step(1)
    return world.get_data("robot.camera")["visible_objects"]


def test_semantic_camera_testing_blue_box(world):
    objects = semantic(world, 0.0, 5.0 / 4.0 * math.pi)
    assert len(objects) == 1
    assert objects[0]["name"] == "BlueBox"
    assert objects[0]["position"][0] == pytest.approx(-3.48, abs=0.1)
    assert objects[0]["position"][1] == pytest.approx(-3.0, abs=0.1)


def test_semantic_camera_relative_testing_red_box(world):
    objects = semantic(world, -5.0, math.pi, "camera.properties(relative=True)")
    assert len(objects) == 1
    assert objects[0]["name"] == "RedBox"
    for got, want in zip(objects[0]["position"], [0, -0.2, 2.2]):
        assert got == pytest.approx(want, abs=0.1)
    for k, v in {"x": 0.5, "y": 0.5, "z": -0.5, "w": 0.5}.items():
        assert objects[0]["orientation"][k] == pytest.approx(v, abs=0.1)


def test_camera_rotate_is_permuted_after_the_pre_rotation():
    cam = B.SemanticCamera()
    assert cam.rotation_euler == pytest.approx([math.pi / 2, math.pi, math.pi / 2])
    cam.rotate(x=0.1, y=0.2, z=0.3)  # y -> x, z -> y, x -> z
    assert cam.rotation_euler == pytest.approx([math.pi / 2 + 0.2, math.pi + 0.3,
                                                math.pi / 2 + 0.1])
    # other sensors are not permuted
    pose = B.Pose()
    pose.rotate(x=0.1, y=0.2, z=0.3)
    assert pose.rotation_euler == pytest.approx([0.1, 0.2, 0.3])


def test_odometry_noise_by_morse_classpath(world):
    robot = B.ATRV()
    odo = B.Odometry()
    robot.append(odo)
    odo.add_service("socket")
    odo.alter(classpath="morse.modifiers.odometry_noise.OdometryNoiseModifier", factor=1.5)
    odo.alter("Noise", pos_std=0.0, rot_std=0.0)
    doc = B.Environment("empty", fastmode=True).scene()
    mods = doc["robots"][0]["components"][0]["modifiers"]
    assert mods == [{"name": "OdometryNoise", "properties": {"factor": 1.5}},
                    {"name": "Noise", "properties": {"pos_std": 0.0, "rot_std": 0.0}}]
    world.load_scene(doc)
    world.start()
    world.step(1)
    name = doc["robots"][0]["components"][0]["name"]
    assert payload(world.request("1 %s reset_noise" % name)) is None
    # an unknown class is still refused
    with pytest.raises(B.NotSupportedError):
        odo.alter(classpath="my.own.Modifier")


VELODYNE_SCRIPT = """\
from morsim.builder import *

robot = ATRV()
velodyne = VelodyneRayCast()
velodyne.translate(z=0.9)
velodyne.create_laser_arc()
robot.append(velodyne)
velodyne.add_stream('socket')
vlp = VLP16_180()
vlp.translate(z=1.2)
robot.append(vlp)
vlp.add_stream('socket')
env = Environment('indoors-1/boxes', fastmode=True)
"""


def test_velodyne_and_vlp16_builder_script(world):
    doc = run_script(VELODYNE_SCRIPT, "velodyne.py")
    types = [c["type"] for c in doc["robots"][0]["components"]]
    assert types == ["VelodyneRayCast", "VLP16_180"]
    world.load_scene(doc)
    world.start()
    world.step(1)
    names = [c["name"] for c in doc["robots"][0]["components"]]
    vel, vlp = (world.get_data(n) for n in names)
    assert len(vel["range_list"]) == 64 and len(vel["point_list"]) == 64
    assert len(vlp["range_list"]) == 16 * 900
    # indoors-1's floor is under both: the lowest rays meet it
    assert vel["range_list"][0] < 50.0 and vlp["range_list"][15 * 900 + 450] < 20.0
    details = payload(world.request("1 simulation details"))
    comps = details["robots"][0]["components"]
    assert comps[names[0]]["type"] == "LaserScannerRotationZ"
    assert comps[names[1]]["type"] == "DepthCameraAggregator"
