"""The range sensors over the real server and real sockets (issue 11):
LaserScanner presets (Sick, Hokuyo, SickLDMRS) in MORSE's indoors-1/boxes,
RadarAltimeter, Proximity.

Every world runs in lockstep (the time-sync port's `@lockstep`), so what a
reading sees is fixed in ticks. The geometry is reference 4.4's: RedBox
(1 x 1 x 1.8 m) at (-7.5, 0), so its near face is the plane x = -7.0, and
GreenBox at (-6.5, 6.0); a robot at (-4.5, 0) turned round (yaw pi) faces
RedBox 2.5 m away, GreenBox on its right, nothing on its left within 10 m.
"""

import json
import math
import time

import pytest

from conftest import component, free_ports

RATE = 60


def robot(name, pose, components=(), properties=None, services=False):
    r = {"name": name, "type": "ATRV", "pose": list(pose), "services": services,
         "components": list(components)}
    if properties:
        r["properties"] = properties
    return r


def world(start_server, robots, environment="indoors-1/boxes"):
    s = {"morsim_scene": 1,
         "environment": {"name": environment, "tick_rate": RATE, "relative_time": True},
         "robots": robots}
    srv = start_server(s, sync=True)
    srv.sync = srv.lockstep()
    srv.svc = srv.client()
    return srv


FACING_REDBOX = [-4.5, 0.0, 0.1, 0.0, 0.0, math.pi]


def next_reading(srv, name, ticks=6):
    """Steps one tick at a time until `name`'s record has a new timestamp
    (at most `ticks` + 1 ticks: the world ran on its own before the
    lockstep client took it, so the phase of a 10 Hz sensor is not known);
    returns the record."""
    before = srv.svc.call_ok("r0", name, "get_local_data")["timestamp"]
    for _ in range(ticks + 1):
        srv.sync.step(1)
        rec = srv.svc.call_ok("r1", name, "get_local_data")
        if rec["timestamp"] != before:
            return rec
    pytest.fail(f"{name} published nothing new in {ticks + 1} ticks")


def laser(name, ctype, port=None, props=None, pose=(0, 0, 0.9, 0, 0, 0), level=None):
    extra = {"pose": list(pose)}
    if props:
        extra["properties"] = props
    if level:
        extra["level"] = level
    return component(name, ctype, port, **extra)


def test_sick_sees_the_box_ahead_at_index_90(start_server):
    port, = free_ports(1)
    srv = world(start_server, [robot("robot", FACING_REDBOX,
                                     [laser("robot.sick", "Sick", port, {"laser_range": 10.0})])])
    stream = srv.stream("robot.sick")
    time.sleep(0.2)  # the reader is registered; no tick runs meanwhile
    srv.sync.step(6)  # one scan at 10 Hz in a 60 Hz world
    line = stream.readline()
    scan = json.loads(line)
    assert list(scan) == ["timestamp", "point_list", "range_list"]
    ranges, points = scan["range_list"], scan["point_list"]
    assert len(ranges) == len(points) == 181
    # straight ahead: RedBox's face 2.5 m away, on the sensor's axis
    assert ranges[90] == pytest.approx(2.5, abs=1e-3)
    assert points[90] == pytest.approx([2.5, 0.0, 0.0], abs=1e-3)
    # 5 degrees to the right (index 85) and to the left (95) of it
    for i, a in ((85, -5.0), (95, 5.0)):
        t = math.radians(a)
        assert points[i] == pytest.approx([2.5, 2.5 * math.tan(t), 0.0], abs=1e-3)
        assert ranges[i] == pytest.approx(2.5 / math.cos(t), abs=1e-3)
    # the box is 1 m wide: seen from -11 to +11 degrees (|2.5 tan a| <= 0.5)
    for i in range(80, 101):
        assert ranges[i] == pytest.approx(2.5 / math.cos(math.radians(i - 90)), abs=1e-3)
    # on the left (world -y) nothing within 10 m: MORSE's miss
    for i in range(105, 181):
        assert points[i] == [0.0, 0.0, 0.0]
        assert ranges[i] == 10.0
    assert '"point_list": [' in line and "[0.0, 0.0, 0.0]" in line
    # GreenBox on the right, about 5.8 m (MORSE's sick_testing.py)
    for i in range(16, 22):
        assert ranges[i] == pytest.approx(5.8, abs=0.15)
    # the same record through the service
    assert srv.svc.call_ok("1", "robot.sick", "get_local_data") == scan


def test_laser_range_and_frequency(start_server):
    srv = world(start_server, [robot("robot", FACING_REDBOX, [laser("robot.sick", "Sick")])])
    scan = next_reading(srv, "robot.sick")
    # the default 30 m reaches the wall Plane on the left (reference 4.4's
    # x = -17.7: -17.712151 in MORSE's .blend, a plane from y -14.53 to
    # 15.29), up to about 47 degrees; beyond, nothing
    assert scan["range_list"][90 + 40] == pytest.approx(
        (17.712151 - 4.5) / math.cos(math.radians(40)), abs=1e-3)
    assert scan["range_list"][180] == 30.0 and scan["point_list"][180] == [0.0, 0.0, 0.0]
    # laser_range applies at once; the Sick scans at 10 Hz
    assert srv.svc.call_ok("2", "robot.sick", "set_property", ["laser_range", 2.0]) is None
    srv.sync.step(5)
    assert srv.svc.call_ok("3", "robot.sick", "get_local_data") == scan  # no new scan yet
    srv.sync.step(1)
    later = srv.svc.call_ok("4", "robot.sick", "get_local_data")
    assert later["timestamp"] == pytest.approx(scan["timestamp"] + 0.1, abs=1e-9)
    assert later["range_list"][90] == 2.0 and later["point_list"][90] == [0.0, 0.0, 0.0]


def test_hokuyo_has_1081_rays(start_server):
    srv = world(start_server, [robot("robot", FACING_REDBOX, [laser("robot.hokuyo", "Hokuyo")])])
    scan = next_reading(srv, "robot.hokuyo")
    assert len(scan["range_list"]) == len(scan["point_list"]) == 1081
    # 270 degrees at 0.25: index 540 straight ahead, at RedBox
    assert scan["range_list"][540] == pytest.approx(2.5, abs=1e-3)
    assert scan["point_list"][540] == pytest.approx([2.5, 0.0, 0.0], abs=1e-3)
    details = srv.svc.call_ok("2", "simulation", "details")
    assert details["robots"][0]["components"]["robot.hokuyo"]["type"] == "LaserScanner"


def test_sick_ldmrs_has_4_layers(start_server):
    srv = world(start_server, [robot("robot", FACING_REDBOX, [laser("robot.ldmrs", "SickLDMRS")])])
    scan = next_reading(srv, "robot.ldmrs", ticks=15)  # 4 Hz
    assert len(scan["range_list"]) == 4 * 401
    # each layer of 401 rays over 100 degrees; layer k's vertical angle is
    # 1.2 - 0.8 k degrees, and layers 0 and 2 are shifted by 0.125 degrees:
    # its middle ray meets RedBox's face at z = 2.5 sin(v) / cos(a)
    for layer in range(4):
        v = math.radians(1.2 - 0.8 * layer)
        a = math.radians(0.125 if layer % 2 == 0 else 0.0)
        p = scan["point_list"][layer * 401 + 200]
        assert p == pytest.approx([2.5, 2.5 * math.tan(a), 2.5 * math.sin(v) / math.cos(a)],
                                  abs=1e-3), (layer, p)


def test_rssi_level(start_server):
    port, = free_ports(1)
    srv = world(start_server, [robot("robot", FACING_REDBOX,
                                     [laser("robot.sick", "Sick", port, {"laser_range": 10.0},
                                            level="rssi")])])
    stream = srv.stream("robot.sick")
    time.sleep(0.2)
    srv.sync.step(6)
    line = stream.readline()
    scan = json.loads(line)
    assert list(scan) == ["timestamp", "point_list", "range_list", "remission_list"]
    assert scan["remission_list"][90] == 0.5 and scan["remission_list"][180] == 0
    assert '"remission_list": [' in line and ", 0, 0]}" in line  # a miss is MORSE's int 0
    details = srv.svc.call_ok("1", "simulation", "details")
    assert details["robots"][0]["components"]["robot.sick"]["type"] == "RSSILaserScanner"


def test_radar_altimeter(start_server):
    port, = free_ports(1)
    srv = world(start_server, [
        robot("low", [0, 0, 0.1, 0, 0, 0],
              [component("low.alt", "RadarAltimeter", pose=[0, 0, 0.5, 0, 0, 0])]),
        robot("high", [2, 2, 20.0, 0, 0, 0],
              [component("high.alt", "RadarAltimeter"),
               component("high.far", "RadarAltimeter", port, properties={"MaxRange": 10.0})],
              properties={"NoGravity": True}),
    ], environment="empty")
    stream = srv.stream("high.far")
    time.sleep(0.2)
    srv.sync.step(30)
    low = srv.svc.call_ok("1", "low.alt", "get_local_data")["z"]
    assert low == pytest.approx(0.6, abs=2e-3)  # an ATRV's origin rests 0.10 up
    high = srv.svc.call_ok("2", "high.alt", "get_local_data")["z"]
    assert high == pytest.approx(20.0, abs=0.01)
    # past MaxRange: the token Infinity, as MORSE's json.dumps wrote inf
    line = stream.readline()
    assert line.endswith('"z": Infinity}'), line
    assert math.isinf(json.loads(line)["z"])
    assert srv.svc.call("3", "high.far", "get_local_data").endswith('"z": Infinity}')
    assert srv.svc.call_ok("4", "high.far", "set_property", ["MaxRange", 25.0]) is None
    srv.sync.step(1)
    assert srv.svc.call_ok("5", "high.far", "get_local_data")["z"] == pytest.approx(high, abs=0.01)


def test_proximity_tracks_tagged_robots_in_range(start_server):
    srv = world(start_server, [
        robot("robot", [0, 0, 0.1, 0, 0, 0],
              [component("robot.prox", "Proximity", properties={"Track": "Catch_me"})]),
        robot("tagged", [5, 0, 0.1, 0, 0, 0], properties={"Catch_me": True}),
        robot("plain", [0, 3, 0.1, 0, 0, 0]),
        robot("far", [0, -40, 0.1, 0, 0, 0], properties={"Catch_me": True}),
    ], environment="empty")
    rec = next_reading(srv, "robot.prox", ticks=5)  # 12 Hz
    assert list(rec) == ["timestamp", "near_objects", "near_robots"]
    assert list(rec["near_objects"]) == ["tagged"]
    assert rec["near_objects"]["tagged"] == pytest.approx(5.0, abs=1e-3)
    assert rec["near_robots"] == rec["near_objects"]
    # set_range: 4 m leaves `tagged` out, 50 m takes `far` in (12 Hz: every fifth tick)
    assert srv.svc.call_ok("2", "robot.prox", "set_range", [4]) is None
    srv.sync.step(5)
    assert srv.svc.call_ok("3", "robot.prox", "get_local_data")["near_objects"] == {}
    assert srv.svc.call_ok("4", "robot.prox", "set_range", [50]) is None
    srv.sync.step(5)
    near = srv.svc.call_ok("5", "robot.prox", "get_local_data")["near_objects"]
    assert sorted(near) == ["far", "tagged"]
    assert near["far"] == pytest.approx(40.0, abs=1e-3)
    # set_tracked_tag: MORSE's Robot_Tag, which every robot carries
    assert srv.svc.call_ok("6", "robot.prox", "set_tracked_tag", ["Robot_Tag"]) is None
    srv.sync.step(5)
    near = srv.svc.call_ok("7", "robot.prox", "get_local_data")["near_objects"]
    assert sorted(near) == ["far", "plain", "tagged"]
    assert srv.svc.call_ok("8", "robot.prox", "set_tracked_tag", ["Nobody"]) is None
    srv.sync.step(5)
    assert srv.svc.call_ok("9", "robot.prox", "get_local_data")["near_objects"] == {}
    props = srv.svc.call_ok("10", "robot.prox", "get_properties")["properties"]
    assert props["Range"][0] == 50.0 and props["Track"][0] == "Nobody"


def test_proximity_sees_tagged_boxes(start_server):
    """indoors-1/boxes' boxes carry the game property Object."""
    srv = world(start_server, [
        robot("robot", [-4.5, 0, 0.1, 0, 0, 0],
              [component("robot.prox", "Proximity",
                         properties={"Track": "Object", "Range": 4.0})])])
    srv.sync.step(60)  # the boxes settle on the ground
    near = srv.svc.call_ok("1", "robot.prox", "get_local_data")["near_objects"]
    assert sorted(near) == ["BlueBox", "RedBox"]
    # from the robot's origin (z 0.1) to each box's origin (z 0.9)
    assert near["RedBox"] == pytest.approx(math.hypot(3.0, 0.8), abs=0.01)
    assert near["BlueBox"] == pytest.approx(math.sqrt(1.0 + 9.0 + 0.64), abs=0.01)
