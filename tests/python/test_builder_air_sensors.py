"""MORSE builder scripts with the air sensors (issue 12): the scenes of MORSE's
magnetometer_testing.py, barometer_testing.py, attitude_testing.py,
airspeed_testing.py and imu_noise_testing.py run with the one changed import
line, and read what MORSE's tests expect where morsim can reproduce it.

MORSE's airspeed test expected 0.55 Pa at 1 m/s (its Morsy did not reach the
commanded speed on Bullet's ground); morsim's MotionXYW gives the speed, so
the figure is 0.5 * 1.225 * 1^2 = 0.6125 Pa. MORSE's magnetometer test
teleported the sensor thousands of km from its origin, outside morsim's
world; its scene is checked at its origin here and its values in
tests/integration/test_air_sensors.py."""

import json
import math

import pytest

from morsim_testlib import run_script_no_streams

pytestmark = pytest.mark.usefixtures("fresh_scene")


def data(world, name):
    return world.get_data(name)


def feed(world, name, obj):
    """A stream line for actuator `name` (morsim_world_feed_stream)."""
    line = json.dumps(obj).encode()
    world._lib.morsim_world_feed_stream(world.handle, name.encode(), line, len(line))


MAGNETOMETER_TESTING = """\
from morsim.builder import *

robot = Morsy()

mag = Magnetometer()
mag.add_stream('socket')
robot.append(mag)
mag.properties(date = 2015.0)

teleport = Teleport()
teleport.add_stream('socket')
teleport.alter('geodetic')
robot.append(teleport)

env = Environment('empty', fastmode = True)
env.add_service('socket')
env.properties(longitude = 43.6, latitude = 1.4333, altitude = 135.0)
"""


def test_magnetometer_testing_scene(world):
    doc = run_script_no_streams(MAGNETOMETER_TESTING, "magnetometer_testing.py")
    mag = [c for c in doc["robots"][0]["components"] if c["type"] == "Magnetometer"][0]
    assert mag["properties"]["date"] == 2015.0
    world.load_scene(doc)
    world.start()
    world.step(2)
    m = data(world, mag["name"])
    assert list(m) == ["timestamp", "x", "y", "z"]
    # near Toulouse's latitude 1.43, longitude 43.6 in 2015: a field of some
    # 35 uT, mostly northward, pointing down slightly
    assert 30000 < m["x"] < 40000 and abs(m["y"]) < 5000 and -20000 < m["z"] < 5000, m
    ans = world.request("p %s get_properties" % mag["name"])
    assert '"date": [2015.0, "float"' in ans, ans


BAROMETER_TESTING = """\
from morsim.builder import *

robot = Morsy()

barometer = Barometer()
barometer.add_stream('socket')
barometer.properties(DischargingRate = 10.0)
robot.append(barometer)

teleport = Teleport()
teleport.add_stream('socket')
robot.append(teleport)

env = Environment('empty', fastmode = True)
env.add_service('socket')
"""


def test_barometer_testing_scene(world):
    doc = run_script_no_streams(BAROMETER_TESTING, "barometer_testing.py")
    world.load_scene(doc)
    world.start()
    world.step(2)
    names = {c["type"]: c["name"] for c in doc["robots"][0]["components"]}
    assert data(world, names["Barometer"])["pressure"] == pytest.approx(101325.0, abs=0.1)
    # MORSE's send_pose(teleport, x, y, z) and its figures (digitaldutch's atmoscalc)
    for z, want in ((0.0, 101325.0), (100.0, 100129.0), (1000.0, 89871.0)):
        feed(world, names["Teleport"],
             {"x": 5.0, "y": 2.0, "z": z, "yaw": 0.0, "pitch": 0.0, "roll": 0.0})
        world.step(2)
        assert data(world, names["Barometer"])["pressure"] == pytest.approx(want, abs=0.1)


ATTITUDE_TESTING = """\
from morsim.builder import *

robot = RMax('robot')
robot.translate(10.0, 8.0, 20.0)

attitude = Attitude()
attitude.add_stream('socket')
attitude.properties(ComputationMode = 'Velocity')
robot.append(attitude)

attitude_pos = Attitude()
attitude_pos.add_stream('socket')
attitude_pos.properties(ComputationMode = 'Position')
robot.append(attitude_pos)

orientation = Orientation('orientation')
orientation.add_stream('socket')
orientation.properties(speed = 0.5)
robot.append(orientation)

env = Environment('empty', fastmode = True)
env.add_service('socket')
"""


def test_attitude_testing_scene(world):
    """MORSE's first legs: at rest, then turning to yaw 3 at 0.5 rad/s: after
    1 s yaw 0.5 and wz 0.5 in both modes (its precision 0.05 and 0.003)."""
    doc = run_script_no_streams(ATTITUDE_TESTING, "attitude_testing.py")
    world.load_scene(doc)
    world.start()
    world.step(1)
    for name in ("robot.attitude", "robot.attitude_pos"):
        a = data(world, name)
        assert all(abs(a["rotation"][k]) < 0.05 for k in ("yaw", "pitch", "roll")), a
    feed(world, "robot.orientation", {"yaw": 3.0, "pitch": 0.0, "roll": 0.0})
    world.step(60)
    for name in ("robot.attitude", "robot.attitude_pos"):
        a = data(world, name)
        assert a["rotation"]["yaw"] == pytest.approx(0.5, abs=0.05), (name, a)
        assert a["angular_velocity"][2] == pytest.approx(0.5, abs=0.003), (name, a)
        assert abs(a["angular_velocity"][0]) < 0.003 and abs(a["angular_velocity"][1]) < 0.003


AIRSPEED_TESTING = """\
from morsim.builder import *
import math

robot = Morsy()

motion = MotionXYW()
robot.append(motion)
motion.add_stream('socket')

airspeed = Airspeed()
airspeed.rotate(z = math.pi / 2) # measure speed against Y
airspeed.add_stream('socket')
airspeed.properties(ComputationMode = 'Velocity')
robot.append(airspeed)

airspeed_pos = Airspeed()
airspeed_pos.rotate(z = math.pi / 2) # measure speed against Y
airspeed_pos.add_stream('socket')
airspeed_pos.properties(ComputationMode = 'Position')
robot.append(airspeed_pos)

env = Environment('empty', fastmode = True)
env.add_service('socket')
"""


def test_airspeed_testing_scene(world):
    doc = run_script_no_streams(AIRSPEED_TESTING, "airspeed_testing.py")
    world.load_scene(doc)
    world.start()
    names = [c["name"] for c in doc["robots"][0]["components"] if c["type"] == "Airspeed"]
    assert len(names) == 2
    for vx, vy, want in ((0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.6125),
                         (0.0, 2.0, 2.45), (0.0, -2.0, 2.45)):
        feed(world, "robot.motion", {"x": vx, "y": vy, "w": 0.0})
        world.step(6)  # MORSE's sleep(0.1)
        for n in names:
            assert data(world, n)["diff_pressure"] == pytest.approx(want, abs=0.02), (n, vx, vy)


IMU_NOISE_TESTING = """\
from morsim.builder import *

robot = ATRV()

imu = IMU()
robot.append(imu)
imu_noised = IMU()
imu_noised.alter('Noise', gyro_std=1, accel_std=1)
robot.append(imu_noised)

robot.add_default_interface('socket')
env = Environment('empty', fastmode = True)
env.add_interface('socket')
env.properties(longitude = 43.6, latitude = 1.4333, altitude = 135.0)
"""


def test_imu_noise_testing_scene(world):
    from morsim import catalogue
    if "Noise" not in (catalogue.description("IMU").get("modifiers") or []):
        pytest.skip("the IMU's Noise modifier is not in this library yet")
    doc = run_script_no_streams(IMU_NOISE_TESTING, "imu_noise_testing.py")
    world.load_scene(doc)
    world.start()
    world.step(60)
    imus = [c["name"] for c in doc["robots"][0]["components"] if c["type"] == "IMU"]
    clean = data(world, imus[0])
    assert clean["linear_acceleration"][2] == pytest.approx(9.81, abs=0.05), clean
    assert all(abs(w) < 0.01 for w in clean["angular_velocity"]), clean
    # the noised one (std 1): not the clean numbers
    noisy = data(world, imus[1])
    assert noisy["linear_acceleration"] != clean["linear_acceleration"]
