"""How robots move and stop, over real sockets (issue 9 items 4 and 12).

The world runs in lockstep (the time-sync port's `@lockstep` extension), so
every figure is exact in ticks. A robot that is no longer driven (Waypoint
`stop`, Waypoint arrival, a MotionVW that was deactivated after a speed was
set) comes to rest within 0.2 s and less than 0.1 m (an ATRV rolling at
1 m/s brakes with its wheels' friction against the ground), and the
`empty` ground is an infinite plane: a robot can drive 30 m and more.
"""

import time

import pytest

from conftest import component, scene

RATE = 60


def ticks(seconds):
    return round(seconds * RATE)


@pytest.fixture(params=["dynamic", "kinematic"])
def world(start_server, request):
    """An ATRV `robot` with a Pose, a MotionVW `robot.motion` and a second
    ATRV `wp` 5 m to its left with a Pose and a Waypoint `wp.wp`; services
    everywhere, no streams, stepped by a lockstep client. The robots are
    dynamic or kinematic (morsim-server --kinematic, issue 13)."""
    s = scene([component("robot.pose", "Pose"), component("robot.motion", "MotionVW")],
              environment={"tick_rate": RATE, "relative_time": True})
    s["robots"].append({"name": "wp", "type": "ATRV", "pose": [0, 5, 0.1, 0, 0, 0],
                        "components": [component("wp.pose", "Pose"),
                                       component("wp.wp", "Waypoint")]})
    srv = start_server(s, sync=True, args=["--kinematic"] if request.param == "kinematic" else [])
    srv.sync = srv.lockstep()
    srv.svc = srv.client()
    return srv


def pose(world, robot):
    return world.svc.call_ok("p", f"{robot}.pose", "get_local_data")


def assert_stops(world, robot, what):
    """From the current tick nothing drives `robot`: 0.2 s later it is less
    than 0.1 m further on, and it does not move over the next second."""
    x0 = pose(world, robot)["x"]
    world.sync.step(ticks(0.2))
    x1 = pose(world, robot)["x"]
    assert abs(x1 - x0) < 0.1, f"{what}: slid {x1 - x0:.4f} m in 0.2 s"
    world.sync.step(ticks(1.0))
    x2 = pose(world, robot)["x"]
    assert abs(x2 - x1) < 1e-4, f"{what}: still moving after 0.2 s ({x2 - x1:.5f} m more)"


def test_waypoint_stop_stops_the_robot(world):
    assert world.svc.call_ok("1", "wp.wp", "setdest", [100, 5, 0, 0.5, 1.0]) is True
    world.sync.step(ticks(2.0))
    assert pose(world, "wp")["x"] > 1.5
    assert world.svc.call_ok("2", "wp.wp", "stop") == "Stop"
    assert_stops(world, "wp", "Waypoint stop")
    assert world.svc.call_ok("3", "wp.wp", "get_status") == "Stop"


def test_waypoint_arrival_stops_the_robot(world):
    mover = world.client()
    mover.send("g wp.wp goto [3, 5, 0, 0.5, 1.0]\n")
    deadline = time.monotonic() + 5
    while world.svc.call_ok("s", "wp.wp", "get_status") != "Transit":  # the goto was read
        assert time.monotonic() < deadline, "the goto never started"
        time.sleep(0.01)
    for _ in range(ticks(10.0)):
        world.sync.step(1)
        if world.svc.call_ok("s", "wp.wp", "get_status") == "Arrived":
            break
    else:
        pytest.fail(f"never arrived: {pose(world, 'wp')}")
    assert mover.readline() == 'g SUCCESS "Arrived"'
    assert_stops(world, "wp", "Waypoint arrival")


def test_released_motion_vw_brakes(world):
    """set_speed, then the actuator is deactivated: nothing commands the
    robot any more, and friction stops it."""
    assert world.svc.call_ok("1", "robot.motion", "set_speed", [1.0, 0.0]) is None
    world.sync.step(ticks(2.0))
    assert abs(pose(world, "robot")["x"] - 2.0) < 1e-3
    assert world.svc.call_ok("2", "simulation", "deactivate", ["robot.motion"]) is None
    assert_stops(world, "robot", "deactivated MotionVW")


def test_motion_vw_zero_speed_stops(world):
    assert world.svc.call_ok("1", "robot.motion", "set_speed", [1.0, 0.0]) is None
    world.sync.step(ticks(2.0))
    assert world.svc.call_ok("2", "robot.motion", "set_speed", [0.0, 0.0]) is None
    assert_stops(world, "robot", "set_speed [0, 0]")


def test_empty_ground_is_a_plane_30_m_straight(world):
    """MORSE's `empty` was a 40 x 40 m box: a robot fell off 20 m out."""
    rest_z = pose(world, "robot")["z"]
    assert world.svc.call_ok("1", "robot.motion", "set_speed", [2.0, 0.0]) is None
    world.sync.step(ticks(15.0))
    p = pose(world, "robot")
    assert abs(p["x"] - 30.0) < 0.01, p
    assert abs(p["z"] - rest_z) < 0.005, f"z went from {rest_z} to {p['z']}: off the ground"
    assert abs(p["pitch"]) < 0.01 and abs(p["roll"]) < 0.01, p
