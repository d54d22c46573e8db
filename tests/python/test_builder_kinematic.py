"""The builder's robot.set_kinematic() (not MORSE; doc/python.md): the scene
gets `"kinematic": true` on the robot, and the library then integrates its
drive on the ground plane (doc/scene-format.md, "Kinematic robots"): a
MotionVW at 1 m/s for 2 s moves it exactly 2 m."""

import json

import pytest

from morsim_testlib import payload, run_script

pytestmark = pytest.mark.usefixtures("fresh_scene")

SCRIPT = """
from morsim.builder import *

robot = ATRV()
robot.translate(1.0, 2.0, 0.0)
robot.set_kinematic()
pose = Pose()
robot.append(pose)
motion = MotionVW()
robot.append(motion)
other = ATRV()
other.translate(0.0, 5.0, 0.0)

env = Environment('empty', fastmode=True)
"""


def test_set_kinematic_writes_the_scene_key():
    doc = run_script(SCRIPT, "kinematic.py")
    robots = {r["name"]: r for r in doc["robots"]}
    assert robots["robot"]["kinematic"] is True
    assert "kinematic" not in robots["other"]


def test_a_kinematic_robot_drives_exactly(world):
    doc = run_script(SCRIPT, "kinematic.py")
    for r in doc["robots"]:
        for c in r["components"]:
            c["stream"] = None
            c["services"] = True
    world.set_relative_time(True)
    world.load_scene(json.dumps(doc))
    world.start()
    assert payload(world.request("1 robot.motion set_speed [1.0, 0.0]")) is None
    world.step(120)
    p = payload(world.request("2 robot.pose get_local_data"))
    assert p["x"] == pytest.approx(3.0, abs=1e-9)
    assert p["y"] == pytest.approx(2.0, abs=1e-12)
    assert p["z"] == pytest.approx(0.1, abs=1e-12)
