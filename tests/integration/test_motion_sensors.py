"""Motion sensors over the real server (issue 11: Odometry, Velocity,
Gyroscope, Accelerometer, Battery; reference §4.1).

The world runs in lockstep (the time-sync port's `@lockstep` extension), so
what a robot does in a number of ticks is exact, and every record is read
with `get_local_data` after the tick it belongs to.

* Odometry's three levels agree with a Pose over a square path driven by
  MotionVW: integrated (start-relative, the default) equals the Pose minus
  the start pose rotated into the start frame, to 1e-6; the differential
  deltas of every tick sum to it, to 1e-6; raw dS sums to the Pose's path
  length, to 1e-6, which is the 8 m of the square's sides to within 0.3 m
  (the turns on the spot move the origin a little). `details` reports the
  class MORSE instantiates per level.
* Velocity reads v = 1 along x on a robot driven at 1 m/s, in Velocity and
  Position mode alike (within 0.02 m/s of each other and of 1).
* Accelerometer sees the step of a MotionVW command (> 50 m/s^2 on that
  tick) and a distance of 1/60 m per tick at 1 m/s, in both modes.
* Gyroscope reads the yaw of a rotated robot.
* Battery at DischargingRate 10 loses 20 % in 2 s and recharges inside a
  Charging zone.
"""

import math

import pytest

from conftest import component, scene

RATE = 60
START = [1.0, 2.0, 0.1, 0.0, 0.0, 0.3]  # x, y, z, roll, pitch, yaw


def ticks(seconds):
    return round(seconds * RATE)


@pytest.fixture
def world(start_server):
    """An ATRV `robot` at START with a Pose, a MotionVW, an Odometry at each
    level, a Velocity and an Accelerometer in each computation mode, a
    Gyroscope and a Battery (rate 10); a Charging zone at (20, 20); stepped
    by a lockstep client."""
    comps = [
        component("robot.pose", "Pose"),
        component("robot.motion", "MotionVW"),
        component("robot.odo", "Odometry"),
        component("robot.odo_diff", "Odometry", level="differential"),
        component("robot.odo_raw", "Odometry", level="raw"),
        component("robot.vel", "Velocity"),
        component("robot.vel_pos", "Velocity", properties={"ComputationMode": "Position"}),
        component("robot.acc", "Accelerometer"),
        component("robot.acc_pos", "Accelerometer", properties={"ComputationMode": "Position"}),
        component("robot.gyro", "Gyroscope"),
        component("robot.battery", "Battery", properties={"DischargingRate": 10.0}),
    ]
    s = scene(comps, environment={"tick_rate": RATE, "relative_time": True})
    s["robots"][0]["pose"] = START
    s["zones"] = [{"name": "dock", "type": "Charging", "size": [4, 4, 2],
                   "translate": [20, 20, 1]}]
    srv = start_server(s, sync=True)
    srv.sync = srv.lockstep()
    srv.svc = srv.client()
    return srv


def data(world, name):
    return world.svc.call_ok("d", name, "get_local_data")


def speed(world, v, w):
    world.svc.call_ok("v", "robot.motion", "set_speed", [v, w])


def test_details_reports_the_class_of_each_odometry_level(world):
    d = world.svc.call_ok("1", "simulation", "details")
    comps = d["robots"][0]["components"]
    assert comps["robot.odo"]["type"] == "IntegratedOdometry"
    assert comps["robot.odo_diff"]["type"] == "Odometry"
    assert comps["robot.odo_raw"]["type"] == "RawOdometry"
    assert comps["robot.vel"]["type"] == "Velocity"
    assert comps["robot.battery"]["type"] == "Battery"
    assert set(data(world, "robot.odo_raw")) == {"timestamp", "dS"}
    assert set(data(world, "robot.odo_diff")) == {"timestamp", "dx", "dy", "dz", "dyaw",
                                                  "dpitch", "droll"}


def test_odometry_levels_agree_with_the_pose_over_a_square(world):
    world.sync.step(ticks(0.5))  # settled on the ground
    # the start of every level: where the sensors were at init; the robot
    # may have settled a little since, which the odometry reports too
    p_init = data(world, "robot.pose")
    o = data(world, "robot.odo")
    yaw0 = p_init["yaw"] - o["yaw"]
    c, s = math.cos(yaw0), math.sin(yaw0)
    x0 = p_init["x"] - (c * o["x"] - s * o["y"])
    y0 = p_init["y"] - (s * o["x"] + c * o["y"])
    assert abs(yaw0 - START[5]) < 1e-3 and math.hypot(x0 - START[0], y0 - START[1]) < 1e-3

    sum_dx = sum_dy = sum_dyaw = sum_ds = path = 0.0
    prev = p_init
    # the differential and raw sums start from the current tick
    diff0 = (o["x"], o["y"], o["yaw"])
    for side in range(4):
        for v, w, n in ((1.0, 0.0, ticks(2.0)), (0.0, math.pi / 2, ticks(1.0))):
            speed(world, v, w)
            for _ in range(n):
                world.sync.step(1)
                d = data(world, "robot.odo_diff")
                sum_dx += d["dx"]
                sum_dy += d["dy"]
                assert -math.pi < d["dyaw"] <= math.pi
                sum_dyaw += d["dyaw"]
                sum_ds += data(world, "robot.odo_raw")["dS"]
                p = data(world, "robot.pose")
                path += math.dist((p["x"], p["y"], p["z"]), (prev["x"], prev["y"], prev["z"]))
                prev = p
    speed(world, 0.0, 0.0)
    p = data(world, "robot.pose")
    o = data(world, "robot.odo")
    # integrated, start-relative: the Pose minus the start, in the start frame
    ex = c * (p["x"] - x0) + s * (p["y"] - y0)
    ey = -s * (p["x"] - x0) + c * (p["y"] - y0)
    eyaw = math.remainder(p["yaw"] - yaw0, 2 * math.pi)
    assert o["x"] == pytest.approx(ex, abs=1e-6)
    assert o["y"] == pytest.approx(ey, abs=1e-6)
    assert math.remainder(o["yaw"] - eyaw, 2 * math.pi) == pytest.approx(0, abs=1e-6)
    # the square: four sides of about 2 m, four quarter turns
    assert sum_dyaw == pytest.approx(2 * math.pi, abs=0.3)
    assert path == pytest.approx(8.0, abs=0.3)
    # differential sums to it, raw to the path length
    assert sum_dx == pytest.approx(o["x"] - diff0[0], abs=1e-6)
    assert sum_dy == pytest.approx(o["y"] - diff0[1], abs=1e-6)
    assert math.remainder(sum_dyaw - (o["yaw"] - diff0[2]), 2 * math.pi) == \
        pytest.approx(0, abs=1e-6)
    assert sum_ds == pytest.approx(path, abs=1e-6)


def test_odometry_absolute_is_the_world_pose(start_server):
    s = scene([component("robot.pose", "Pose"), component("robot.motion", "MotionVW"),
               component("robot.odo", "Odometry", properties={"absolute": True})],
              environment={"tick_rate": RATE, "relative_time": True})
    s["robots"][0]["pose"] = START
    srv = start_server(s, sync=True)
    sync, svc = srv.lockstep(), srv.client()
    svc.call_ok("v", "robot.motion", "set_speed", [1.0, 0.5])
    sync.step(ticks(1.0))
    p = svc.call_ok("p", "robot.pose", "get_local_data")
    o = svc.call_ok("o", "robot.odo", "get_local_data")
    for k in ("x", "y", "z", "yaw", "pitch", "roll"):
        assert o[k] == pytest.approx(p[k], abs=1e-9), k
    assert o["vx"] == pytest.approx(1.0, abs=0.05)
    assert o["wz"] == pytest.approx(0.5, abs=0.02)


def test_velocity_reads_one_metre_per_second_in_both_modes(world):
    world.sync.step(ticks(0.5))
    speed(world, 1.0, 0.0)
    world.sync.step(ticks(1.0))
    v = data(world, "robot.vel")
    vp = data(world, "robot.vel_pos")
    for d in (v, vp):
        assert d["linear_velocity"] == pytest.approx([1.0, 0.0, 0.0], abs=0.02)
        assert d["angular_velocity"] == pytest.approx([0.0, 0.0, 0.0], abs=0.02)
        assert d["world_linear_velocity"] == pytest.approx(
            [math.cos(START[5]), math.sin(START[5]), 0.0], abs=0.02)
    assert vp["linear_velocity"] == pytest.approx(v["linear_velocity"], abs=0.02)


def test_accelerometer_sees_the_step_and_the_distance(world):
    world.sync.step(ticks(0.5))  # at rest
    for name in ("robot.acc", "robot.acc_pos"):
        assert abs(data(world, name)["acceleration"][0]) < 0.5
    speed(world, 1.0, 0.0)
    world.sync.step(1)
    for name in ("robot.acc", "robot.acc_pos"):
        a = data(world, name)["acceleration"]
        assert a[0] > 50.0, f"{name}: {a} on the tick of the step"
    world.sync.step(ticks(0.5))
    for name in ("robot.acc", "robot.acc_pos"):
        d = data(world, name)
        assert d["distance"] == pytest.approx(1.0 / 60, abs=5e-4), name
        assert d["velocity"][0] == pytest.approx(1.0, abs=0.02), name


def test_gyroscope_reads_the_yaw_of_a_rotated_robot(world):
    world.sync.step(ticks(0.2))
    g = data(world, "robot.gyro")
    assert g["yaw"] == pytest.approx(START[5], abs=1e-3)
    assert g["pitch"] == pytest.approx(0.0, abs=1e-3)
    assert g["roll"] == pytest.approx(0.0, abs=1e-3)
    speed(world, 0.0, 1.0)
    world.sync.step(ticks(1.0))
    g = data(world, "robot.gyro")
    assert g["yaw"] == pytest.approx(data(world, "robot.pose")["yaw"], abs=1e-9)
    assert g["yaw"] == pytest.approx(START[5] + 1.0, abs=0.05)


def test_battery_discharges_and_recharges_in_a_charging_zone(world):
    b0 = data(world, "robot.battery")
    world.sync.step(ticks(2.0))
    b = data(world, "robot.battery")
    assert b["charge"] == pytest.approx(b0["charge"] - 20.0, abs=1e-6)
    assert b["status"] == "Discharging"
    world.svc.call_ok("m", "simulation", "set_object_position", ["robot", [20, 20, 0.1]])
    world.sync.step(ticks(1.0))
    b1 = data(world, "robot.battery")
    assert b1["status"] == "Charging"
    assert b1["charge"] == pytest.approx(b["charge"] + 10.0, abs=10.0 / RATE + 1e-6)
    world.sync.step(ticks(3.0))
    b2 = data(world, "robot.battery")
    assert b2 == {"timestamp": b2["timestamp"], "charge": 100.0, "status": "Charged"}
