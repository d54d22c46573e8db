"""Waypoint over real sockets (issue 11's Waypoint tests; reference §4.2,
§1.5): goto to (5, 0) answers SUCCESS "Arrived" where it should, a second
goto preempts the first (PREEMPTED on the first's connection), cancel
stops it, stop holds a running goto that resume completes, get_status
follows. The world runs in lockstep, so times are exact in ticks.
"""

import math

import pytest

from conftest import component, scene

RATE = 60


def ticks(seconds):
    return round(seconds * RATE)


@pytest.fixture(params=["dynamic", "kinematic"])
def world(start_server, request):
    """The robot dynamic or kinematic (morsim-server --kinematic, issue 13)."""
    s = scene([component("robot.pose", "Pose"), component("robot.wp", "Waypoint")],
              environment={"tick_rate": RATE, "relative_time": True})
    srv = start_server(s, sync=True, args=["--kinematic"] if request.param == "kinematic" else [])
    srv.sync = srv.lockstep()
    srv.svc = srv.client()
    return srv


def status(world):
    return world.svc.call_ok("s", "robot.wp", "get_status")


def pose(world):
    return world.svc.call_ok("p", "robot.pose", "get_local_data")


def send_goto(world, client, rid, x, y, extra=""):
    """Sends a goto and waits (the world holding still) until it runs."""
    client.send(f"{rid} robot.wp goto [{x}, {y}, 0{extra}]\n")
    for _ in range(2000):
        if status(world) == "Transit":
            return
    pytest.fail("the goto never started")


def step_until_answer(world, client, seconds):
    """Steps 5 ticks at a time until `client` has an answer; (answer, ticks)."""
    n = 0
    while n < ticks(seconds):
        world.sync.step(5)
        n += 5
        try:
            return client.readline(timeout=0.01), n
        except TimeoutError:
            pass
    return None, n


def test_goto_arrives_with_success_arrived(world):
    c = world.client()
    assert status(world) == "Arrived"  # MORSE's move_status before any goal
    send_goto(world, c, "g1", 5, 0)
    answer, n = step_until_answer(world, c, 15.0)
    assert answer == 'g1 SUCCESS "Arrived"'
    # 4.5 m (5 m less the 0.5 m tolerance) at 1 m/s
    assert ticks(4.3) < n < ticks(5.0), n
    p = pose(world)
    assert math.hypot(p["x"] - 5, p["y"]) <= 0.5 + 0.05
    assert abs(p["y"]) < 0.05
    assert status(world) == "Arrived"


def test_second_goto_preempts_the_first(world):
    c1, c2 = world.client(), world.client()
    send_goto(world, c1, "a", 5, 0)
    world.sync.step(ticks(1.0))
    c2.send("b robot.wp goto [0, 3, 0]\n")
    assert c1.readline() == "a PREEMPTED"
    answer, _ = step_until_answer(world, c2, 20.0)
    assert answer == 'b SUCCESS "Arrived"'
    p = pose(world)
    assert math.hypot(p["x"], p["y"] - 3) <= 0.55
    c1.expect_silence(0.2)  # the preempted goto never answers again


def test_goto_with_tolerance_and_speed(world):
    c = world.client()
    send_goto(world, c, "g", 5, 0, ", 0.1, 2.0")
    answer, n = step_until_answer(world, c, 10.0)
    assert answer == 'g SUCCESS "Arrived"'
    assert n < ticks(3.0), n  # 4.9 m at 2 m/s
    p = pose(world)
    assert math.hypot(p["x"] - 5, p["y"]) <= 0.1 + 0.05


def test_cancel_stops_the_robot(world):
    c = world.client()
    send_goto(world, c, "g", 5, 0)
    world.sync.step(ticks(1.5))
    x0 = pose(world)["x"]
    assert 1.0 < x0 < 2.0
    c.send("g cancel\n")
    assert c.readline() == "g PREEMPTED"
    world.sync.step(ticks(2.0))
    x1 = pose(world)["x"]
    assert x1 - x0 < 0.2, (x0, x1)  # it stopped where it was, it did not go on to 5
    world.sync.step(ticks(1.0))
    assert abs(pose(world)["x"] - x1) < 1e-3
    c.expect_silence(0.2)


def test_stop_holds_and_resume_completes(world):
    c = world.client()
    send_goto(world, c, "g", 5, 0)
    world.sync.step(ticks(1.0))
    assert world.svc.call_ok("1", "robot.wp", "stop") == "Stop"
    assert status(world) == "Stop"
    x0 = pose(world)["x"]
    world.sync.step(ticks(2.0))
    assert abs(pose(world)["x"] - x0) < 0.1
    c.expect_silence(0.2)  # a stopped goto keeps running, unanswered
    assert world.svc.call_ok("2", "robot.wp", "resume") == "Transit"
    assert status(world) == "Transit"
    answer, _ = step_until_answer(world, c, 10.0)
    assert answer == 'g SUCCESS "Arrived"'
    assert status(world) == "Arrived"


def test_setdest_and_get_status(world):
    assert world.svc.call("1", "robot.wp", "setdest", [0.2, 0, 0]) == "1 SUCCESS"  # within tolerance
    assert world.svc.call_ok("2", "robot.wp", "setdest", [3, 0, 0]) is True
    assert status(world) == "Transit"
    world.sync.step(ticks(4.0))
    assert status(world) == "Arrived"
    assert pose(world)["x"] == pytest.approx(2.5, abs=0.1)
