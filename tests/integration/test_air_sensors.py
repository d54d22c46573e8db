"""The air and environment sensors over the real morsim-server (issue 12:
IMU, Magnetometer, Barometer, Thermometer, Attitude, Airspeed; reference 4.1).

Each world runs in lockstep (the time-sync port's `@lockstep` extension), so
every figure is in simulated ticks; records are read with `get_local_data`
after the tick they belong to, or from the sensor's stream.

* Barometer: 101325 Pa at its start height, MORSE's 100129.05 Pa 100 m and
  89871.08 Pa 1000 m above it, on a FakeRobot moved by a Teleport's stream.
* Magnetometer: NOAA's WMM2015 test values (those of MORSE's
  magnetometer_testing.py: date 2015.0 at (0, 80, 0), (120, 0, 0), (240, -80,
  0), (0, 80, 100 km)) to 0.06 nT, with the scene's origin there; a Teleport
  with the geodetic modifier moving the sensor to a geodetic position reads
  what a scene with its origin at that position reads.
* IMU: +9.81 m/s^2 on z at rest, and the 0.5 rad/s of a robot turning at
  0.5 rad/s (MotionVW), with gravity still on z.
* Thermometer: 15 + 200 exp(-0.2 d) near a Fire object, 15 away from it.
* Attitude: MORSE's rotated RMax test (rotate(pi/16, pi/8, pi/2) reads roll
  pi/16, pitch pi/8, yaw pi/2), sent as {"yaw", "pitch", "roll"}.
* Airspeed: 0.5 * 1.225 * 10^2 = 61.25 Pa at 10 m/s.
"""
import json
import math
import time

import pytest

from conftest import component, free_ports

RATE = 60
MAX_WAIT_TICKS = 120


def start(start_server, robots, properties=None, objects=None):
    env = {"tick_rate": RATE, "relative_time": True}
    if properties:
        env["properties"] = properties
    s = {"morsim_scene": 1, "environment": env, "robots": robots}
    if objects:
        s["objects"] = objects
    srv = start_server(s, args=["--fast"], sync=True)
    srv.sync = srv.lockstep()
    srv.svc = srv.client()
    return srv


def robot(name, comps, rtype="FakeRobot", pose=None, **extra):
    r = {"name": name, "type": rtype, "services": False, "components": comps}
    if pose is not None:
        r["pose"] = pose
    r.update(extra)
    return r


def data(srv, name):
    return srv.svc.call_ok("d", name, "get_local_data")


def settle():
    """Lets the server read what was just sent (no tick can run meanwhile)."""
    time.sleep(0.1)


def step_until(srv, cond, what):
    for _ in range(MAX_WAIT_TICKS):
        srv.sync.step(1)
        if cond():
            return
    raise AssertionError(f"{what}: not after {MAX_WAIT_TICKS} ticks")


def teleport(srv, stream, x, y, z, what):
    stream.send(json.dumps({"x": x, "y": y, "z": z, "yaw": 0.0, "pitch": 0.0,
                            "roll": 0.0}) + "\n")
    settle()
    step_until(srv, lambda: abs(data(srv, "heli.pose")["z"] - z) < 1e-6, what)


# ---------------------------------------------------------------- Barometer

def test_barometer_100_m_and_1000_m_above_its_start(start_server):
    t, b = free_ports(2)
    srv = start(start_server, [robot("heli", [
        component("heli.pose", "Pose"),
        component("heli.baro", "Barometer", b),
        component("heli.teleport", "Teleport", t)], pose=[5, -3, 20, 0, 0, 0])])
    baro = srv.stream("heli.baro")
    srv.sync.step(2)
    assert data(srv, "heli.baro")["pressure"] == pytest.approx(101325.0, abs=1e-6)
    tele = srv.stream("heli.teleport")
    teleport(srv, tele, 5, -3, 120, "the Teleport's 100 m climb")
    assert data(srv, "heli.baro")["pressure"] == pytest.approx(100129.05, abs=0.005)
    # the stream carries the same record
    line = None
    deadline = time.monotonic() + 5
    while time.monotonic() < deadline:
        rec = json.loads(baro.readline(timeout=5))
        if abs(rec["pressure"] - 100129.05) < 0.005:
            line = rec
            break
    assert line is not None and set(line) == {"timestamp", "pressure"}
    teleport(srv, tele, 5, -3, 1020, "the Teleport's 1000 m climb")
    assert data(srv, "heli.baro")["pressure"] == pytest.approx(89871.08, abs=0.005)


# ------------------------------------------------------------- Magnetometer

NOAA_2015 = [  # longitude, latitude, height (m) -> X north, Y east, Z down (nT), date 2015.0
    ((0.0, 80.0, 0.0), (6627.1, -445.9, 54432.3)),
    ((120.0, 0.0, 0.0), (39518.2, 392.9, -11252.4)),
    ((-120.0, -80.0, 0.0), (5797.3, 15761.1, -52919.1)),  # 240 E
    ((0.0, 80.0, 100000.0), (6314.3, -471.6, 52269.8)),
]


def mag_world(start_server, origin, comps=()):
    lon, lat, alt = origin
    return start(start_server, [robot("heli", [
        component("heli.pose", "Pose"),
        component("heli.mag", "Magnetometer", properties={"date": 2015.0})] + list(comps),
        pose=[0, 0, 0, 0, 0, 0])],
        properties={"longitude": lon, "latitude": lat, "altitude": alt})


@pytest.mark.parametrize("origin,want", NOAA_2015)
def test_magnetometer_wmm2015_test_values(start_server, origin, want):
    srv = mag_world(start_server, origin)
    srv.sync.step(2)
    m = data(srv, "heli.mag")
    assert list(m) == ["timestamp", "x", "y", "z"]
    for k, v in zip("xyz", want):
        assert m[k] == pytest.approx(v, abs=0.06), (k, m, want)


def test_magnetometer_at_a_geodetic_teleport(start_server):
    """MORSE's test moved the sensor with a geodetic Teleport; its points
    are thousands of km from its origin, outside morsim's world, so here the
    point is 6 km away and the oracle is a scene whose origin is there."""
    t = free_ports(1)[0]
    srv = mag_world(start_server, (43.6, 1.4333, 135.0),
                    [component("heli.teleport", "Teleport", t,
                               modifiers=[{"name": "geodetic"}])])
    srv.sync.step(2)
    at_origin = data(srv, "heli.mag")
    tele = srv.stream("heli.teleport")
    tele.send(json.dumps({"x": 43.65, "y": 1.40, "z": 1135.0, "yaw": 0.0, "pitch": 0.0,
                          "roll": 0.0}) + "\n")
    settle()
    step_until(srv, lambda: data(srv, "heli.pose")["z"] > 900, "the geodetic teleport")
    srv.sync.step(1)
    moved = data(srv, "heli.mag")
    other = mag_world(start_server, (43.65, 1.40, 1135.0))
    other.sync.step(2)
    there = data(other, "heli.mag")
    for k in "xyz":
        assert moved[k] == pytest.approx(there[k], abs=0.05), (k, moved, there)
    # and it moved: 1 km up and 6 km away the field differs
    assert abs(moved["z"] - at_origin["z"]) > 5.0, (moved, at_origin)


# ---------------------------------------------------------------------- IMU

def test_imu_at_rest_and_turning(start_server):
    srv = start(start_server, [robot("robot", [
        component("robot.motion", "MotionVW"),
        component("robot.imu", "IMU", translate=[0, 0, 0.4]),
        component("robot.imu_pos", "IMU", translate=[0, 0, 0.4],
                  properties={"ComputationMode": "Position"})],
        rtype="ATRV", pose=[0, 0, 0.1, 0, 0, 0])],
        properties={"longitude": 1.4333, "latitude": 43.6, "altitude": 135.0})
    srv.sync.step(RATE)
    for name in ("robot.imu", "robot.imu_pos"):
        d = data(srv, name)
        assert list(d) == ["timestamp", "angular_velocity", "linear_acceleration",
                           "magnetic_field"]
        ax, ay, az = d["linear_acceleration"]
        assert az == pytest.approx(9.81, abs=0.05), d
        assert abs(ax) < 0.05 and abs(ay) < 0.05, d
        assert all(abs(w) < 0.01 for w in d["angular_velocity"]), d
        # Toulouse's field: some 23 uT north, 40 uT down
        mx, my, mz = d["magnetic_field"]
        assert 20000 < mx < 26000 and 36000 < mz < 44000, d
    srv.svc.call_ok("v", "robot.motion", "set_speed", [0.0, 0.5])
    srv.sync.step(RATE)
    for name in ("robot.imu", "robot.imu_pos"):
        d = data(srv, name)
        assert d["angular_velocity"][2] == pytest.approx(0.5, abs=0.01), d
        assert abs(d["angular_velocity"][0]) < 0.01 and abs(d["angular_velocity"][1]) < 0.01
        assert d["linear_acceleration"][2] == pytest.approx(9.81, abs=0.1), d


# -------------------------------------------------------------- Thermometer

def test_thermometer_near_a_fire(start_server):
    srv = start(start_server, [robot("probe", [
        component("probe.temp", "Thermometer")], pose=[0, 0, 1, 0, 0, 0])],
        objects=[{"name": "campfire", "shape": "box", "size": [0.5, 0.5, 0.5],
                  "translate": [3, 4, 1], "properties": {"Fire": True}}])
    srv.sync.step(2)
    assert data(srv, "probe.temp")["temperature"] == pytest.approx(
        15.0 + 200.0 * math.exp(-0.2 * 5.0), abs=1e-9)
    srv.svc.call_ok("m", "simulation", "set_object_position", ["probe", [3, 3, 1]])
    srv.sync.step(2)
    assert data(srv, "probe.temp")["temperature"] == pytest.approx(
        15.0 + 200.0 * math.exp(-0.2), abs=1e-9)
    srv.svc.call_ok("m", "simulation", "set_object_position", ["probe", [3, 500, 1]])
    srv.sync.step(2)
    assert data(srv, "probe.temp")["temperature"] == pytest.approx(15.0, abs=1e-9)


# ------------------------------------------------------------------ Attitude

def test_attitude_of_a_rotated_robot(start_server):
    srv = start(start_server, [robot("heli", [
        component("heli.att", "Attitude")],
        rotate=[math.pi / 16, math.pi / 8, math.pi / 2], translate=[0, 0, 5])])
    srv.sync.step(3)
    d = data(srv, "heli.att")
    assert list(d) == ["timestamp", "rotation", "angular_velocity"]
    assert set(d["rotation"]) == {"yaw", "pitch", "roll"}
    assert d["rotation"]["roll"] == pytest.approx(math.pi / 16, abs=1e-9)
    assert d["rotation"]["pitch"] == pytest.approx(math.pi / 8, abs=1e-9)
    assert d["rotation"]["yaw"] == pytest.approx(math.pi / 2, abs=1e-9)
    assert all(abs(w) < 1e-9 for w in d["angular_velocity"]), d


# ------------------------------------------------------------------ Airspeed

def test_airspeed_at_10_m_s(start_server):
    srv = start(start_server, [robot("robot", [
        component("robot.motion", "MotionVW"),
        component("robot.air", "Airspeed", translate=[0, 0, 0.5])],
        rtype="ATRV", pose=[0, 0, 0.1, 0, 0, 0])])
    srv.sync.step(10)
    assert data(srv, "robot.air")["diff_pressure"] == pytest.approx(0.0, abs=0.01)
    srv.svc.call_ok("v", "robot.motion", "set_speed", [10.0, 0.0])
    srv.sync.step(RATE)
    assert data(srv, "robot.air")["diff_pressure"] == pytest.approx(0.5 * 1.225 * 100, abs=0.5)
