"""The noise modifiers over the real server and real sockets (issue 12).

Pose noise with pos_std 0.05 has that standard deviation over 1,000
streamed readings; a noisy IMU and a noisy Velocity stream the same bytes
for the same seed and other bytes for another; OdometryNoise's scale
factor shows on a driven robot and its reset_noise service, called over
the service port, takes the accumulated error away.

Ticks are released through the lockstep extension of the time-sync port,
so every reading is on the stream; lines are keyed by their timestamp
(relative time: ticks / rate), since the world runs freely for a few ticks
before the lockstep client holds it.
"""

import json
import statistics

import pytest

from conftest import component, free_ports

RATE = 60


def world(start_server, components, seed, robot_pose=(0, 0, 0.1, 0, 0, 0)):
    s = {"morsim_scene": 1,
         "environment": {"tick_rate": RATE, "relative_time": True,
                         "properties": {"longitude": 43.6, "latitude": 1.4333,
                                        "altitude": 135.0}},
         "robots": [{"name": "robot", "type": "ATRV", "pose": list(robot_pose),
                     "services": False, "components": list(components)}]}
    srv = start_server(s, sync=True, args=["--seed", str(seed)])
    srv.sync = srv.lockstep()
    srv.svc = srv.client()
    return srv


def lines_by_time(data):
    out = {}
    for line in data.splitlines(keepends=True):
        out[json.loads(line)["timestamp"]] = line
    return out


def stream_ticks(srv, name, ticks, batch=50):
    """{timestamp: line} of `name` over `ticks` lockstep ticks."""
    stream = srv.stream(name)
    data = stream.read_for(0.3)
    done = 0
    while done < ticks:
        n = min(batch, ticks - done)
        srv.sync.step(n)
        for _ in range(n):
            data += stream.readline_bytes()
        done += n
    return lines_by_time(data)


def test_pose_pos_std_0_05_over_1000_readings(start_server):
    port, = free_ports(1)
    srv = world(start_server, [component("robot.pose", "Pose", port, modifiers=[
        {"name": "Noise", "properties": {"pos_std": 0.05, "rot_std": 0.0}}])], seed=2026)
    lines = stream_ticks(srv, "robot.pose", 1000)
    recs = [json.loads(v) for v in lines.values()][-1000:]
    assert len(recs) == 1000
    # the robot rests at (0, 0): what moves is the noise (the ATRV settles
    # by well under a millimetre)
    for key, centre in (("x", 0.0), ("y", 0.0)):
        vals = [r[key] for r in recs]
        sd = statistics.pstdev(vals)
        # the sample deviation's own deviation is 0.05 / sqrt(2000) = 0.0011
        assert sd == pytest.approx(0.05, abs=0.005), (key, sd)
        assert statistics.fmean(vals) == pytest.approx(centre, abs=0.006), key
    zs = [r["z"] for r in recs]
    assert statistics.pstdev(zs) == pytest.approx(0.05, abs=0.005)
    # rot_std 0: the angles are the clean ones
    assert statistics.pstdev([r["yaw"] for r in recs]) < 1e-4


NOISY = [
    component("robot.imu", "IMU", None,
              modifiers=[{"name": "IMUNoise", "properties": {"gyro_std": 0.1,
                                                              "accel_std": {"x": 0.2}}}]),
    component("robot.vel", "Velocity", None,
              modifiers=[{"name": "Noise", "properties": {"linear_std": 0.3}}]),
]


def noisy_lines(start_server, seed, ticks=40):
    ports = free_ports(2)
    comps = [dict(c, stream={"port": p}) for c, p in zip(NOISY, ports)]
    srv = world(start_server, comps, seed)
    imu, vel = srv.stream("robot.imu"), srv.stream("robot.vel")
    data_imu, data_vel = imu.read_for(0.3), vel.read_for(0.3)
    for _ in range(ticks):
        srv.sync.step()
        data_imu += imu.readline_bytes()
        data_vel += vel.readline_bytes()
    data_imu += imu.read_for(0.2)
    data_vel += vel.read_for(0.2)
    return lines_by_time(data_imu), lines_by_time(data_vel)


def test_imu_and_velocity_noise_repeat_by_seed(start_server):
    a_imu, a_vel = noisy_lines(start_server, 77)
    b_imu, b_vel = noisy_lines(start_server, 77)
    c_imu, c_vel = noisy_lines(start_server, 78)
    for a, b, c in ((a_imu, b_imu, c_imu), (a_vel, b_vel, c_vel)):
        ts = sorted(set(a) & set(b) & set(c))
        assert len(ts) >= 20, ts
        for t in ts:
            assert a[t] == b[t], (t, a[t], b[t])
            assert a[t] != c[t], (t, a[t])
    # the noise is there, of about the size asked for
    acc_x = [json.loads(a_imu[t])["linear_acceleration"][0] for t in sorted(a_imu)]
    acc_y = [json.loads(a_imu[t])["linear_acceleration"][1] for t in sorted(a_imu)]
    assert 0.1 < statistics.pstdev(acc_x) < 0.35, acc_x
    assert statistics.pstdev(acc_y) < 0.02, acc_y  # no y in the dictionary


def test_odometry_noise_and_reset_noise(start_server):
    srv = world(start_server, [
        component("robot.odo", "Odometry", None, modifiers=[
            {"name": "OdometryNoise", "properties": {"factor": 1.1}}]),
        component("robot.pose", "Pose", None),
        component("robot.motion", "MotionVW", None),
    ], seed=5)
    assert srv.svc.call_ok("1", "robot.motion", "set_speed", [1.0, 0.0]) is None
    srv.sync.step(120)
    odo = srv.svc.call_ok("2", "robot.odo", "get_local_data")
    pose = srv.svc.call_ok("3", "robot.pose", "get_local_data")
    assert pose["x"] > 1.5
    # every step 10 % long: the odometry has gone 1.1 times as far
    assert odo["x"] == pytest.approx(1.1 * pose["x"], rel=2e-3)
    assert odo["vx"] == pytest.approx(1.1, rel=0.03)
    # MORSE's service, registered by the modifier on its component
    details = srv.svc.call_ok("4", "simulation", "details")
    comp = details["robots"][0]["components"]["robot.odo"]
    assert "reset_noise" in comp["services"], comp
    assert srv.svc.call_ok("5", "robot.odo", "reset_noise") is None
    srv.sync.step(1)
    odo = srv.svc.call_ok("6", "robot.odo", "get_local_data")
    pose = srv.svc.call_ok("7", "robot.pose", "get_local_data")
    # the error is one reading's 10 % again, not two seconds' worth
    assert 0 < odo["x"] - pose["x"] < 0.1 * 2.0 / RATE, (odo["x"], pose["x"])
