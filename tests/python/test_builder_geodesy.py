"""MORSE builder scripts with the GPS and the coordinate modifiers (issue
12): the scenes of MORSE's gps_testing.py, ecef_testing.py and
geodetic_testing.py run with the one changed import line (`from
morsim.builder import *`) and read what MORSE's tests expect; the
builder's alter() takes MORSE's modifier names (NED, ECEF, geodetic,
geocentric, UTM) on the types MORSE's table has them for."""

import pytest

import morsim.builder as B
from morsim.errors import NotSupportedError
from morsim_testlib import payload, run_script_no_streams

pytestmark = pytest.mark.usefixtures("fresh_scene")


@pytest.fixture
def world(world):
    """conftest's world, on relative time."""
    world.set_relative_time(True)
    return world


GPS_TESTING = """\
from morsim.builder import *

robot = ATRV()
robot.translate(10.0, 8.0, 0.0)

gps = GPS()
gps.add_stream('socket')
robot.append(gps)

gps_raw = GPS()
gps_raw.level('raw')
gps_raw.add_stream('socket')
robot.append(gps_raw)

teleport = Teleport()
robot.append(teleport)
teleport.add_stream('socket')

env = Environment('empty', fastmode = True)
env.add_service('socket')
env.properties(longitude = 43.6, latitude = 1.4333, altitude = 135.0)
"""


def test_gps_testing_scene(world):
    world.load_scene(run_script_no_streams(GPS_TESTING, "gps_testing.py"))
    world.start()
    types = payload(world.request("1 simulation details"))["robots"][0]["components"]
    assert types["robot.gps"]["type"] == "GPS"
    assert types["robot.gps_raw"]["type"] == "RawGPS"
    world.step(10)
    pos, raw = world.get_data("robot.gps"), world.get_data("robot.gps_raw")
    assert pos["x"] == pytest.approx(10.0, abs=0.02)
    assert pos["y"] == pytest.approx(8.0, abs=0.02)
    assert pos["z"] == pytest.approx(0.1, abs=0.02)
    assert raw["latitude"] == pytest.approx(1.4333, abs=0.0001)
    assert raw["longitude"] == pytest.approx(43.6, abs=0.0001)
    assert raw["altitude"] == pytest.approx(135.1, abs=0.01)


MODIFIER_TESTING = """\
from morsim.builder import *

robot = ATRV()
robot.translate(10.0, 8.0, 0.0)

gps = GPS()
gps.add_stream('socket')
robot.append(gps)

gps_mod = GPS()
gps_mod.add_stream('socket')
gps_mod.alter('%(mod)s')
robot.append(gps_mod)

teleport = Teleport()
teleport.add_stream('socket')
robot.append(teleport)

teleport_mod = Teleport()
teleport_mod.add_stream('socket')
robot.append(teleport_mod)
teleport_mod.alter('%(mod)s')

env = Environment('empty', fastmode = True)
env.add_service('socket')
env.properties(longitude = 43.6, latitude = 1.4333, altitude = 135.0)
"""


@pytest.mark.parametrize("mod,expected,delta", [
    ("ECEF", (4617522.748, 4397221.061, 158481.296875), (0.02, 0.02, 0.02)),
    ("geodetic", (43.6000883, 1.433372470, 135.1), (0.000002, 0.000002, 0.02)),
])
def test_ecef_and_geodetic_testing_scenes(world, mod, expected, delta):
    doc = run_script_no_streams(MODIFIER_TESTING % {"mod": mod}, mod.lower() + "_testing.py")
    entry = next(c for c in doc["robots"][0]["components"] if c["name"] == "robot.gps_mod")
    assert entry["modifiers"] == [{"name": mod}]
    world.load_scene(doc)
    world.start()
    # MORSE's test deactivates the plain teleport before using the altered one
    assert payload(world.request("2 simulation deactivate [\"robot.teleport\"]")) is None
    assert payload(world.request("3 simulation deactivate [\"robot.teleport_mod\"]")) is None
    world.step(10)
    pos, mod_pos = world.get_data("robot.gps"), world.get_data("robot.gps_mod")
    assert (pos["x"], pos["y"], pos["z"]) == pytest.approx((10.0, 8.0, 0.1), abs=0.02)
    for k, e, d in zip("xyz", expected, delta):
        assert mod_pos[k] == pytest.approx(e, abs=d), k


def test_alter_coordinate_modifiers_by_type(libmorsim):
    robot = B.ATRV()
    for cls, names in ((B.Pose, ("NED", "ECEF", "geodetic", "geocentric", "UTM", "feet")),
                       (B.GPS, ("NED", "ECEF", "geodetic", "geocentric", "UTM", "feet")),
                       (B.Gyroscope, ("NED",)),
                       (B.Orientation, ("NED",)),
                       (B.Teleport, ("NED", "ECEF", "geodetic", "geocentric")),
                       (B.Waypoint, ("NED", "ECEF", "geodetic", "geocentric", "UTM")),
                       (B.Destination, ("NED", "ECEF", "geodetic", "geocentric", "UTM"))):
        for name in names:
            c = cls()
            robot.append(c)
            c.alter(name)
    g = B.Gyroscope()
    robot.append(g)
    with pytest.raises(NotSupportedError):
        g.alter("ECEF")
    m = B.MotionVW()
    robot.append(m)
    with pytest.raises(NotSupportedError):
        m.alter("UTM")
