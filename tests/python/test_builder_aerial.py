"""MORSE builder scripts with the aerial and vehicle types (issue 12): the
scenes of MORSE's rotorcraft_waypoint_testing.py, stabilized_quadrirotor_
testing.py, steer_force_testing.py, submarine_testing.py and
rmax_velocity.py (its testing/ folder) run with the one changed import
line (without the Blender-only bpymorse calls of the submarine's), and fly
or drive once started."""

import math

import pytest

from morsim_testlib import payload, run_script

pytestmark = pytest.mark.usefixtures("fresh_scene")


def start(world, doc):
    """Loads and starts the scene without its streams (no port from 60000
    on is bound by a test)."""
    for r in doc["robots"]:
        for c in r["components"]:
            c.pop("stream", None)
    world.load_scene(doc)
    world.start()
    world.step(1)  # the sensors have read once


def pose(world, name="robot.pose"):
    return world.get_data(name)


ROTORCRAFT_WAYPOINT_TESTING = """\
from morsim.builder import *

robot = Quadrotor('robot')
robot.translate(x = -1.24, y=1.70, z=1.81)

pose = Pose()
robot.append(pose)
pose.add_stream('socket')

motion = RotorcraftWaypoint('motion')
robot.append(motion)
motion.add_stream('socket')
motion.add_service('socket')

wp_target = Sphere('wp_target')

env = Environment('empty', fastmode = True)
env.add_service('socket')
"""


def test_rotorcraft_waypoint_testing(world):
    doc = run_script(ROTORCRAFT_WAYPOINT_TESTING, "rotorcraft_waypoint_testing.py")
    assert doc["robots"][0]["type"] == "Quadrotor"
    start(world, doc)
    details = payload(world.request("1 simulation details"))
    assert details["robots"][0]["components"]["robot.motion"]["type"] == "RotorcraftWaypoint"
    p = pose(world)
    assert abs(p["x"] + 1.24) < 0.05 and abs(p["z"] - 1.81) < 0.05
    assert payload(world.request("s robot.motion setdest [10.0, 5.0, 10.0, 1.0, 0.5]")) is True
    world.step(600)
    p = pose(world)
    assert math.dist((p["x"], p["y"], p["z"]), (10, 5, 10)) < 0.5 and abs(p["yaw"] - 1) < 0.05, p


STABILIZED_QUADRIROTOR_TESTING = """\
from morsim.builder import *

robot = QUAD2012('robot')

pose = Pose()
pose.add_stream('socket')
robot.append(pose)

motion = StabilizedQuadrotor('motion')
robot.append(motion)
motion.add_stream('socket')

env = Environment('empty', fastmode = True)
env.add_service('socket')
"""


def test_stabilized_quadrirotor_testing(world):
    doc = run_script(STABILIZED_QUADRIROTOR_TESTING, "stabilized_quadrirotor_testing.py")
    assert doc["robots"][0]["type"] == "QUAD2012"
    start(world, doc)
    world.step(60)
    p = pose(world)
    assert p["z"] == 0.0 and p["x"] == 0.0, p  # h_c 0: it hovers where it is


STEER_FORCE_TESTING = """\
from morsim.builder import *

robot = Hummer('robot')

pose = Pose()
pose.add_stream('socket')
robot.append(pose)

steer_force = SteerForce()
robot.append(steer_force)
steer_force.add_stream('socket')

env = Environment('land-1/rosace_1', fastmode = True)
env.set_physics_step_sub(1)
env.set_camera_location([50.0, -20.0, 50.0])
"""


def test_steer_force_testing_scene():
    doc = run_script(STEER_FORCE_TESTING, "steer_force_testing.py")
    r = doc["robots"][0]
    assert r["type"] == "Hummer"
    assert [c["type"] for c in r["components"]] == ["Pose", "SteerForce"]
    assert [c["name"] for c in r["components"]] == ["robot.pose", "robot.steer_force"]


SUBMARINE_TESTING = """\
from morsim.builder import *

robot = Submarine()
robot.translate(0.0, 200.0, 20.0)

pose = Pose()
pose.add_stream('socket')
robot.append(pose)

destination = Destination('destination')
robot.append(destination)
destination.add_stream('socket')
destination.properties(Speed=2.0, Tolerance=0.3, RemainAtDestination = True)

env = Environment('empty', fastmode = True)
env.set_camera_clip(clip_end=1000)
env.set_camera_location([60,150,150])
env.set_camera_rotation([.2,0,0])
"""


def test_submarine_testing(world):
    """20 m up rather than MORSE's 20 m down (the ground plane is at z = 0)."""
    doc = run_script(SUBMARINE_TESTING, "submarine_testing.py")
    r = doc["robots"][0]
    assert r["type"] == "Submarine"
    start(world, doc)
    name = r["name"]
    world.step(60)
    p = pose(world, f"{name}.pose")
    assert abs(p["y"] - 200.0) < 0.02 and abs(p["z"] - 20.0) < 0.1, p


RMAX_VELOCITY = """\
from morsim.builder import *

robot = RMax()
robot.translate(z = 10.0)

pose = Pose()
robot.append(pose)
pose.add_stream('socket')

motion = MotionVW()
motion.properties(ControlType = 'Velocity')
robot.append(motion)
motion.add_stream('socket')

env = Environment('empty', fastmode = True)
env.add_service('socket')
"""


def test_rmax_velocity(world):
    doc = run_script(RMAX_VELOCITY, "rmax_velocity.py")
    r = doc["robots"][0]
    assert r["type"] == "RMax"
    start(world, doc)
    name = r["name"]
    world.step(120)
    p = pose(world, f"{name}.pose")
    assert abs(p["z"] - 10.0) < 1e-6, p  # the MotionVW's zero speed holds it


def test_example_scene_aerial(world):
    """examples/scene_aerial.py: every aerial type, started; after 2 s the
    rotorcraft hold their start, the QUAD2012 hovers at 0, the RMax and
    the Submarine hold their altitude (their actuators command them)."""
    import os

    path = os.path.join(os.path.dirname(__file__), "..", "..", "examples", "scene_aerial.py")
    with open(path) as f:
        doc = run_script(f.read(), "scene_aerial.py")
    types = sorted({r["type"] for r in doc["robots"]})
    assert types == ["Hummer", "QUAD2012", "Quadrotor", "RMax", "Submarine"]
    start(world, doc)
    world.step(120)
    assert abs(pose(world, "quad.quad_pose")["z"] - 2.0) < 0.01
    assert abs(pose(world, "rmax.rmax_pose")["z"] - 10.0) < 1e-6
    assert abs(pose(world, "submarine.submarine_pose")["z"] - 20.0) < 1e-6
    assert abs(pose(world, "quad2012.quad2012_pose")["z"]) < 1e-9
    assert abs(pose(world, "hummer.hummer_pose")["z"]) < 0.01
    world.request("s quad.motion setdest [3.0, 0.0, 4.0, 0.0]")
    world.step(600)
    p = pose(world, "quad.quad_pose")
    assert math.dist((p["x"], p["y"], p["z"]), (3, 0, 4)) < 0.2, p
