"""Geodesy over the real server (issue 12; reference 4.1's GPS row, 4.3's
coordinate modifiers, 5.4's environment properties).

MORSE's own scenes (testing/base/gps_testing.py, ecef_testing.py,
geodetic_testing.py): an ATRV at (10, 8) (its origin rests at z 0.1) with
longitude 43.6, latitude 1.4333, altitude 135, stepped in lockstep and read
with get_local_data, stream lines sent to the actuators.

* GPS raw reports altitude 135.1 within 0.01 (MORSE's test), latitude and
  longitude within 1e-4 degrees of the origin; extended adds date, time and
  heading (Infinity at rest).
* ECEF of (10, 8, 0.1) is (4617522.748, 4397221.061, 158481.297) within a
  centimetre, on a GPS and on a Pose; geodetic gives (43.6000883,
  1.433372470, 135.1).
* UTM: with no offset given, the easting and northing are what
  GeographicLib's own GeoConvert answers (run here, separately) for the
  geodetic position the geodetic modifier reports, in the zone it names
  (38n), within a millimetre; with UTMXOffset/UTMYOffset they are MORSE's
  offsets added.
* NED on a Pose reads (y, x, -z) and a Teleport with NED sent that reading
  puts the robot back where it was; ECEF and geodetic on a Teleport take
  MORSE's values back to (10, 8, 0.1).
"""

import json
import math
import shutil
import subprocess

import pytest

from conftest import component, free_ports, scene

RATE = 60
ORIGIN = {"longitude": 43.6, "latitude": 1.4333, "altitude": 135.0}


def geo_scene(comps, props=ORIGIN, at=(10.0, 8.0)):
    s = scene(comps, environment={"tick_rate": RATE, "relative_time": True,
                                  "properties": dict(props)})
    s["robots"][0]["translate"] = [at[0], at[1], 0.0]
    return s


def start(start_server, comps, props=ORIGIN, at=(10.0, 8.0)):
    srv = start_server(geo_scene(comps, props, at), sync=True)
    srv.sync = srv.lockstep()
    srv.svc = srv.client()
    srv.sync.step(30)  # settled on the ground
    return srv


def data(srv, name):
    return srv.svc.call_ok("d", name, "get_local_data")


def mod(name, **props):
    m = {"name": name}
    if props:
        m["properties"] = props
    return [m]


@pytest.fixture
def sensors(start_server):
    comps = [
        component("robot.gps", "GPS"),
        component("robot.gps_raw", "GPS", level="raw"),
        component("robot.gps_ext", "GPS", level="extended"),
        component("robot.gps_ecef", "GPS", modifiers=mod("ECEF")),
        component("robot.pose", "Pose"),
        component("robot.pose_ecef", "Pose", modifiers=mod("ECEF")),
        component("robot.pose_geo", "Pose", modifiers=mod("geodetic")),
        component("robot.pose_utm", "Pose", modifiers=mod("UTM")),
        component("robot.pose_ned", "Pose", modifiers=mod("NED")),
    ]
    return start(start_server, comps)


def test_gps_levels_and_raw_altitude(sensors):
    d = sensors.svc.call_ok("1", "simulation", "details")
    comps = d["robots"][0]["components"]
    assert comps["robot.gps"]["type"] == "GPS"
    assert comps["robot.gps_raw"]["type"] == "RawGPS"
    assert comps["robot.gps_ext"]["type"] == "ExtendedGPS"
    simple = data(sensors, "robot.gps")
    assert set(simple) == {"timestamp", "x", "y", "z"}
    assert simple["x"] == pytest.approx(10.0, abs=0.02)
    assert simple["y"] == pytest.approx(8.0, abs=0.02)
    assert simple["z"] == pytest.approx(0.1, abs=0.02)
    raw = data(sensors, "robot.gps_raw")
    assert set(raw) == {"timestamp", "longitude", "latitude", "altitude", "velocity"}
    assert raw["altitude"] == pytest.approx(135.1, abs=0.01)
    assert raw["latitude"] == pytest.approx(1.4333, abs=1e-4)
    assert raw["longitude"] == pytest.approx(43.6, abs=1e-4)
    assert all(abs(v) < 1e-3 for v in raw["velocity"])
    ext = data(sensors, "robot.gps_ext")
    assert list(ext) == ["timestamp", "longitude", "latitude", "altitude", "velocity", "date",
                         "time", "heading"]
    assert ext["date"] == "010170" and ext["time"] == "000000"  # relative time: the epoch
    assert math.isinf(ext["heading"])  # at rest


def test_ecef_and_geodetic_morse_values(sensors):
    for name in ("robot.gps_ecef", "robot.pose_ecef"):
        e = data(sensors, name)
        assert e["x"] == pytest.approx(4617522.748, abs=0.01), name
        assert e["y"] == pytest.approx(4397221.061, abs=0.01), name
        assert e["z"] == pytest.approx(158481.297, abs=0.01), name
    g = data(sensors, "robot.pose_geo")
    assert g["x"] == pytest.approx(43.6000883, abs=2e-7)
    assert g["y"] == pytest.approx(1.433372470, abs=2e-7)
    assert g["z"] == pytest.approx(135.1, abs=0.01)


def geoconvert_utm(lat, lon):
    """GeographicLib's own answer: `GeoConvert -u` ('38n 344257.7170
    158478.6460')."""
    tool = shutil.which("GeoConvert")
    if not tool:
        pytest.skip("GeoConvert (Debian's geographiclib-tools) is not installed")
    out = subprocess.run([tool, "-u", "-p", "4"], input=f"{lat:.15f} {lon:.15f}\n",
                         capture_output=True, text=True, timeout=10, check=True).stdout.split()
    return out[0], float(out[1]), float(out[2])


def test_utm_is_geographiclib_projection(sensors):
    g = data(sensors, "robot.pose_geo")
    u = data(sensors, "robot.pose_utm")
    zone, easting, northing = geoconvert_utm(g["y"], g["x"])
    assert zone == "38n"
    assert u["x"] == pytest.approx(easting, abs=1e-3)
    assert u["y"] == pytest.approx(northing, abs=1e-3)
    assert u["z"] == pytest.approx(g["z"], abs=1e-6)
    assert "robot.pose_utm: UTM zone 38N" in sensors.log()


def test_utm_offsets_from_the_environment(start_server):
    props = dict(ORIGIN, UTMXOffset="344247.883", UTMYOffset=158470.651)
    srv = start(start_server, [component("robot.pose", "Pose"),
                               component("robot.pose_utm", "Pose", modifiers=mod("UTM")),
                               component("robot.pose_kw", "Pose",
                                         modifiers=mod("UTM", x_offset=1000.0))], props)
    p, u, k = (data(srv, n) for n in ("robot.pose", "robot.pose_utm", "robot.pose_kw"))
    assert u["x"] == pytest.approx(p["x"] + 344247.883, abs=1e-6)
    assert u["y"] == pytest.approx(p["y"] + 158470.651, abs=1e-6)
    assert u["z"] == pytest.approx(p["z"], abs=1e-9)
    # alter()'s keyword first, then the environment
    assert k["x"] == pytest.approx(p["x"] + 1000.0, abs=1e-6)
    assert k["y"] == pytest.approx(p["y"] + 158470.651, abs=1e-6)


def teleport_world(start_server, modifier, at=(10.0, 8.0)):
    (port,) = free_ports(1)
    comps = [component("robot.pose", "Pose"), component("robot.pose_ned", "Pose",
                                                        modifiers=mod("NED")),
             component("robot.tp", "Teleport", port, modifiers=mod(modifier))]
    srv = start(start_server, comps, at=at)
    srv.tp = srv.stream("robot.tp")
    return srv


def teleport(srv, x, y, z):
    line = {"x": x, "y": y, "z": z, "yaw": 0.0, "pitch": 0.0, "roll": 0.0}
    srv.tp.send((json.dumps(line) + "\n").encode())
    # the line is taken on a tick after it arrived
    for _ in range(50):
        srv.sync.step(1)
        p = data(srv, "robot.pose")
        if math.dist((p["x"], p["y"]), (10.0, 8.0)) > 1.0:
            return p
    return data(srv, "robot.pose")


def test_ned_on_a_pose_and_a_teleport_round_trips(start_server):
    srv = teleport_world(start_server, "NED")
    p, n = data(srv, "robot.pose"), data(srv, "robot.pose_ned")
    assert (n["x"], n["y"], n["z"]) == (p["y"], p["x"], -p["z"])
    # a NED goal: north 30, east -4, down -2 -> x -4, y 30, z 2
    q = teleport(srv, 30.0, -4.0, -2.0)
    assert (q["x"], q["y"], q["z"]) == pytest.approx((-4.0, 30.0, 2.0), abs=1e-6)
    back = data(srv, "robot.pose_ned")
    assert (back["x"], back["y"], back["z"]) == pytest.approx((30.0, -4.0, -2.0), abs=1e-6)


@pytest.mark.parametrize("modifier,goal", [
    ("ECEF", (4617522.748, 4397221.061, 158481.296875)),
    ("geodetic", (43.6000883, 1.433372470, 135.1)),
])
def test_teleport_takes_morse_values_back(start_server, modifier, goal):
    """The robot starts at the origin; MORSE's values of (10, 8, 0.1) sent
    to the Teleport through the modifier put it there."""
    srv = teleport_world(start_server, modifier, at=(0.0, 0.0))
    p = data(srv, "robot.pose")
    assert math.hypot(p["x"], p["y"]) < 0.02
    line = dict(zip("xyz", goal), yaw=0.0, pitch=0.0, roll=0.0)
    srv.tp.send((json.dumps(line) + "\n").encode())
    for _ in range(50):
        srv.sync.step(1)
        p = data(srv, "robot.pose")
        if math.hypot(p["x"], p["y"]) > 1.0:
            break
    srv.sync.step(2)
    p = data(srv, "robot.pose")
    assert (p["x"], p["y"], p["z"]) == pytest.approx((10.0, 8.0, 0.1), abs=0.02)
