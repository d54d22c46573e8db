"""MORSE builder scripts with the motion sensors (issue 11): the scenes of
MORSE's odometry_testing.py, velocity_testing.py, accelerometer_testing.py
and battery_testing.py run with the one changed import line, and read what
MORSE's tests expect (odometry_testing's integrated pose relative to the
start, which MORSE HEAD no longer gave)."""

import math

import pytest

from morsim_testlib import payload, run_script_no_streams

pytestmark = pytest.mark.usefixtures("fresh_scene")


ODOMETRY_TESTING = """\
from morsim.builder import *
import math

robot = ATRV()
robot.translate(x = 5.0, y = 2.0)
robot.rotate(z = math.pi / 2)

pose = Pose()
robot.append(pose)
pose.add_stream('socket')

motion = MotionVW('motion')
robot.append(motion)
motion.add_stream('socket')

odo = Odometry()
robot.append(odo)
odo.level('differential')
odo.add_stream('socket')

raw_odo = Odometry()
raw_odo.level("raw")
robot.append(raw_odo)
raw_odo.add_stream('socket')

integ_odo = Odometry()
robot.append(integ_odo)
integ_odo.add_stream("socket")

env = Environment('empty', fastmode = True)
env.add_service('socket')
"""


def test_odometry_testing_scene(world):
    doc = run_script_no_streams(ODOMETRY_TESTING, "odometry_testing.py", streams_expected=True)
    world.load_scene(doc)
    world.start()
    types = payload(world.request("1 simulation details"))["robots"][0]["components"]
    assert types["robot.odo"]["type"] == "Odometry"
    assert types["robot.raw_odo"]["type"] == "RawOdometry"
    assert types["robot.integ_odo"]["type"] == "IntegratedOdometry"
    world.step(30)
    assert payload(world.request('2 robot.motion set_speed [1.0, 0.0]')) is None
    world.step(120)
    # MORSE's verify(2.0, 0.0, 0.0): the pose at (5 - y, 2 + x), the
    # integrated odometry at (x, y) relative to the start
    pose = world.get_data("robot.pose")
    integ = world.get_data("robot.integ_odo")
    assert pose["x"] == pytest.approx(5.0, abs=0.16)
    assert pose["y"] == pytest.approx(4.0, abs=0.16)
    assert pose["yaw"] == pytest.approx(math.pi / 2, abs=0.16)
    assert integ["x"] == pytest.approx(2.0, abs=0.16)
    assert integ["y"] == pytest.approx(0.0, abs=0.16)
    assert integ["yaw"] == pytest.approx(0.0, abs=0.16)
    assert set(world.get_data("robot.raw_odo")) == {"timestamp", "dS"}


# MotionVW where MORSE's script had a MotionXYW, which has no service to
# command it by request
VELOCITY_TESTING = """\
from morsim.builder import *
import math

robot = ATRV()

motion = MotionVW()
robot.append(motion)
motion.add_stream('socket')
motion.add_service('socket')

vel = Velocity()
robot.append(vel)
vel.add_stream('socket')

vel_pos = Velocity()
robot.append(vel_pos)
vel_pos.add_stream('socket')
vel_pos.properties(ComputationMode = 'Position')

vel_pi = Velocity()
robot.append(vel_pi)
vel_pi.rotate(z = math.pi / 2, y = math.pi / 2)
vel_pi.add_stream('socket')

accel = Accelerometer()
robot.append(accel)
accel.add_stream('socket')

env = Environment('empty', fastmode = True)
env.add_service('socket')
"""


def test_velocity_testing_scene(world):
    doc = run_script_no_streams(VELOCITY_TESTING, "velocity_testing.py", streams_expected=True)
    world.load_scene(doc)
    world.start()
    props = payload(world.request("1 robot.vel_pos get_properties"))["properties"]
    assert props["ComputationMode"][0] == "Position"
    world.step(10)
    assert payload(world.request('2 robot.motion set_speed [1.0, 0.0]')) is None
    world.step(6)
    # MORSE's assert_velocity(..., [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]), delta 0.1
    for name in ("robot.vel", "robot.vel_pos"):
        d = world.get_data(name)
        assert d["linear_velocity"] == pytest.approx([1.0, 0.0, 0.0], abs=0.1), name
        assert d["world_linear_velocity"] == pytest.approx([1.0, 0.0, 0.0], abs=0.1), name
    # rotated z = pi/2, y = pi/2: (expected[2], -expected[0], expected[1])
    assert world.get_data("robot.vel_pi")["linear_velocity"] == \
        pytest.approx([0.0, -1.0, 0.0], abs=0.1)
    assert world.get_data("robot.accel")["distance"] == pytest.approx(1.0 / 60, abs=2e-3)


BATTERY_TESTING = """\
from morsim.builder import *

robot = ATRV()

battery = Battery()
battery.add_stream('socket')
battery.properties(DischargingRate = 10.0)
robot.append(battery)

teleport = Teleport()
teleport.add_stream('socket')
robot.append(teleport)

charging_zone = Zone(type = 'Charging')
charging_zone.size = [5.0, 5.0, 5.0]
charging_zone.translate(x = 10.0, z = 2.0)

env = Environment('empty', fastmode = True)
env.add_service('socket')
"""


def test_battery_testing_scene(world):
    doc = run_script_no_streams(BATTERY_TESTING, "battery_testing.py", streams_expected=True)
    world.load_scene(doc)
    world.start()
    cur = world.get_data("robot.battery")["charge"]
    world.step(120)
    bat = world.get_data("robot.battery")
    assert bat["charge"] - cur == pytest.approx(-20.0, abs=0.5)
    assert bat["status"] == "Discharging"
    world.step(600)
    bat = world.get_data("robot.battery")
    assert bat == {"timestamp": bat["timestamp"], "charge": 0.0, "status": "Discharging"}
    # teleported into the charging zone (x from 7.5 to 12.5)
    assert payload(world.request('3 robot.teleport translate [7.0, 0.0, 0.0]')) is None
    world.step(120)
    bat = world.get_data("robot.battery")
    assert bat["charge"] == pytest.approx(20.0, abs=0.5)
    assert bat["status"] == "Charging"
