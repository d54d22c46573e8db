"""MORSE builder scripts with the range sensors (issue 11): MORSE's own
sick_testing.py scene (a Sick with properties() and create_laser_arc() in
indoors-1/boxes) runs with the one changed import line and reads what
MORSE's test asserts; the presets are LaserScanners with their builder
defaults; Proximity and RadarAltimeter as the builder makes them."""

import math

import pytest

import morsim.builder as B
from morsim import catalogue
from morsim_testlib import payload, run_script

pytestmark = pytest.mark.usefixtures("fresh_scene")


# MORSE's testing/base/sick_testing.py setUpEnv, as a builder script.
SICK_TESTING = """\
from morsim.builder import *
import math

robot = ATRV()
robot.rotate(z = math.pi)
robot.translate(x = -4.5)

sick = Sick('Sick')
sick.translate(z=0.9)
sick.properties(laser_range = 10.0, Visible_arc = False)
sick.create_laser_arc()
robot.append(sick)
sick.add_stream('socket')

env = Environment('indoors-1/boxes', fastmode = True)
env.add_service('socket')
"""


def test_sick_testing_scene(world):
    doc = run_script(SICK_TESTING, "sick_testing.py")
    comp = doc["robots"][0]["components"][0]
    assert comp["type"] == "Sick"
    assert comp["properties"] == {"laser_range": 10.0, "Visible_arc": False}
    world.load_scene(doc)
    world.start()
    world.step(1)
    sick = world.get_data("robot.Sick")
    # MORSE's test_sick, assertion for assertion (assertAlmostEqual: 7 places)
    for index in range(105, 180):
        assert sick["point_list"][index] == pytest.approx([0.0, 0.0, 0.0], abs=5e-8)
        assert sick["range_list"][index] == pytest.approx(10.0, abs=5e-8)
    for index in range(80, 100):
        assert sick["range_list"][index] == pytest.approx(2.5, abs=0.05)
    assert sick["point_list"][90] == pytest.approx([2.5, 0.0, 0.0], abs=0.05)
    assert sick["point_list"][85] == pytest.approx(
        [2.5, -2.5 * math.tan(math.radians(5)), 0.0], abs=0.05)
    assert sick["point_list"][95] == pytest.approx(
        [2.5, -2.5 * math.tan(math.radians(-5)), 0.0], abs=0.05)
    for index in range(16, 22):
        assert sick["range_list"][index] == pytest.approx(5.8, abs=0.15)
    # and exactly what the geometry gives: RedBox's near face is x = -7.0,
    # the sensor at x = -4.5 looking down -x
    assert sick["range_list"][90] == pytest.approx(2.5, abs=1e-3)
    details = payload(world.request("1 simulation details"))
    assert details["robots"][0]["components"]["robot.Sick"]["type"] == "LaserScanner"


@pytest.mark.parametrize("cls, rays, hz, props", [
    ("Sick", 181, 10, {"laser_range": 30.0, "scan_window": 180.0, "resolution": 1.0,
                       "Visible_arc": False}),
    ("Hokuyo", 1081, 10, {"laser_range": 30.0, "scan_window": 270.0, "resolution": 0.25,
                          "Visible_arc": False}),
    ("SickLDMRS", 4 * 401, 4, {"laser_range": 30.0, "scan_window": 100.0, "resolution": 0.25,
                               "layers": 4, "layer_separation": 0.8, "layer_offset": 0.125}),
    ("Infrared", 21, 10, {"laser_range": 2.0, "scan_window": 20.0, "resolution": 1.0,
                          "Visible_arc": True}),
])
def test_presets(world, cls, rays, hz, props):
    robot = B.ATRV()
    laser = getattr(B, cls)()
    assert laser.create_laser_arc() is None
    robot.append(laser)
    laser.add_service("socket")
    env = B.Environment("empty", fastmode=True)
    doc = env.scene()
    world.load_scene(doc)
    world.start()
    world.step(1)
    name = doc["robots"][0]["components"][0]["name"]
    data = world.get_data(name)
    assert len(data["range_list"]) == rays and len(data["point_list"]) == rays
    got = payload(world.request("1 %s get_properties" % name))["properties"]
    for k, v in props.items():
        assert got[k][0] == v, (k, got[k])
    conf = payload(world.request("2 %s get_configurations" % name))
    assert conf is not None
    desc = catalogue.description(cls)
    assert desc["frequency"] == hz and desc["morse_class"] == "LaserScanner"


def test_scan_properties_are_checked():
    sick = B.Sick()
    sick.properties(resolution=5, scan_window=90, laser_range=5.0)  # MORSE's docstring example
    sick.create_laser_arc()
    with pytest.raises(TypeError):
        sick.properties(layers="four")
    with pytest.raises(ValueError):
        sick.properties(resolution=0.0)


PROXIMITY = """\
from morsim.builder import *

robot = ATRV('robot')
prox = Proximity()
prox.properties(Track = 'Catch_me')
robot.append(prox)
prox.add_service('socket')

target = ATRV('target')
target.translate(x = 4.0)
target.properties(Catch_me = True)

other = ATRV('other')
other.translate(y = 3.0)

alt = RadarAltimeter()
robot.append(alt)
alt.translate(z = 0.5)

env = Environment('empty', fastmode = True)
env.add_service('socket')
"""


def test_proximity_and_radar_altimeter(world):
    doc = run_script(PROXIMITY, "proximity.py")
    world.load_scene(doc)
    world.start()
    world.step(5)
    near = world.get_data("robot.prox")
    assert list(near["near_objects"]) == ["target"]
    assert near["near_objects"]["target"] == pytest.approx(4.0, abs=1e-3)
    assert near["near_robots"] == near["near_objects"]
    props = payload(world.request("1 robot.prox get_properties"))["properties"]
    assert props["Range"][0] == 30.0  # the builder's, as MORSE's builder set it
    assert payload(world.request('2 robot.prox set_tracked_tag ["Robot_Tag"]')) is None
    world.step(5)
    assert sorted(world.get_data("robot.prox")["near_objects"]) == ["other", "target"]
    alt = world.get_data("robot.alt")
    assert alt["z"] == pytest.approx(0.6, abs=2e-3)
