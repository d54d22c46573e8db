"""Data-stream sockets of the real morsim-server (issue 3).

Wire contract: MORSE reference §2 (one JSON document per line; publishers
send every due tick's message to each reader; readers of an actuator take
the newest complete line) and §8 items 2, 3, 5 and 10 (buffered framing,
merged commands, no partial lines for slow readers, deterministic ports).

Most tests drive simulated time exactly with the lockstep extension of the
time-sync port (net/sync.c), so that they measure simulated time, not the
machine's load.
"""

import json
import math
import os
import signal
import socket
import time

import pytest

from conftest import HOST, component, default_scene, free_block, free_ports, scene

DSM = "morse.middleware.socket_datastream.SocketDatastreamManager"
RATE = 60
POSE_KEYS = ["timestamp", "x", "y", "z", "yaw", "pitch", "roll"]


def lockstep_world(start_server, pose_frequency=None, args=()):
    """A fast world gated by a lockstep client: no tick runs unless released."""
    p, m = free_ports(2)
    srv = start_server(default_scene(p, m, pose_frequency=pose_frequency),
                       args=["--relative-time", "--fast", *args], sync=True)
    sync = srv.lockstep()
    svc = srv.client()
    return srv, sync, svc


def pose(svc):
    return svc.call_ok("pose", "robot.pose", "get_local_data")


def settle():
    """Lets the server read what was just sent, while no tick can run."""
    time.sleep(0.1)


def check_pose_line(raw):
    """One stream message: MORSE's json.dumps text, byte for byte."""
    line = raw.decode("ascii")
    assert line.endswith("\n") and line.count("\n") == 1, repr(line)
    doc = json.loads(line)
    assert json.dumps(doc) + "\n" == line, line
    assert list(doc) == POSE_KEYS, line
    assert all(type(doc[k]) is float for k in POSE_KEYS), line
    return doc


def read_lines(client, n, timeout=3.0):
    return [client.readline_bytes(timeout) for _ in range(n)]


# ------------------------------------------------------------------ format

def test_pose_stream_lines_are_python_json(start_server):
    srv = start_server(args=["--relative-time"])
    reader = srv.stream("robot.pose")
    docs = [check_pose_line(raw) for raw in read_lines(reader, 20)]
    ts = [d["timestamp"] for d in docs]
    assert all(b > a for a, b in zip(ts, ts[1:])), ts
    # realtime 60 Hz, relative time: timestamps are whole ticks
    assert all(abs(t * RATE - round(t * RATE)) < 1e-6 for t in ts), ts
    assert abs(docs[-1]["z"] - 0.1) < 0.02  # an ATRV rests at z = 0.10


def test_frequency_10_in_a_60_hz_world_publishes_every_sixth_tick(start_server):
    srv, sync, svc = lockstep_world(start_server, pose_frequency=10)
    reader = srv.stream("robot.pose")
    settle()
    t0 = sync.time
    tick, t1 = sync.step(600)
    assert abs(t1 - t0 - 10.0) < 1e-9
    data = reader.read_for(0.5)
    lines = data.split(b"\n")
    assert lines[-1] == b"", "a partial line"
    docs = [check_pose_line(l + b"\n") for l in lines[:-1]]
    # 10 simulated seconds at 10 Hz
    assert len(docs) == 100, len(docs)
    ts = [d["timestamp"] for d in docs]
    assert all(abs(b - a - 0.1) < 1e-9 for a, b in zip(ts, ts[1:])), ts
    assert t0 < ts[0] <= t0 + 0.1 + 1e-9 and t1 - 0.1 - 1e-9 < ts[-1] <= t1 + 1e-9


def test_every_reader_gets_every_message(start_server):
    srv, sync, svc = lockstep_world(start_server)
    readers = [srv.stream("robot.pose") for _ in range(4)]
    settle()
    t0 = sync.time
    got = [[] for _ in readers]
    for _ in range(12):  # steps each reader's own buffer can hold
        sync.step(10)
        for g, r in zip(got, readers):
            g += read_lines(r, 10)
    for r in readers:
        r.expect_silence(0.2)
    assert got[1:] == got[:1] * 3
    ts = [check_pose_line(l)["timestamp"] for l in got[0]]
    assert all(abs(t - (t0 + (i + 1) / RATE)) < 1e-9 for i, t in enumerate(ts)), ts


def test_publisher_ignores_what_readers_send(start_server):
    srv, sync, svc = lockstep_world(start_server)
    reader = srv.stream("robot.pose")
    reader.send(b'{"x": 100}\n' + b"garbage \xff\x00 without newline" * 1000)
    settle()
    sync.step(5)
    docs = [check_pose_line(l) for l in read_lines(reader, 5)]
    assert abs(docs[-1]["x"]) < 0.01
    assert svc.call("alive", "simulation", "list_robots") == 'alive SUCCESS ["robot"]'


# ---------------------------------------------------------------- commands

def test_motion_vw_command_moves_two_metres_in_two_seconds(start_server):
    srv, sync, svc = lockstep_world(start_server)
    writer = srv.stream("robot.motion")
    p0 = pose(svc)
    writer.send('{"v": 1.0, "w": 0.0}\n')
    settle()
    t0 = sync.time
    tick, t1 = sync.step(2 * RATE)
    assert abs(t1 - t0 - 2.0) < 1e-9
    p1 = pose(svc)
    assert abs(p1["timestamp"] - t1) < 1e-9
    assert abs(p1["x"] - p0["x"] - 2.0) < 0.1, (p0, p1)
    assert abs(p1["y"] - p0["y"]) < 0.05 and abs(p1["yaw"]) < 0.05, p1


def test_command_split_across_segments(start_server):
    srv, sync, svc = lockstep_world(start_server)
    writer = srv.stream("robot.motion")
    p0 = pose(svc)
    writer.send_slowly(b'{"v": 1.0, ', pause=0.005)
    settle()
    sync.step(RATE)  # half a line is not a command, and nothing crashes
    p1 = pose(svc)
    assert abs(p1["x"] - p0["x"]) < 0.01, p1
    writer.send_slowly(b'"w": 0.0}\n', pause=0.005)
    settle()
    sync.step(2 * RATE)
    p2 = pose(svc)
    assert abs(p2["x"] - p1["x"] - 2.0) < 0.1, (p1, p2)


def test_coalesced_command_lines_newest_wins(start_server):
    srv, sync, svc = lockstep_world(start_server)
    writer = srv.stream("robot.motion")
    p0 = pose(svc)
    writer.send('{"v": 3.0, "w": 1.0}\n{"v": -2.0, "w": 0.0}\n{"v": 1.0, "w": 0.0}\n')
    settle()
    sync.step(2 * RATE)
    p1 = pose(svc)
    assert abs(p1["x"] - p0["x"] - 2.0) < 0.1, (p0, p1)
    assert abs(p1["yaw"] - p0["yaw"]) < 0.05, (p0, p1)


def test_oversized_command_line_closes_that_writer_only(start_server):
    srv, sync, svc = lockstep_world(start_server)
    good = srv.stream("robot.motion")
    reader = srv.stream("robot.pose")
    good.send('{"v": 1.0, "w": 0.0}\n')
    settle()
    sync.step(10)
    p0 = pose(svc)
    bad = srv.stream("robot.motion")
    junk = b'{"v": -5.0, "pad": "' + b"x" * ((1 << 20) + 4096)
    try:
        bad.sock.settimeout(10)
        bad.sock.sendall(junk)
    except (ConnectionResetError, BrokenPipeError):
        pass
    assert bad.wait_eof(5), "the writer of an oversized line was not closed"
    srv.wait_log(r"robot\.motion: a stream line over \d+ bytes; closing that writer")
    reader.read_for(0.1)
    got = 0
    for _ in range(2 * RATE // 10):  # steps the reader's own buffer can hold
        sync.step(10)
        got += len(read_lines(reader, 10))
    p1 = pose(svc)
    assert abs(p1["x"] - p0["x"] - 2.0) < 0.1, (p0, p1)
    assert got == 2 * RATE  # publishing goes on
    # the other writer still commands the robot
    good.send('{"v": 0.0, "w": 0.0}\n')
    settle()
    sync.step(RATE)
    p2 = pose(svc)
    sync.step(RATE)
    p3 = pose(svc)
    assert abs(p3["x"] - p2["x"]) < 0.02, (p2, p3)


BAD_COMMANDS = [
    b'{"v": 5.0\n',                       # invalid JSON
    b'{"v": 5.0, "w": 0.0}}\n',           # trailing junk
    b"[5.0, 0.0]\n",                      # a JSON array
    b"5\n",                               # a number
    b'"v"\n',                             # a string
    b"null\n",
    b"{}\n",                              # nothing to take
    b'{"speed": 5.0, "turn": 1.0}\n',     # unknown keys
    b'{"v": "fast"}\n',                   # wrong types
    b'{"v": null, "w": [1]}\n',
    b'{"v": true, "w": {"a": 1}}\n',
    b'{"v": NaN}\n',
    b'{"v": "\xff\xfe"}\n',               # invalid UTF-8
    b"\x00\x01\x02\n",
    b'{"v":\x00 5.0, "w": 0.0}\n',         # NUL is not JSON whitespace
    b'\x01{"v": 5.0, "w": 0.0}\n',
    b"   \r\n",
]


def test_bad_command_lines_are_dropped_and_the_last_command_stays(start_server):
    srv, sync, svc = lockstep_world(start_server)
    writer = srv.stream("robot.motion")
    wrong = []
    for cmd in BAD_COMMANDS:
        writer.send('{"v": 1.0, "w": 0.0}\n')
        settle()
        sync.step(10)  # up to speed
        p0 = pose(svc)
        writer.send(cmd)
        settle()
        t0 = sync.time
        tick, t1 = sync.step(10)  # the simulation still runs
        p1 = pose(svc)
        dx, dyaw = p1["x"] - p0["x"], p1["yaw"] - p0["yaw"]
        if abs(t1 - t0 - 10 / RATE) > 1e-9 or abs(dx - 10 / RATE) > 0.02 or abs(dyaw) > 0.01:
            wrong.append((cmd, round(dx, 4), round(dyaw, 4)))
    assert wrong == [], f"commands that changed v=1, w=0 (sent, dx, dyaw): {wrong}"
    assert svc.call("alive", "simulation", "list_robots") == 'alive SUCCESS ["robot"]'
    srv.wait_log(r"robot\.motion: stream message dropped")


def test_partial_command_merges_into_the_previous_one(start_server):
    """`{"v": 2}` keeps the previous w (reference §8 item 3)."""
    srv, sync, svc = lockstep_world(start_server)
    writer = srv.stream("robot.motion")
    writer.send('{"v": 1.0, "w": 0.5}\n')
    settle()
    sync.step(30)
    p0 = pose(svc)
    writer.send('{"v": 2.0}\n')
    settle()
    sync.step(RATE)
    p1 = pose(svc)
    dist = math.hypot(p1["x"] - p0["x"], p1["y"] - p0["y"])
    assert abs(p1["yaw"] - p0["yaw"] - 0.5) < 0.05, (p0, p1)  # w stayed 0.5
    assert abs(dist - 8 * math.sin(0.25)) < 0.1, dist  # a chord of the 4 m radius arc
    writer.send('{"w": 0.0}\n')
    settle()
    sync.step(RATE)
    p2 = pose(svc)
    dist = math.hypot(p2["x"] - p1["x"], p2["y"] - p1["y"])
    assert abs(p2["yaw"] - p1["yaw"]) < 0.05, (p1, p2)
    assert abs(dist - 2.0) < 0.1, dist  # v stayed 2


def test_nan_in_a_command_is_refused_like_infinity_and_the_rest_taken(start_server):
    """`{"v": 1, "w": NaN}`: json.loads reads it (MORSE did), w is refused
    as a non-finite number exactly as Infinity is, and v is taken. A
    repeated key takes its last value, as in a Python dict."""
    srv, sync, svc = lockstep_world(start_server)
    writer = srv.stream("robot.motion")
    for bad in ("NaN", "Infinity"):
        writer.send('{"v": 0.0, "w": 0.0}\n')
        settle()
        sync.step(30)  # at rest
        p0 = pose(svc)
        writer.send('{"v": 1.0, "w": %s}\n' % bad)
        settle()
        sync.step(RATE)
        p1 = pose(svc)
        assert abs(p1["x"] - p0["x"] - 1.0) < 0.05, (bad, p0, p1)  # v = 1 taken
        assert abs(p1["yaw"] - p0["yaw"]) < 0.01, (bad, p0, p1)  # w stayed 0
        srv.wait_log(r"robot\.motion: stream message: 'w' must be")
    # {"v": 1.0, "v": "x"} is {"v": "x"}: refused, so v stays 0
    writer.send('{"v": 0.0, "w": 0.0}\n')
    settle()
    sync.step(30)
    p0 = pose(svc)
    writer.send('{"v": 1.0, "v": "x"}\n')
    settle()
    sync.step(RATE)
    p1 = pose(svc)
    assert abs(p1["x"] - p0["x"]) < 0.02, (p0, p1)


# ------------------------------------------------------------ slow readers


def test_reader_that_never_reads_does_not_hold_back_another(start_server):
    """A subscriber that never reads: another one still gets every message,
    and the slow one, when it finally reads, gets whole lines only, ending
    with the newest message (reference §8 item 5)."""
    srv, sync, svc = lockstep_world(start_server)
    slow = srv.stream("robot.pose", rcvbuf=4096)
    fast = srv.stream("robot.pose")
    settle()
    t0 = sync.time
    last = t0
    # More messages than the kernel can buffer for the slow reader (its
    # receive buffer is tiny; the server keeps a few records unsent in the
    # kernel, TCP_NOTSENT_LOWAT), so that the server has to drop some for
    # it. Each batch is small enough for the fast reader's own buffer.
    per, batches = 20, 60
    for b in range(batches):
        sync.step(per)
        for i in range(per):
            ts = json.loads(fast.readline_bytes(3))["timestamp"]
            assert abs(ts - last - 1 / RATE) < 1e-9, f"fast reader: {last} then {ts}"
            last = ts
    assert abs(last - sync.time) < 1e-9
    fast.expect_silence(0.1)
    # The slow reader drains: until it has the newest message, at most 10 s.
    data = b""
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline:
        data += slow.read_for(0.05)
        tail = data[data.rfind(b"\n", 0, len(data) - 1) + 1:]
        if data.endswith(b"\n") and abs(json.loads(tail)["timestamp"] - last) < 1e-9:
            break
    slow.expect_silence(0.1)
    assert data.endswith(b"\n"), data[-200:]
    lines = data.split(b"\n")[:-1]
    docs = [check_pose_line(l + b"\n") for l in lines]
    ts = [d["timestamp"] for d in docs]
    assert all(b > a for a, b in zip(ts, ts[1:]))
    assert abs(ts[0] - (t0 + 1 / RATE)) < 1e-9, "the slow reader missed the start"
    assert abs(ts[-1] - last) < 1e-9, "the slow reader did not end with the newest message"
    assert len(docs) < batches * per, "nothing was dropped: the test did not fill the buffers"


def test_reader_that_keeps_up_gets_every_message_after_a_stall(start_server):
    """Realtime 60 Hz: after the process is held up for 0.2 s, the loop
    catches up several ticks at once. A reader that keeps up (its socket is
    always writable) must still get one message per tick, as MORSE's
    publisher sent every due tick's message to every writable client."""
    srv = start_server(args=["--relative-time"])
    reader = srv.stream("robot.pose")
    reader.read_for(0.2)
    os.kill(srv.proc.pid, signal.SIGSTOP)
    try:
        time.sleep(0.2)
    finally:
        os.kill(srv.proc.pid, signal.SIGCONT)
    data = reader.read_for(0.4)
    ts = [check_pose_line(l + b"\n")["timestamp"] for l in data.split(b"\n")[:-1]]
    gaps = [(round(a * RATE), round(b * RATE)) for a, b in zip(ts, ts[1:])
            if abs(b - a - 1 / RATE) > 1e-9]
    assert gaps == [], f"ticks whose messages never came (previous tick, next tick): {gaps}"


# ------------------------------------------------------------------- ports

def test_port_hints_free_and_busy(start_server):
    """A free hint is used as is; a busy one moves to the next free port and
    says so; the discovery services agree with what accepts connections."""
    busy = free_block(2)
    free_hint = next(q for q in free_ports(3) if q not in (busy, busy + 1))
    blocker = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    try:
        blocker.bind((HOST, busy))
        blocker.listen(1)
        sc = default_scene(free_hint, busy)
        srv = start_server(sc, args=["--relative-time"])
        assert srv.stream_ports == {"robot.pose": free_hint, "robot.motion": busy + 1}
        srv.wait_log(rf"robot\.motion: port {busy} is busy, using {busy + 1}")
        svc = srv.client()
        assert svc.call_ok("1", "simulation", "get_stream_port", ["robot.pose"]) == free_hint
        assert svc.call_ok("2", "simulation", "get_stream_port", ["robot.motion"]) == busy + 1
        assert svc.call_ok("3", "simulation", "get_all_stream_ports") == srv.stream_ports
        assert sorted(svc.call_ok("4", "simulation", "list_streams")) == ["robot.motion", "robot.pose"]
        reader = srv.client(free_hint)
        check_pose_line(reader.readline_bytes())
        writer = srv.client(busy + 1)
        writer.send('{"v": 0.0, "w": 0.0}\n')
    finally:
        blocker.close()


def test_same_scene_gives_the_same_ports(start_server):
    """Components sharing one hint get consecutive ports in sorted-name
    order, whatever their order in the scene, on every run."""
    base = free_block(3)
    mhint = next(q for q in free_ports(4) if not base <= q <= base + 2)
    comps = [component("robot.zeta", "Pose", base), component("robot.alpha", "Pose", base),
             component("robot.mid", "Pose", base), component("robot.motion", "MotionVW", mhint)]
    want = {"robot.alpha": base, "robot.mid": base + 1, "robot.zeta": base + 2,
            "robot.motion": mhint}
    got = []
    for run in range(2):
        srv = start_server(scene(comps), args=["--relative-time"], name=f"run{run}")
        svc = srv.client()
        got.append(svc.call_ok("p", "simulation", "get_all_stream_ports"))
        assert srv.stream_ports == got[-1]
        ans, rc = srv.quit()
        assert (ans, rc) == ("quit_1 SUCCESS", 0)
    assert got[0] == got[1] == want


def test_details_lists_stream_interfaces_with_directions(start_server):
    p, m = free_ports(2)
    comps = [component("robot.pose", "Pose", p), component("robot.motion", "MotionVW", m),
             component("robot.quiet", "Pose", None, services=False),
             component("robot.svc_only", "Pose", None, services=True)]
    srv = start_server(scene(comps), args=["--relative-time"])
    svc = srv.client()
    d = svc.call_ok("d", "simulation", "details")
    assert d["environment"] == "empty"
    (robot,) = d["robots"]
    assert robot["name"] == "robot" and robot["type"] == "ATRV"
    assert "services" not in robot and "services_interfaces" not in robot
    comps = robot["components"]
    assert set(comps) == {"robot.pose", "robot.motion", "robot.quiet", "robot.svc_only"}
    assert comps["robot.pose"]["stream_interfaces"] == [[DSM, "OUT"]]
    assert comps["robot.motion"]["stream_interfaces"] == [[DSM, "IN"]]
    assert comps["robot.quiet"] == {"type": "Pose"}
    assert "stream_interfaces" not in comps["robot.svc_only"]
    assert "get_local_data" in comps["robot.svc_only"]["services"]
    assert {"set_speed", "stop"} <= set(comps["robot.motion"]["services"])
    assert "get_local_data" not in comps["robot.motion"]["services"]
    for name in ("robot.pose", "robot.motion", "robot.svc_only"):
        assert comps[name]["service_interfaces"] == \
            ["morse.middleware.socket_request_manager.SocketRequestManager"]
    assert sorted(svc.call_ok("l", "simulation", "list_streams")) == ["robot.motion", "robot.pose"]
    assert svc.call("q", "simulation", "get_stream_port", ["robot.quiet"]) == \
        'q FAILED "Stream unavailable for component robot.quiet"'


# ------------------------------------------------------------ odds and ends

def test_deactivated_sensor_stops_publishing(start_server):
    """reference §3.1: an inactive sensor skips its whole action()."""
    srv, sync, svc = lockstep_world(start_server)
    reader = srv.stream("robot.pose")
    settle()
    sync.step(2)
    assert len(read_lines(reader, 2)) == 2
    assert svc.call("d", "simulation", "deactivate", ["robot.pose"]) == "d SUCCESS"
    sync.step(5)
    reader.expect_silence(0.2)
    assert svc.call("a", "simulation", "activate", ["robot.pose"]) == "a SUCCESS"
    tick, t = sync.step(1)
    assert check_pose_line(reader.readline_bytes())["timestamp"] == t


def test_last_writer_wins_across_connections(start_server):
    srv, sync, svc = lockstep_world(start_server)
    w1, w2 = srv.stream("robot.motion"), srv.stream("robot.motion")
    p0 = pose(svc)
    w1.send('{"v": -1.0, "w": 0.0}\n')
    settle()
    w2.send('{"v": 1.0, "w": 0.0}\n')
    settle()
    sync.step(RATE)
    p1 = pose(svc)
    assert abs(p1["x"] - p0["x"] - 1.0) < 0.1, (p0, p1)


def test_timestamps_are_unix_time_by_default(start_server):
    """reference §3.4: without relative time the clock starts at time.time()."""
    srv = start_server()
    reader = srv.stream("robot.pose")
    doc = check_pose_line(reader.readline_bytes())
    svc = srv.client()
    t = svc.call_ok("n", "time", "now")
    assert abs(doc["timestamp"] - time.time()) < 30
    assert 0 <= t - doc["timestamp"] < 5


def test_reset_objects_puts_the_robot_back(start_server):
    srv, sync, svc = lockstep_world(start_server)
    writer = srv.stream("robot.motion")
    writer.send('{"v": 1.0, "w": 0.3}\n')
    settle()
    sync.step(RATE)
    assert pose(svc)["x"] > 0.5
    writer.send('{"v": 0.0, "w": 0.0}\n')
    settle()
    assert svc.call_ok("r", "simulation", "reset_objects") == "Objects restored to initial position"
    sync.step(1)
    p = pose(svc)
    assert abs(p["x"]) < 0.02 and abs(p["y"]) < 0.02 and abs(p["yaw"]) < 0.02, p
