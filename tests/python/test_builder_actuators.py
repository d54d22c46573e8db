"""MORSE builder scripts with the motion and force actuators (issue 11):
the scenes of MORSE's xyw_testing.py, teleport_testing.py,
destination_testing.py, external_force_testing.py and drag_testing.py run
with the one changed import line (an ATRV where MORSE flew an RMax, and
without the Blender-only `_bpy_object.game.lock_location_z`), and act once
started; Drag cannot be streamed, as in MORSE."""

import json
import math

import pytest

import morsim.builder as B
from morsim.errors import MorseBuilderUnexportableError
from morsim_testlib import payload, run_script

pytestmark = pytest.mark.usefixtures("fresh_scene")


XYW_TESTING = """\
from morsim.builder import *

robot = ATRV()

pose = Pose()
robot.append(pose)
pose.add_stream('socket')

motion = MotionXYW('motion')
robot.append(motion)
motion.add_stream('socket')
motion.add_service('socket')

teleport = Teleport()
robot.append(teleport)
teleport.add_stream('socket')
teleport.add_service('socket')

env = Environment('empty', fastmode = True)
env.add_service('socket')
"""


def test_xyw_testing_scene_and_teleport(world):
    doc = run_script(XYW_TESTING, "xyw_testing.py")
    comps = {c["name"]: c for c in doc["robots"][0]["components"]}
    assert comps["robot.motion"]["type"] == "MotionXYW"
    assert comps["robot.teleport"]["type"] == "Teleport"
    world.load_scene(doc)
    world.start()
    details = payload(world.request("1 simulation details"))
    types = details["robots"][0]["components"]
    assert types["robot.motion"]["type"] == "MotionXYW"
    assert types["robot.teleport"]["type"] == "Teleport"
    # MORSE's harness: teleport, then let go
    assert payload(world.request('2 robot.teleport translate [1.5, -2.0, 1.0]')) is None
    world.step(1)
    p = world.get_pose("robot")
    assert (abs(p.x - 1.5) < 1e-9 and abs(p.y + 2.0) < 1e-9 and abs(p.z - 1.1) < 0.005), \
        (p.x, p.y, p.z)
    assert payload(world.request('3 simulation deactivate ["robot.teleport"]')) is None
    world.step(60)
    assert abs(world.get_pose("robot").z - 0.1) < 0.01  # it fell back to the ground
    assert world.get_data("robot.motion") == {"x": 0.0, "y": 0.0, "w": 0.0}


DESTINATION_TESTING = """\
from morsim.builder import *
import math

robot = ATRV('robot')
robot.translate(0.0, 0.0, 0.0)
robot.rotate(z=math.pi / 2)

pose = Pose()
pose.add_stream('socket')
robot.append(pose)

destination = Destination('destination')
robot.append(destination)
destination.add_stream('socket')
destination.add_service('socket')
destination.properties(Speed=2.0, Tolerance=0.3, RemainAtDestination = True)

env = Environment('empty', fastmode = True)
env.add_service('socket')
"""


def test_destination_testing_scene(world):
    doc = run_script(DESTINATION_TESTING, "destination_testing.py")
    world.load_scene(doc)
    world.start()
    props = payload(world.request("1 robot.destination get_properties"))["properties"]
    assert props["Speed"] == [2.0, "", "(no documentation available yet)", "_speed"]
    assert props["Tolerance"][0] == 0.3
    assert props["RemainAtDestination"][0] is True
    assert props["ControlType"][0] == "Velocity"
    assert payload(world.request("2 robot.destination get_status")) == "Stop"
    goal = world.get_data("robot.destination")
    assert list(goal) == ["x", "y", "z"] and abs(goal["z"] - 0.1) < 1e-6


EXTERNAL_FORCE_TESTING = """\
from morsim.builder import *

robot_ref = ATRV()
robot_ref.translate(z = 1.0)

force = ForceTorque()
robot_ref.append(force)
force.add_stream('socket')

robot = ATRV()
robot.translate(y = 5.0)
robot.translate(z = 1.0)

force2 = ForceTorque()
robot.append(force2)
force2.name = 'force'
force2.add_stream('socket')

wind = ExternalForce()
robot.append(wind)
wind.add_stream('socket')

orientation = Orientation()
orientation.properties(speed = 0.5)
robot.append(orientation)
orientation.add_service('socket')

env = Environment('empty', fastmode = True)
"""


def test_external_force_testing_scene(world):
    doc = run_script(EXTERNAL_FORCE_TESTING, "external_force_testing.py")
    names = sorted(c["name"] for r in doc["robots"] for c in r["components"])
    assert names == ["robot.force", "robot.orientation", "robot.wind", "robot_ref.force"]
    world.load_scene(doc)
    world.start()
    assert world.get_data("robot.wind") == {"force": [0.0, 0.0, 0.0], "torque": [0.0, 0.0, 0.0]}
    props = payload(world.request("1 robot.orientation get_properties"))["properties"]
    assert props["speed"][0] == 0.5 and props["tolerance"][0] == 0.02
    world.step(30)
    p = world.get_pose("robot")
    # nothing pushes it yet: settling on its wheels moves it by solver noise only (micrometres,
    # microradians with 10 QuickStep iterations)
    assert abs(p.x) < 1e-4 and abs(p.yaw) < 1e-4


DRAG_TESTING = """\
from morsim.builder import *

robot = ATRV()
robot.translate(y = 5.0)
robot.translate(z = 1.0)

force2 = ForceTorque()
robot.append(force2)
force2.name = 'force'
force2.add_stream('socket')

drag = Drag()
drag.properties(DragCoeffX = 1.0)
robot.append(drag)

env = Environment('empty', fastmode = True)
"""


def test_drag_testing_scene(world):
    doc = run_script(DRAG_TESTING, "drag_testing.py")
    comps = {c["name"]: c for c in doc["robots"][0]["components"]}
    assert comps["robot.drag"]["type"] == "Drag"
    assert comps["robot.drag"]["properties"] == {"DragCoeffX": 1.0}
    world.load_scene(doc)
    world.start()
    world.step(10)


def test_orientation_speed_infinity_from_the_builder(world):
    """MORSE's default, float('inf'), can be given back (json.dumps writes
    Infinity; the library takes it for this property only)."""
    robot = B.ATRV()
    orientation = B.Orientation()
    orientation.properties(speed=float("inf"), tolerance=0.05)
    robot.append(orientation)
    orientation.add_service("socket")
    env = B.Environment("empty")
    world.load_scene(env.scene())
    world.start()
    props = payload(world.request("1 robot.orientation get_properties"))["properties"]
    assert props["speed"][0] == float("inf") and props["tolerance"][0] == 0.05
    with pytest.raises(TypeError):
        B.Orientation().properties(speed=float("nan"))


def test_drag_cannot_be_streamed():
    robot = B.ATRV()
    drag = B.Drag()
    robot.append(drag)
    with pytest.raises(MorseBuilderUnexportableError):
        drag.add_stream("socket")
