"""The motion and force actuators over the real morsim-server (issue 11):
Teleport, MotionXYW, Destination, Orientation, ExternalForce, ForceTorque.

Each world runs in lockstep (the time-sync port's `@lockstep` extension),
so every figure is in simulated ticks, whatever the machine's load. A
stream command is read by the server between ticks: the tests send it,
then release single ticks until its effect shows, and measure from there.
"""

import json
import math
import time

from conftest import component, free_ports

RATE = 60
MAX_WAIT_TICKS = 120  # a command not in effect after this many ticks fails the test


def start(start_server, robots):
    s = {"morsim_scene": 1, "environment": {"tick_rate": RATE, "relative_time": True},
         "robots": robots}
    srv = start_server(s, args=["--fast"], sync=True)
    srv.sync = srv.lockstep()
    srv.svc = srv.client()
    return srv


def robot(name, comps, pose=None, properties=None):
    r = {"name": name, "type": "ATRV", "services": False, "components": comps}
    if pose is not None:
        r["pose"] = pose
    if properties:
        r["properties"] = properties
    return r


def pose(srv, name="robot.pose"):
    return srv.svc.call_ok("p", name, "get_local_data")


def settle():
    """Lets the server read what was just sent (no tick can run meanwhile)."""
    time.sleep(0.1)


def step_until(srv, cond, what):
    """Releases one tick at a time until cond() holds; the ticks it took."""
    for n in range(1, MAX_WAIT_TICKS + 1):
        srv.sync.step(1)
        if cond():
            return n
    raise AssertionError(f"{what}: not after {MAX_WAIT_TICKS} ticks")


# ---------------------------------------------------------------- Teleport

def test_teleport_translate_pins_the_robot_and_deactivate_frees_it(start_server):
    srv = start(start_server, [robot("robot", [component("robot.pose", "Pose"),
                                               component("robot.motion", "MotionVW"),
                                               component("robot.teleport", "Teleport")])])
    srv.sync.step(30)
    p0 = pose(srv)
    assert abs(p0["z"] - 0.10) < 0.005, p0
    # MotionVW tries to drive it; the Teleport wins on every tick
    assert srv.svc.call_ok("1", "robot.motion", "set_speed", [1.0, 0.5]) is None
    assert srv.svc.call_ok("2", "robot.teleport", "translate", [2.0, 1.0, 0.5]) is None
    srv.sync.step(1)
    target = (p0["x"] + 2.0, p0["y"] + 1.0, p0["z"] + 0.5)
    for ticks in (0, 60, 60):
        srv.sync.step(ticks) if ticks else None
        p = pose(srv)
        assert all(abs(p[k] - v) < 1e-9 for k, v in zip("xyz", target)), (p, target)
        assert abs(p["yaw"]) < 1e-9 and abs(p["pitch"]) < 1e-9 and abs(p["roll"]) < 1e-9, p
    # rotate adds to the target too
    assert srv.svc.call_ok("3", "robot.teleport", "rotate", [0.0, 0.0, 1.25]) is None
    srv.sync.step(1)
    assert abs(pose(srv)["yaw"] - 1.25) < 1e-9
    # deactivated, it lets go: the robot falls to the ground and drives off
    assert srv.svc.call_ok("4", "simulation", "deactivate", ["robot.teleport"]) is None
    srv.sync.step(2 * RATE)
    p = pose(srv)
    assert abs(p["z"] - 0.10) < 0.01, f"not back on the ground: {p}"
    moved = math.hypot(p["x"] - target[0], p["y"] - target[1])
    assert moved > 1.0, f"the MotionVW did not drive the freed robot: {moved:.3f} m"
    # activated again, it pins the robot back at its target on the next tick
    assert srv.svc.call_ok("5", "simulation", "activate", ["robot.teleport"]) is None
    srv.sync.step(1)
    p = pose(srv)
    assert all(abs(p[k] - v) < 1e-9 for k, v in zip("xyz", target)), (p, target)
    assert abs(p["yaw"] - 1.25) < 1e-9, p


def test_teleport_stream_pose(start_server):
    """MORSE's test harness (assertAlmostEqualPositionThenFix) publishes a
    whole pose on the Teleport's stream."""
    t = free_ports(1)[0]
    srv = start(start_server, [robot("robot", [component("robot.pose", "Pose"),
                                               component("robot.teleport", "Teleport", t)])])
    w = srv.stream("robot.teleport")
    goal = {"x": -4.0, "y": 7.5, "z": 3.0, "yaw": -2.0, "pitch": 0.25, "roll": -0.5}
    w.send(json.dumps(goal) + "\n")
    settle()
    step_until(srv, lambda: abs(pose(srv)["x"] + 4.0) < 1e-9, "the teleport's stream pose")
    srv.sync.step(30)
    p = pose(srv)
    for k, v in goal.items():
        assert abs(p[k] - v) < 1e-9, (k, p, goal)


# --------------------------------------------------------------- MotionXYW

def test_motion_xyw_x_one_for_one_second_moves_one_metre(start_server):
    m = free_ports(1)[0]
    srv = start(start_server, [robot("robot", [component("robot.pose", "Pose"),
                                               component("robot.motion", "MotionXYW", m)])])
    srv.sync.step(30)
    p0 = pose(srv)
    w = srv.stream("robot.motion")
    w.send('{"x": 1.0, "y": 0.0, "w": 0.0}\n')
    settle()
    step_until(srv, lambda: pose(srv)["x"] > p0["x"] + 1e-6, "MotionXYW x = 1")
    srv.sync.step(RATE - 1)  # one second since it started
    p = pose(srv)
    assert abs(p["x"] - p0["x"] - 1.0) < 0.02, (p0, p)
    assert abs(p["y"] - p0["y"]) < 0.01 and abs(p["yaw"]) < 0.01, p
    # sideways: y = -1 for one more second
    w.send('{"x": 0.0, "y": -1.0, "w": 0.0}\n')
    settle()
    p1 = pose(srv)
    step_until(srv, lambda: pose(srv)["y"] < p1["y"] - 1e-6, "MotionXYW y = -1")
    srv.sync.step(RATE - 1)
    p2 = pose(srv)
    assert abs(p2["y"] - p1["y"] + 1.0) < 0.03, (p1, p2)
    assert abs(p2["x"] - p1["x"]) < 0.05, (p1, p2)


# ------------------------------------------------------------- Destination

def test_destination_on_a_robot_turned_by_half_pi_reaches_its_goal(start_server):
    """MORSE applied the world direction as a local velocity: turned by
    pi/2 the robot went elsewhere. Here it goes straight to (5, 3)."""
    d = free_ports(1)[0]
    srv = start(start_server, [robot("robot", [component("robot.pose", "Pose"),
                                               component("robot.dest", "Destination", d)],
                                     pose=[0, 0, 0.1, 0, 0, math.pi / 2])])
    assert srv.svc.call_ok("s", "robot.dest", "get_status") == "Stop"
    w = srv.stream("robot.dest")
    w.send('{"x": 5.0, "y": 3.0, "z": 0.1}\n')
    settle()
    step_until(srv, lambda: srv.svc.call_ok("s", "robot.dest", "get_status") == "Transit",
               "Destination's goal")
    n = step_until(srv, lambda: srv.svc.call_ok("s", "robot.dest", "get_status") == "Stop",
                   "arrival")
    p = pose(srv)
    dist = math.hypot(p["x"] - 5.0, p["y"] - 3.0)
    assert dist <= 0.5 + 0.02, f"stopped at ({p['x']:.3f}, {p['y']:.3f}), {dist:.3f} m away"
    assert abs(p["x"] * 3.0 - p["y"] * 5.0) < 0.1, f"not on the straight line: {p}"
    assert abs(p["yaw"] - math.pi / 2) < 0.01, f"it turned: {p}"
    # sqrt(34) - 0.5 m at 5 m/s
    assert 55 <= n <= 75, f"arrived after {n} ticks"
    srv.sync.step(RATE)
    q = pose(srv)
    assert math.hypot(q["x"] - p["x"], q["y"] - p["y"]) < 0.1, (p, q)
    assert srv.svc.call_ok("s", "robot.dest", "get_status") == "Stop"


# ------------------------------------------------------------- Orientation

def test_orientation_finite_speed_and_the_short_way_round(start_server):
    a, b = free_ports(2)
    props = {"speed": 0.5}
    srv = start(start_server, [
        robot("robot", [component("robot.pose", "Pose"),
                        component("robot.orientation", "Orientation", a, properties=props)]),
        robot("other", [component("other.pose", "Pose"),
                        component("other.orientation", "Orientation", b, properties=props)],
              pose=[0, 5, 0.1, 0, 0, -3.0])])
    w1, w2 = srv.stream("robot.orientation"), srv.stream("other.orientation")
    w1.send('{"yaw": 3.0, "pitch": 0.0, "roll": 0.0}\n')
    w2.send('{"yaw": 2.0, "pitch": 0.0, "roll": 0.0}\n')
    settle()
    step_until(srv, lambda: pose(srv)["yaw"] > 1e-6, "the first Orientation's goal")
    srv.sync.step(RATE - 1)
    yaw = pose(srv)["yaw"]
    assert 0.49 <= yaw <= 0.53, f"yaw {yaw:.4f} after 1 s at 0.5 rad/s"
    # the other one (started the same tick or before) went from -3 through -pi
    oyaw = pose(srv, "other.pose")["yaw"]
    assert oyaw > 2.5, f"yaw {oyaw:.4f}: not the short way through -pi"
    srv.sync.step(2 * RATE)
    oyaw = pose(srv, "other.pose")["yaw"]
    assert abs(oyaw - 2.0) <= 0.03, f"yaw {oyaw:.4f} after 3 s, goal 2.0"
    srv.sync.step(3 * RATE)
    yaw = pose(srv)["yaw"]
    assert abs(yaw - 3.0) <= 0.03, f"yaw {yaw:.4f} after 6 s, goal 3.0"


# ------------------------------------------------------ ExternalForce, ForceTorque

def test_external_force_minus_30_n_lowers_a_20_kg_atrv_acceleration_by_1_5(start_server):
    """MORSE's external_force_testing, with NoGravity robots in the air
    instead of z-locked ones on a friction-free ground."""
    fr, f, wd = free_ports(3)
    fly = {"NoGravity": True}
    srv = start(start_server, [
        robot("ref", [component("ref.pose", "Pose"), component("ref.force", "ForceTorque", fr)],
              pose=[0, 0, 2, 0, 0, 0], properties=fly),
        robot("robot", [component("robot.pose", "Pose"),
                        component("robot.force", "ForceTorque", f),
                        component("robot.wind", "ExternalForce", wd)],
              pose=[0, 5, 2, 0, 0, 0], properties=fly)])
    wind = srv.stream("robot.wind")
    wind.send('{"force": [-30.0, 0.0, 0.0], "torque": [0.0, 0.0, 0.0]}\n')
    settle()
    step_until(srv, lambda: pose(srv)["x"] < -1e-9, "the wind")
    rf, rb = srv.stream("ref.force"), srv.stream("robot.force")
    rf.send('{"force": [100.0, 0.0, 0.0]}\n')
    rb.send('{"force": [100.0, 0.0, 0.0]}\n')
    settle()
    step_until(srv, lambda: pose(srv, "ref.pose")["x"] > 1e-9, "the pushes")
    srv.sync.step(3)

    def speeds():
        a0, b0 = pose(srv, "ref.pose")["x"], pose(srv)["x"]
        srv.sync.step(1)
        a1, b1 = pose(srv, "ref.pose")["x"], pose(srv)["x"]
        return (a1 - a0) * RATE, (b1 - b0) * RATE

    r0, v0 = speeds()
    srv.sync.step(RATE - 1)
    r1, v1 = speeds()
    a_ref, a = r1 - r0, v1 - v0
    assert 4.7 < a_ref < 5.0, f"reference acceleration {a_ref:.4f} m/s^2 (100 N on 20 kg)"
    # 1.5 m/s^2 less, within the ATRV's damping of the speed the wind took off
    assert abs((a_ref - a) - 1.5) < 0.05, f"{a:.4f} against {a_ref:.4f} m/s^2"


def test_force_torque_lifts_a_no_gravity_robot(start_server):
    f = free_ports(1)[0]
    srv = start(start_server, [robot("robot", [component("robot.pose", "Pose"),
                                               component("robot.force", "ForceTorque", f)],
                                     properties={"NoGravity": True})])
    srv.sync.step(30)
    z0 = pose(srv)["z"]
    assert abs(z0 - 0.10) < 0.005, z0
    w = srv.stream("robot.force")
    w.send('{"force": [0.0, 0.0, 20.0], "torque": [0.0, 0.0, 0.0]}\n')
    settle()
    step_until(srv, lambda: pose(srv)["z"] > z0 + 1e-9, "the lift")
    srv.sync.step(RATE - 1)
    p = pose(srv)
    # 20 N on 20 kg without gravity: 1 m/s^2, 0.5 m in 1 s (less the damping)
    assert abs(p["z"] - z0 - 0.5) < 0.03, f"rose {p['z'] - z0:.4f} m in 1 s"
    assert abs(p["x"]) < 1e-6 and abs(p["y"]) < 1e-6 and abs(p["roll"]) < 1e-6, p
