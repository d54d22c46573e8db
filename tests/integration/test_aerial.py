"""The aerial and vehicle types over the real morsim-server (issue 12):
RMax, Quadrotor, QUAD2012, Submarine and Hummer driven by RotorcraftWaypoint,
RotorcraftVelocity, StabilizedQuadrotor, SteerForce, MotionVW, Teleport and
Destination, commands on the actuators' streams and service ports.

Each world runs in lockstep (the time-sync port's `@lockstep` extension),
so every figure is in simulated time, whatever the machine's load. A
stream command is read by the server between ticks: the tests send it,
let the server read it, then release ticks.
"""

import json
import math
import subprocess
import time

import pytest

from conftest import component, free_ports, server_path

RATE = 60


def ticks(seconds):
    return round(seconds * RATE)


def start(start_server, robots):
    s = {"morsim_scene": 1, "environment": {"tick_rate": RATE, "relative_time": True},
         "robots": robots}
    srv = start_server(s, args=["--fast"], sync=True)
    srv.sync = srv.lockstep()
    srv.svc = srv.client()
    return srv


def robot(name, rtype, comps, translate=None, properties=None):
    r = {"name": name, "type": rtype, "services": False, "components": comps}
    if translate is not None:
        r["translate"] = translate
    if properties:
        r["properties"] = properties
    return r


def pose(srv, name="robot.pose"):
    return srv.svc.call_ok("p", name, "get_local_data")


def settle():
    """Lets the server read what was just sent (no tick can run meanwhile)."""
    time.sleep(0.1)


def publish(srv, name, data):
    w = srv.stream(name)
    w.send(json.dumps(data) + "\n")
    settle()
    return w


# ------------------------------------------------ Quadrotor + RotorcraftWaypoint

def waypoint_world(start_server, port=None):
    return start(start_server, [robot("robot", "Quadrotor", [
        component("robot.pose", "Pose"),
        component("robot.motion", "RotorcraftWaypoint", port)], translate=[-1.24, 1.70, 1.81])])


def test_rotorcraft_waypoint_stream(start_server):
    """MORSE's rotorcraft_waypoint_testing: (10, 5, 10) at yaw 1 in 10 s."""
    srv = waypoint_world(start_server, free_ports(1)[0])
    p = pose(srv)
    assert abs(p["x"] + 1.24) < 0.05 and abs(p["y"] - 1.70) < 0.05 and abs(p["z"] - 1.81) < 0.05
    assert abs(p["yaw"]) < 0.05
    publish(srv, "robot.motion", {"x": 10.0, "y": 5.0, "z": 10.0, "tolerance": 0.5, "yaw": 1.0})
    srv.sync.step(ticks(10.0))
    p = pose(srv)
    assert abs(p["x"] - 10.0) < 0.5 and abs(p["y"] - 5.0) < 0.5 and abs(p["z"] - 10.0) < 0.5, p
    assert abs(p["yaw"] - 1.0) < 0.05, p
    assert srv.svc.call_ok("s", "robot.motion", "get_status") == "Arrived"


def test_rotorcraft_waypoint_goto(start_server):
    """goto is async: SUCCESS "Arrived" once within tolerance, within 10 s."""
    srv = waypoint_world(start_server)
    srv.svc.send('g robot.motion goto [10.0, 5.0, 10.0, 1.0, 0.5]\n')
    settle()
    assert srv.svc.call_ok("s", "robot.motion", "get_status") == "Transit"
    answer = None
    for _ in range(100):
        srv.sync.step(ticks(0.1))
        srv.svc.send("q robot.motion get_status\n")
        line = srv.svc.readline()
        if line.startswith("g "):
            answer = line
            srv.svc.readline()  # the get_status answer
            break
        assert line.startswith("q SUCCESS"), line
    assert answer == 'g SUCCESS "Arrived"', answer
    p = pose(srv)
    assert math.dist((p["x"], p["y"], p["z"]), (10, 5, 10)) < 0.5 + 0.01, p


def test_rotorcraft_waypoint_goto_preempted(start_server):
    """A second goto preempts the first (PREEMPTED), and is then flown."""
    srv = waypoint_world(start_server)
    srv.svc.send('g1 robot.motion goto [10.0, 5.0, 10.0, 1.0, 0.5]\n')
    settle()
    srv.sync.step(ticks(1.0))
    srv.svc.send('g2 robot.motion goto [0.0, 0.0, 3.0, 0.0, 0.3]\n')
    assert srv.svc.readline().startswith("g1 PREEMPTED"), "the first goto was not preempted"
    srv.sync.step(ticks(10.0))
    assert srv.svc.readline() == 'g2 SUCCESS "Arrived"'


def test_rotorcraft_waypoint_goto_cancelled_hovers(start_server):
    """A cancelled goto answers PREEMPTED and the robot holds where it was
    (MORSE kept flying to the goal)."""
    srv = waypoint_world(start_server)
    srv.svc.send('g robot.motion goto [10.0, 5.0, 10.0, 1.0, 0.5]\n')
    settle()
    srv.sync.step(ticks(0.5))
    srv.svc.send("g cancel\n")
    assert srv.svc.readline() == "g PREEMPTED"
    at = pose(srv)
    srv.sync.step(ticks(6.0))
    p = pose(srv)
    # it brakes and comes back to where it was when cancelled, far from the goal
    assert math.dist((p["x"], p["y"], p["z"]), (at["x"], at["y"], at["z"])) < 1.0, (at, p)
    assert math.dist((p["x"], p["y"], p["z"]), (10, 5, 10)) > 5.0, p
    srv.svc.expect_silence(0.2)


# ------------------------------------------------------ RMax: NoGravity as MORSE

def test_rmax_holds_altitude_with_motion_vw_and_falls_without(start_server):
    """MORSE's rmax_velocity: 1 m/s for 2 s at z = 10 ends at (2, 0, 10);
    an RMax with no actuator (rmax2) falls (MORSE's NoGravity compensated
    the weight only on ticks an actuator called apply_speed)."""
    m = free_ports(1)[0]
    srv = start(start_server, [
        robot("robot", "RMax", [component("robot.pose", "Pose"),
                                component("robot.motion", "MotionVW", m)], translate=[0, 0, 10]),
        robot("rmax2", "RMax", [component("rmax2.pose", "Pose")], translate=[0, 20, 10])])
    publish(srv, "robot.motion", {"v": 1.0, "w": 0.0})
    srv.sync.step(ticks(2.0))
    publish(srv, "robot.motion", {"v": 0.0, "w": 0.0})
    srv.sync.step(ticks(0.5))
    p = pose(srv)
    assert abs(p["x"] - 2.0) < 0.1 and abs(p["y"]) < 0.1 and abs(p["z"] - 10.0) < 0.1, p
    assert abs(p["pitch"]) < 0.01 and abs(p["roll"]) < 0.01
    fallen = pose(srv, "rmax2.pose")
    assert fallen["z"] < 0.5, fallen  # on the ground after 2.5 s


def test_rmax_teleport_holds_altitude(start_server):
    srv = start(start_server, [robot("robot", "RMax", [
        component("robot.pose", "Pose"), component("robot.tp", "Teleport")], translate=[0, 0, 30])])
    srv.sync.step(ticks(1.0))
    assert abs(pose(srv)["z"] - 30.0) < 1e-6
    srv.svc.call_ok("t", "robot.tp", "translate", [3.0, 4.0, 5.0])
    srv.sync.step(ticks(1.0))
    p = pose(srv)
    assert abs(p["x"] - 3.0) < 1e-6 and abs(p["y"] - 4.0) < 1e-6 and abs(p["z"] - 35.0) < 1e-6


# -------------------------------------------------- Quadrotor + RotorcraftVelocity

def test_rotorcraft_velocity_setvel(start_server):
    """setvel works (MORSE's always failed): the velocity is reached."""
    srv = start(start_server, [robot("robot", "Quadrotor", [
        component("robot.pose", "Pose"), component("robot.vel", "Velocity"),
        component("robot.motion", "RotorcraftVelocity")], translate=[0, 0, 5])])
    assert srv.svc.call_ok("v", "robot.motion", "setvel", [1.0, 0.0, 0.5, 0.0]) is True
    srv.sync.step(ticks(15.0))
    v = srv.svc.call_ok("v", "robot.vel", "get_local_data")["world_linear_velocity"]
    assert abs(v[0] - 1.0) < 0.1 and abs(v[1]) < 0.05 and abs(v[2] - 0.5) < 0.05, v
    # already there: false (a bare SUCCESS), nothing changed
    assert srv.svc.call_ok("v", "robot.motion", "setvel", [1.0, 0.0, 0.5, 0.0, 0.2]) is None


# ---------------------------------------------- QUAD2012 + StabilizedQuadrotor

def test_stabilized_quadrotor_set_cons_and_stop(start_server):
    srv = start(start_server, [robot("robot", "QUAD2012", [
        component("robot.pose", "Pose"), component("robot.motion", "StabilizedQuadrotor")])])
    srv.svc.call_ok("c", "robot.motion", "set_cons", [0.0, 0.0, 0.0, 10.0])
    srv.sync.step(ticks(3.0))
    p = pose(srv)
    assert abs(p["z"] - 10.0) < 0.2 and abs(p["x"]) < 0.2 and abs(p["y"]) < 0.2, p
    srv.svc.call_ok("c", "robot.motion", "set_cons", [0.0, 0.1, 0.0, 10.0])
    srv.sync.step(ticks(2.0))
    moving = pose(srv)
    assert abs(moving["x"] - 1.8) < 0.2, moving
    # stop works (MORSE's failed): it stays where it is, level, at 10 m
    assert srv.svc.call_ok("s", "robot.motion", "stop") is None
    srv.sync.step(ticks(0.2))
    a = pose(srv)
    srv.sync.step(ticks(1.0))
    b = pose(srv)
    assert abs(b["x"] - a["x"]) < 1e-3 and abs(b["y"] - a["y"]) < 1e-3, (a, b)
    assert abs(b["z"] - 10.0) < 0.05 and abs(b["pitch"]) < 1e-6, b


# --------------------------------------------------------- Hummer + SteerForce

def test_hummer_steer_force(start_server):
    """Negative force drives forward (MORSE's first leg: 8.5 +- 1 m), the
    brake stops it, a negative steer turns it right."""
    sf = free_ports(1)[0]
    srv = start(start_server, [robot("robot", "Hummer", [
        component("robot.pose", "Pose"), component("robot.steer_force", "SteerForce", sf)])])
    x0, y0 = pose(srv)["x"], pose(srv)["y"]
    w = publish(srv, "robot.steer_force", {"steer": 0.0, "force": -20.0, "brake": 0.0})
    srv.sync.step(ticks(3.0))
    w.send(json.dumps({"steer": 0.0, "force": 0.0, "brake": 10.0}) + "\n")
    settle()
    srv.sync.step(ticks(1.0))
    p = pose(srv)
    assert abs(p["x"] - x0 - 8.5) < 1.0 and abs(p["y"] - y0) < 0.01, p
    srv.sync.step(ticks(1.0))
    assert abs(pose(srv)["x"] - p["x"]) < 1e-3  # braked: at rest
    w.send(json.dumps({"steer": -1.0, "force": -10.0, "brake": 0.0}) + "\n")
    settle()
    srv.sync.step(ticks(10.0))
    q = pose(srv)
    turned = math.atan2(math.sin(q["yaw"] - p["yaw"]), math.cos(q["yaw"] - p["yaw"]))
    assert abs(turned + 2.46) < 0.2 and q["y"] < p["y"] - 5, (p, q)


def test_steer_force_on_an_atrv_is_a_clear_error_at_start(tmp_path):
    """MORSE failed on the first tick (the ATRV has no vehicle)."""
    binary = server_path()
    if not binary:
        pytest.skip("morsim-server not built")
    scene = {"morsim_scene": 1, "robots": [robot("robot", "ATRV", [
        component("robot.steer_force", "SteerForce")])]}
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(scene))
    port, = free_ports(1)
    r = subprocess.run([binary, "--bind", "127.0.0.1", "--port", str(port), "--scene", str(path)],
                       stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=30)
    assert r.returncode != 0
    assert "Hummer" in r.stderr and "ATRV" in r.stderr and "robot.steer_force" in r.stderr, r.stderr


# ----------------------------------------------------- Submarine + Destination

def test_submarine_stays_at_its_depth(start_server):
    """MORSE's submarine_testing's first legs (Destination at 2 m/s), 20 m
    up: the ground plane is at z = 0 everywhere in morsim's scenes."""
    d = free_ports(1)[0]
    srv = start(start_server, [robot("robot", "Submarine", [
        component("robot.pose", "Pose"),
        component("robot.destination", "Destination", d,
                  properties={"Speed": 2.0, "Tolerance": 0.3, "RemainAtDestination": True})],
        translate=[0.0, 200.0, 20.0])])
    publish(srv, "robot.destination", {"x": 10.0, "y": 200.0, "z": 20.0})
    srv.sync.step(ticks(3.0))
    p = pose(srv)
    assert abs(p["x"] - 6.0) < 0.1 and abs(p["y"] - 200.0) < 0.02 and abs(p["z"] - 20.0) < 0.1, p
    srv.sync.step(ticks(2.0))
    p = pose(srv)
    assert abs(p["x"] - 9.7) < 0.1 and abs(p["z"] - 20.0) < 0.1, p
    srv.sync.step(ticks(5.0))
    assert abs(pose(srv)["z"] - 20.0) < 0.1
