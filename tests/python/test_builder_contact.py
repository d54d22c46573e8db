"""MORSE builder scripts with Collision, SearchAndRescue, Victim and
Waypoint (MORSE's testing/base/collision_testing.py and
search_and_rescue_testing.py setUpEnv) under ``from morsim.builder import
*``, simulated by the library: the classes exist, take MORSE's properties,
and the scene does what MORSE's tests expect of it."""

import pytest

from morsim_testlib import payload

pytestmark = pytest.mark.usefixtures("fresh_scene")


@pytest.fixture
def world(world):
    """conftest's world, on relative time."""
    world.set_relative_time(True)
    return world


RESCUE = """\
from morsim.builder import *

robot = ATRV()
robot.translate(z=0.2)
victim_detector = SearchAndRescue()
robot.append(victim_detector)
victim_detector.add_stream('socket')
victim_detector.add_service('socket')
victim_detector.properties(Heal_range=1.0, Abilities="1,2,3,4,5", Angle=90.0, Distance=2.0)
motion = Waypoint()
robot.append(motion)
motion.add_service('socket')
motion.properties(ObstacleAvoidance=False)
collision = Collision()
collision.properties(only_objects_with_property="obstacle")
collision.add_service('socket')
collision.translate(x=0.7, z=0.2)
robot.append(collision)
dala = ATRV()
dala.properties(obstacle=1)
dala.translate(x=3.0)
# MORSE's test creates the victim after the Environment, where MORSE keeps
# the Blender name "Victim"; morsim's builder names robots before it
victim = Victim()
victim.translate(x=10.0, y=0.0)
env = Environment('empty', fastmode=True)
env.add_service('socket')
"""


def test_morse_rescue_script_builds_and_runs(world):
    g = {}
    exec(compile(RESCUE, "rescue.py", "exec"), g)
    scene = g["env"].scene()
    types = {c["name"]: c["type"] for r in scene["robots"] for c in r["components"]}
    assert types == {"robot.victim_detector": "SearchAndRescue", "robot.motion": "Waypoint",
                     "robot.collision": "Collision"}
    assert [(r["name"], r["type"]) for r in scene["robots"]] == \
        [("robot", "ATRV"), ("dala", "ATRV"), ("victim", "Victim")]
    world.load_scene(scene)
    world.start()
    world.step(30)
    assert payload(world.request("1 robot.victim_detector get_robot_abilities")) == [1, 2, 3, 4, 5]
    assert payload(world.request("2 robot.victim_detector get_local_data"))["victim_dict"] == {}
    assert payload(world.request("3 robot.collision get_properties"))["properties"][
        "only_objects_with_property"][0] == "obstacle"
    # the Victim carries MORSE's builder game properties
    victim = world.robot("victim")
    assert victim.game_property("Requirements") == [1, 2, 3]
    assert victim.game_property("Severity") == 10
    assert victim.game_property("Injured") is True
    # drive into dala with the Waypoint: the Collision reports it
    world.request("4 robot.motion setdest [3.5, 0, 0, 0.1, 1.0]")
    world.step(240)
    rec = payload(world.request("5 robot.collision get_local_data"))
    assert rec["collision"] is True and rec["objects"] == "dala", rec


LATE_VICTIM = """\
from morsim.builder import *

class Env:
    def setUpEnv(self):
        robot = ATRV()
        victim_detector = SearchAndRescue()
        robot.append(victim_detector)
        victim_detector.add_service('socket')
        env = Environment('empty', fastmode=True)
        # after the Environment, as MORSE's search_and_rescue_testing.py does
        victim = Victim()
        victim.translate(x=1.5, y=0.0)
        return env

env = Env().setUpEnv()
"""


def test_victim_created_after_the_environment_keeps_its_blender_name(world):
    """MORSE's own rescue test finds ``victim = Victim()``, created after the
    Environment inside setUpEnv, as "Victim" (its Blender name)."""
    g = {}
    exec(compile(LATE_VICTIM, "late_victim.py", "exec"), g)
    scene = g["env"].scene()
    assert [(r["name"], r["type"]) for r in scene["robots"]] == \
        [("robot", "ATRV"), ("Victim", "Victim")]
    world.load_scene(scene)
    world.start()
    world.step(30)
    seen = payload(world.request("1 robot.victim_detector get_local_data"))["victim_dict"]
    assert list(seen) == ["Victim"], seen
