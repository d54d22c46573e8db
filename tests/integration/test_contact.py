"""Contact and perception between scene objects, over real sockets (issue
11: Collision, SearchAndRescue with a Victim, `communication
distance_and_view`, Waypoint obstacle avoidance, `get_scene_objects` with
an environment's objects, the CameraFP services).

Every world runs in lockstep (the time-sync port's `@lockstep`
extension), so what happens in a number of ticks is exact; streams are
read after the ticks that produced them, and "nothing published" is a
silence of 0.3 s on a stream the server would have written to at once.
"""

import json
import math

import pytest

from conftest import component, free_ports, scene

RATE = 60


def ticks(seconds):
    return round(seconds * RATE)


def lines(stream, duration=0.3):
    """The JSON records that arrived on a stream within `duration` s."""
    data = stream.read_for(duration).decode()
    return [json.loads(l) for l in data.splitlines() if l]


def started(start_server, s):
    srv = start_server(s, sync=True)
    srv.sync = srv.lockstep()
    srv.svc = srv.client()
    return srv


# ------------------------------------------------------------- Collision

def collision_scene(port, obstacle_props, obstacle_robot=False):
    """An ATRV `robot` at the origin with a MotionVW and a Collision 0.7 m
    ahead and 0.2 m up (MORSE's collision_testing.py) that reports only
    objects with the property `obstacle`; in front, 2.5 m to 3.5 m along
    x, a static 1 x 1 x 1.8 m box `crate` with `obstacle_props`, or
    (obstacle_robot) MORSE's ATRV `dala` there instead."""
    s = scene([component("robot.motion", "MotionVW"),
               component("robot.collision", "Collision", port,
                         pose=[0.7, 0, 0.2, 0, 0, 0],
                         properties={"only_objects_with_property": "obstacle"})],
              environment={"tick_rate": RATE, "relative_time": True})
    if obstacle_robot:
        s["robots"].append({"name": "dala", "type": "ATRV", "pose": [3.07, 0, 0.1, 0, 0, 0],
                            "properties": obstacle_props})
    else:
        s["objects"] = [{"name": "crate", "shape": "box", "size": [1, 1, 1.8],
                         "translate": [3.0, 0, 0.9], "properties": obstacle_props}]
    return s


@pytest.mark.parametrize("obstacle", ["crate", "dala"])
def test_collision_reports_contact_and_its_end_once(start_server, obstacle):
    port = free_ports(1)[0]
    srv = started(start_server, collision_scene(port, {"obstacle": 1},
                                                obstacle_robot=obstacle == "dala"))
    stream = srv.stream("robot.collision")
    srv.sync.step(ticks(0.5))
    stream.expect_silence(0.3)  # nothing touches: nothing is published
    assert srv.svc.call_ok("v", "robot.motion", "set_speed", [1.0, 0.0]) is None
    srv.sync.step(ticks(1.0))  # the sensor is at x = 1.7, 0.8 m short of the crate
    stream.expect_silence(0.3)
    srv.sync.step(ticks(1.5))  # it reached the obstacle's face 2.5 m out (at about 1.8 s)
    got = lines(stream)
    assert len(got) > 10, got
    for r in got:
        assert list(r) == ["timestamp", "collision", "objects"]
        assert r["collision"] is True and r["objects"] == obstacle, r
    # backing off: the contact ends, reported once, then nothing
    assert srv.svc.call_ok("v", "robot.motion", "set_speed", [-1.0, 0.0]) is None
    srv.sync.step(ticks(1.0))
    got = lines(stream)
    ended = [r for r in got if not r["collision"]]
    assert len(ended) == 1, got
    assert ended == [got[-1]] and ended[0]["objects"] == ""
    assert srv.svc.call_ok("s", "robot.motion", "set_speed", [0.0, 0.0]) is None
    srv.sync.step(ticks(1.0))
    stream.expect_silence(0.3)


def test_collision_ignores_objects_without_the_property(start_server):
    port = free_ports(1)[0]
    srv = started(start_server, collision_scene(port, {"Label": "crate"}))
    stream = srv.stream("robot.collision")
    assert srv.svc.call_ok("v", "robot.motion", "set_speed", [1.0, 0.0]) is None
    srv.sync.step(ticks(3.0))
    # the robot is against the crate (its front at 2.5 m), the sensor inside it
    det = srv.svc.call_ok("d", "simulation", "get_scene_objects")
    assert det["robot"][1][0] == pytest.approx(2.5 - 0.57, abs=0.05)
    stream.expect_silence(0.3)
    rec = srv.svc.call_ok("g", "robot.collision", "get_local_data")
    assert rec == {"timestamp": 0.0, "collision": False, "objects": ""}


# ----------------------------------------------- SearchAndRescue, Victim

def rescue_scene(port):
    """MORSE's search_and_rescue_testing.py: an ATRV with a SearchAndRescue
    (Heal_range 1, Abilities 1..5, Angle 90, Distance 2), a Victim at
    (10, 0)."""
    s = scene([component("robot.victim_detector", "SearchAndRescue", port,
                         properties={"Heal_range": 1.0, "Abilities": "1,2,3,4,5",
                                     "Angle": 90.0, "Distance": 2.0})],
              environment={"tick_rate": RATE, "relative_time": True})
    s["robots"].append({"name": "Victim", "type": "Victim", "pose": [10, 0, 0, 0, 0, 0],
                        "components": []})
    return s


def put(srv, robot, x, yaw):
    assert srv.svc.call_ok("m", "simulation", "set_object_position",
                           [robot, [x, 0, 0.1], [0, 0, yaw]]) is None
    srv.sync.step(ticks(0.2))  # at least one tick of the 6 Hz sensor


def victims(srv):
    return srv.svc.call_ok("v", "robot.victim_detector", "get_local_data")["victim_dict"]


def heal(srv, client, rid, max_seconds=3.0):
    """Sends `heal` and steps until it answers; returns the answer."""
    client.send(f"{rid} robot.victim_detector heal\n")
    for _ in range(ticks(max_seconds) // 6):
        srv.sync.step(6)
        try:
            return client.readline(timeout=0.05)
        except TimeoutError:
            pass
    pytest.fail("heal never answered")


def test_search_and_rescue_sees_a_victim_ahead_and_heals_it(start_server):
    port = free_ports(1)[0]
    srv = started(start_server, rescue_scene(port))
    healer = srv.client()
    assert srv.svc.call_ok("a", "robot.victim_detector", "get_robot_abilities") == [1, 2, 3, 4, 5]
    srv.sync.step(ticks(0.2))
    assert victims(srv) == {}
    # 2 m from the victim, facing it: seen, not healable from there
    put(srv, "robot", 8.0, 0.0)
    v = victims(srv)
    assert list(v) == ["Victim"]
    assert v["Victim"]["requirements"] == [1, 2, 3] and v["Victim"]["severity"] == 10
    assert v["Victim"]["coordinate"]["x"] == pytest.approx(10.0, abs=0.01)
    assert srv.svc.call_ok("s", "robot.victim_detector", "get_victim_severity") == 10
    assert srv.svc.call_ok("r", "robot.victim_detector", "get_victim_requirements") == [1, 2, 3]
    assert heal(srv, healer, "h1") == 'h1 FAILED "No victim within range (1.00 m)"'
    # turned away: behind the sensor, not seen
    put(srv, "robot", 8.0, math.pi)
    assert victims(srv) == {}
    assert srv.svc.call("s", "robot.victim_detector", "get_victim_severity") == \
        's FAILED "No victim within range (2.00 m)"'
    assert heal(srv, healer, "h2") == 'h2 FAILED "No victim within range (2.00 m)"'
    # close enough: healed in 10 ticks of the 6 Hz sensor
    put(srv, "robot", 9.2, 0.0)
    assert heal(srv, healer, "h3") == "h3 SUCCESS \"Victim 'Victim' healed\""
    srv.sync.step(ticks(0.2))
    v = victims(srv)
    assert v["Victim"]["requirements"] == [] and v["Victim"]["severity"] == 0
    # the stream carries the same record
    stream = srv.stream("robot.victim_detector")
    srv.sync.step(ticks(0.5))
    got = lines(stream)
    assert got and got[-1]["victim_dict"]["Victim"]["severity"] == 0


# ---------------------------------------------- communication, scene objects

def test_distance_and_view_in_indoors_boxes(start_server):
    """MORSE's communication_service_testing.py: mana at the origin, minnie
    10 m east, munu 10 m west behind the RedBox at (-7.5, 0)."""
    s = {"morsim_scene": 1,
         "environment": {"name": "indoors-1/boxes", "tick_rate": RATE, "relative_time": True},
         "robots": [{"name": n, "type": "ATRV", "pose": [x, 0, 0.1, 0, 0, 0]}
                    for n, x in (("mana", 0.0), ("minnie", 10.0), ("munu", -10.0))]}
    srv = started(start_server, s)
    srv.sync.step(ticks(1.0))
    ans = srv.svc.call("1", "communication", "distance_and_view")
    assert ans.startswith('1 FAILED "Socket service manager: parameters expected'), ans
    assert srv.svc.call("2", "communication", "distance_and_view", ["mana", "unknow_robot"]) == \
        '2 FAILED "unknow_robot does not exist in the simulation "'
    d, seen = srv.svc.call_ok("3", "communication", "distance_and_view", ["mana", "minnie"])
    assert d == pytest.approx(10.0, abs=0.01) and seen is True
    d, seen = srv.svc.call_ok("4", "communication", "distance_and_view", ["mana", "munu"])
    assert d == pytest.approx(10.0, abs=0.01) and seen is False
    d, seen = srv.svc.call_ok("5", "communication", "distance_and_view", ["minnie", "munu"])
    assert d == pytest.approx(20.0, abs=0.01) and seen is False
    # get_scene_objects lists the environment's objects with the robots
    objs = srv.svc.call_ok("6", "simulation", "get_scene_objects")
    assert {"mana", "minnie", "munu", "RedBox", "GreenBox", "BlueBox", "Plane"} <= set(objs)
    assert objs["RedBox"][1][:2] == pytest.approx([-7.5, 0.0], abs=0.01)


def test_distance_and_view_with_and_without_a_box_between(start_server):
    s = scene([], robot="r1", environment={"tick_rate": RATE, "relative_time": True})
    s["robots"].append({"name": "r2", "type": "ATRV", "pose": [6, 2, 0.1, 0, 0, 0]})
    s["objects"] = [{"name": "wall", "shape": "box", "size": [0.2, 2, 1.5],
                     "translate": [3, 1, 0.75]}]
    srv = started(start_server, s)
    srv.sync.step(ticks(0.5))
    d, seen = srv.svc.call_ok("1", "communication", "distance_and_view", ["r1", "r2"])
    assert d == pytest.approx(math.hypot(6, 2), abs=0.01) and seen is False
    d, seen = srv.svc.call_ok("2", "communication", "distance_and_view", ["r2", "r1"])
    assert seen is False
    # the wall moved out of the way: they see each other
    assert srv.svc.call_ok("3", "simulation", "set_object_position",
                           ["wall", [3, 10, 0.75]]) is None
    srv.sync.step(1)
    d, seen = srv.svc.call_ok("4", "communication", "distance_and_view", ["r1", "r2"])
    assert d == pytest.approx(math.hypot(6, 2), abs=0.01) and seen is True
    assert srv.svc.call_ok("5", "communication", "distance_and_view", ["r2", "r1"])[1] is True


def test_camerafp_services_answer_as_morse_defaults(start_server):
    """Clients ask the CameraFP at start; MORSE's builder put it at (5, -5, 5)."""
    srv = started(start_server, scene([], environment={"relative_time": True}))
    assert srv.svc.call_ok("1", "simulation", "get_camarafp_position") == \
        pytest.approx([5.0, -5.0, 5.0])
    m = srv.svc.call_ok("2", "simulation", "get_camarafp_transform")
    assert [row[3] for row in m[:3]] == pytest.approx([5.0, -5.0, 5.0])
    assert len(srv.svc.call_ok("3", "simulation", "get_camarafp_projection_matrix")) == 4
    assert srv.svc.call("4", "simulation", "set_camarafp_far_clip", [50.0]) == "4 SUCCESS 50.0"
    assert srv.svc.call("5", "simulation", "set_camarafp_far_clip", [-1]) == "5 SUCCESS"


# ------------------------------------------------- Waypoint avoidance

def avoidance_scene(avoid):
    s = scene([component("robot.pose", "Pose"),
               component("robot.wp", "Waypoint", properties={"ObstacleAvoidance": avoid})],
              environment={"tick_rate": RATE, "relative_time": True})
    s["objects"] = [{"name": "block", "shape": "box", "size": [1, 1, 1.8],
                     "translate": [2.5, 0, 0.9]}]
    return s


def drive_to(srv, mover, goal, seconds):
    """goto `goal`, stepping; returns (answer or None, the poses seen)."""
    mover.send(f"g robot.wp goto [{goal[0]}, {goal[1]}, 0]\n")
    for _ in range(1000):  # until the goto was read (the world holds still meanwhile)
        if srv.svc.call_ok("s", "robot.wp", "get_status") == "Transit":
            break
    else:
        pytest.fail("the goto never started")
    poses = []
    for _ in range(ticks(seconds) // 10):
        srv.sync.step(10)
        poses.append(srv.svc.call_ok("p", "robot.pose", "get_local_data"))
        try:
            return mover.readline(timeout=0.01), poses
        except TimeoutError:
            pass
    return None, poses


def test_waypoint_steers_round_a_box_and_arrives(start_server):
    srv = started(start_server, avoidance_scene(True))
    answer, poses = drive_to(srv, srv.client(), (5, 0), 30.0)
    assert answer == 'g SUCCESS "Arrived"', poses[-1]
    end = poses[-1]
    assert math.hypot(end["x"] - 5, end["y"]) <= 0.5 + 0.05
    # it went round the block (1 m wide, across y = -0.5 .. 0.5), not through
    assert max(abs(p["y"]) for p in poses) > 0.8
    for p in poses:
        if 2.0 - 0.6 < p["x"] < 3.0 + 0.6:
            assert abs(p["y"]) > 0.5, p
    # and the block stayed where it was (static)
    assert srv.svc.call_ok("o", "simulation", "get_scene_objects")["block"][1] == \
        pytest.approx([2.5, 0, 0.9])


def test_waypoint_without_avoidance_is_stopped_by_the_box(start_server):
    srv = started(start_server, avoidance_scene(False))
    answer, poses = drive_to(srv, srv.client(), (5, 0), 10.0)
    assert answer is None
    assert poses[-1]["x"] < 2.0 - 0.5 and abs(poses[-1]["y"]) < 0.2, poses[-1]
