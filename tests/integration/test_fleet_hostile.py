"""Hostile writers and readers of fleet streams (doc/fleet-streams.md)
against the real morsim-server: the bar of test_hostile.py ("nothing a
client sends can crash it or stall it") for the aggregate streams.

Each test runs its abuse while test_hostile.py's ``Watch`` client works
alongside: the world keeps real-time pace (simulated time >= 95 % of wall
time, 60 Hz), every `time now` of the service port is answered once, and
the server's RSS stays within a bound. Each test ends with `simulation
quit` (exit status 0; LeakSanitizer's report under ASan fails it).

The scene: three FakeRobots r0, r1, r2 at (0, 3 i) (no bodies: nothing
but the fleet moves them), each with a Pose (with
services) and a Teleport r<i>.tp (no stream of its own), in fleet "swarm"
("r*", sensor pose, actuator tp) on explicit free ports (never 4000, 6000
or 60000+), 127.0.0.1 only. A Teleport pins its robot where its command
says, so what a member took is read back exactly from its Pose
(get_local_data). Everything is bounded in count and time.
"""

import json
import re
import socket
import threading
import time

from conftest import HOST, Client, component, free_ports
from test_hostile import MIB, Watch, drain, finish, sender

MEMBERS = ("r0", "r1", "r2")
# The fleet's command line bound: 1 MiB plus 1 KiB per member.
LINE_BOUND = MIB + 1024 * len(MEMBERS)


def start_fleet(start_server):
    sp, ap = free_ports(2)
    scene = {"morsim_scene": 1, "environment": {"relative_time": True}, "robots": [
        {"name": r, "type": "FakeRobot", "pose": [0, 3.0 * i, 0.1, 0, 0, 0], "components": [
            component(f"{r}.pose", "Pose", services=True),
            component(f"{r}.tp", "Teleport", services=False)]}
        for i, r in enumerate(MEMBERS)],
        "fleets": [{"name": "swarm", "robots": "r*", "sensor": "pose", "actuator": "tp",
                    "sensor_port": sp, "actuator_port": ap}]}
    srv = start_server(scene)
    srv.wait_log(r"fleet stream swarm\.tp \(IN, 3 robots\) on port %d" % ap)
    srv.wait_log(r"fleet stream swarm\.pose \(OUT, 3 robots\) on port %d" % sp)
    srv.pose_port, srv.motion_port = sp, ap
    srv.svc = srv.client(timeout=5.0)
    return srv


def where(srv, robot):
    """(x, y) of robot, from its Pose's get_local_data (to 1e-6 m)."""
    d = srv.svc.call_ok("m", f"{robot}.pose", "get_local_data")
    return round(d["x"], 6), round(d["y"], 6)


HOME = {r: (0.0, 3.0 * i) for i, r in enumerate(MEMBERS)}


def command(srv, line):
    """Sends one command line on a connection of its own, then waits until
    the world has taken it (a marker record for r2 that it echoes)."""
    marker = round(time.monotonic() % 1000, 3)
    s = socket.create_connection((HOST, srv.motion_port), timeout=5)
    s.sendall(line + b'\n{"r2": {"x": %r, "y": 6}}\n' % marker)
    deadline = time.monotonic() + 5
    while where(srv, "r2") != (marker, 6.0):
        assert time.monotonic() < deadline, srv.log()[-2000:]
        time.sleep(0.02)
    s.close()


def test_100_mb_command_line_without_newline(start_server):
    """The writer is closed once its line passes the fleet's bound; the
    world, the service port and the other writers carry on."""
    srv = start_fleet(start_server)
    with Watch(srv) as w:
        s = socket.create_connection((HOST, srv.motion_port), timeout=5)
        got = {}
        reader = threading.Thread(target=lambda: got.update(r=drain(s, 15.0)), daemon=True)
        reader.start()
        sent = sender(s, b'{"r0": {"x": ' + b"1" * (100 * MIB), deadline=time.monotonic() + 15)
        reader.join(17)
        s.close()
    w.check()
    closed, data = got["r"]
    assert closed, "the server kept a writer whose line grew past the fleet's bound"
    assert data == b"", data[:200]
    assert sent < 100 * MIB, "all 100 MB were accepted"
    srv.wait_log(r"fleet swarm\.tp: a command line over %d bytes; closing that writer" % LINE_BOUND)
    # Nothing of the line was taken; another writer still drives the fleet.
    assert where(srv, "r0") == HOME["r0"]
    command(srv, b'{"r0": {"x": 0.25, "y": 0.5}}')
    assert where(srv, "r0") == (0.25, 0.5)
    finish(srv)


def test_100000_tiny_lines(start_server):
    """100,000 lines of a few bytes, good, empty and broken mixed, as fast
    as the socket takes them: every good one is taken in order (the last
    record per member wins), every broken one is skipped and counted in a
    log that stays bounded (at most 5 such warnings per simulated second,
    the next saying how many were not logged), the world keeps its pace."""
    srv = start_fleet(start_server)
    lines = []
    for i in range(100_000):
        k = i % 4
        if k == 0:
            lines.append(b'{"r0":{"x":%d}}' % (i % 1000))
        elif k == 1:
            lines.append(b"")
        elif k == 2:
            lines.append(b"x")
        else:
            lines.append(b'{"r1":{"y":%d}}' % (i % 1000))
    lines.append(b'{"r0":{"x":0.5},"r1":{"y":-0.5}}')
    data = b"\n".join(lines) + b"\n"
    with Watch(srv, min_seconds=4.0) as w:
        s = socket.create_connection((HOST, srv.motion_port), timeout=5)
        assert sender(s, data, chunk=4096, deadline=time.monotonic() + 30) == len(data)
        deadline = time.monotonic() + 30
        while where(srv, "r0") != (0.5, 0.0) or where(srv, "r1") != (0.0, -0.5):
            assert time.monotonic() < deadline, (where(srv, "r0"), where(srv, "r1"))
            time.sleep(0.05)
        s.close()
    w.check()
    # A simulated second later, one more broken line: logged, with the
    # count of those that were not.
    t0 = srv.svc.call_ok("t", "time", "now")
    deadline = time.monotonic() + 30
    while srv.svc.call_ok("t", "time", "now") < t0 + 1.1:
        assert time.monotonic() < deadline, srv.log()[-2000:]
        time.sleep(0.1)
    command(srv, b"x")
    log = srv.log()
    found = re.findall(r"fleet swarm\.tp: command line skipped: not a JSON object of robot names to "
                       r"records \(at byte 0 of 1\)(?: \((\d+) more like it since the last logged were "
                       r"not logged\))?", log)
    # Every broken line is accounted for, and the log stays bounded: the
    # flood took far fewer simulated seconds than 25,001 / 5.
    assert len(found) + sum(int(n or 0) for n in found) == 25_001, (len(found), log[-2000:])
    assert 1 < len(found) <= 5 * (int(srv.svc.call_ok("t", "time", "now")) + 2), len(found)
    assert len(found) < 1_000, len(found)
    assert where(srv, "r0") == (0.5, 0.0)
    finish(srv)


def test_deep_nesting(start_server):
    """Records nested 400,000 deep (800 KB, under the bound): the line
    scanner does not recurse, the actuator refuses the record (logged),
    nothing is taken from it, the world keeps its pace."""
    srv = start_fleet(start_server)
    depth = 400_000
    with Watch(srv) as w:
        # In a record (the actuator's reader refuses it), as a record
        # (not an object: skipped by the fleet), and as the whole line.
        command(srv, b'{"r0": {"x": ' + b"[" * depth + b"]" * depth + b"}}")
        command(srv, b'{"r0": ' + b"[" * depth + b"]" * depth + b"}")
        command(srv, b'{"r0": {"x": {"y": ' + b'{"a": ' * (depth // 6) + b"1" + b"}" * (depth // 6) + b"}}}")
        command(srv, b"{" * depth + b"}" * depth)
    w.check()
    assert where(srv, "r0") == HOME["r0"]
    srv.wait_log(r"r0\.tp: stream message")
    srv.wait_log(r"fleet swarm\.tp: 1 record\(s\) that are not JSON objects skipped "
                 r"\(first: robot 'r0'\)")
    srv.wait_log(r"fleet swarm\.tp: command line skipped")
    finish(srv)


def test_names_with_nul_and_invalid_utf8(start_server):
    """A raw NUL (a control byte) in a name breaks the line: skipped whole.
    Invalid UTF-8 and escaped NULs are names of no member: those records
    are skipped and logged, the rest of the line is taken."""
    srv = start_fleet(start_server)
    with Watch(srv) as w:
        command(srv, b'{"r0\x00": {"x": 5}, "r1": {"x": 5}}')
        assert where(srv, "r0") == HOME["r0"] and where(srv, "r1") == HOME["r1"]
        command(srv, b'{"\xff\xfe": {"x": 5}, "r0\\u0000": {"x": 5}, "\xc0\xafr0": {"x": 5}, '
                     b'"r1": {"x": 0.75}}')
        assert where(srv, "r0") == HOME["r0"] and where(srv, "r1") == (0.75, 3.0)
        # A name over 255 bytes, and invalid UTF-8 inside a record.
        command(srv, b'{"' + b"r" * 5000 + b'": {"x": 5}, "r0": {"x": "\xc3\x28"}}')
        assert where(srv, "r0") == HOME["r0"]
    w.check()
    srv.wait_log(r"fleet swarm\.tp: command line skipped: not a JSON object of robot names "
                 r"to records \(at byte 1 of 33\)")
    srv.wait_log(r"fleet swarm\.tp: 3 record\(s\) for robots not in the fleet skipped "
                 r"\(first: '\?\?'\)")
    srv.wait_log(r"r0\.tp: stream message")
    finish(srv)


def test_record_over_a_members_stream_bound(start_server):
    """A record larger than a member's own stream would take (1 MiB) is
    skipped, even in a line within the fleet's bound: every member would
    otherwise keep a command buffer of up to the fleet's line bound
    (1 KiB per member: 100,000 members, 99 MiB each)."""
    srv = start_fleet(start_server)
    pad = b"x" * (MIB + 100)
    with Watch(srv) as w:
        command(srv, b'{"r0": {"x": 1.5, "pad": "' + pad + b'"}, "r1": {"x": 0.5}}')
    w.check()
    assert where(srv, "r0") == HOME["r0"]
    assert where(srv, "r1") == (0.5, 3.0)
    srv.wait_log(r"fleet swarm\.tp: 1 record\(s\) over %d bytes skipped \(first: robot 'r0'\)" % MIB)
    finish(srv)


def test_sensor_reader_that_never_reads(start_server):
    """A reader of the aggregate sensor stream with a 4 KiB receive buffer
    that never reads, and a command writer that never reads either: the
    world keeps its pace, the service port answers, a reader that keeps up
    gets a line with every member on nearly every tick."""
    srv = start_fleet(start_server)
    lazy = Client(srv.pose_port, rcvbuf=4096)
    srv.clients.append(lazy)
    idle_writer = Client(srv.motion_port)
    srv.clients.append(idle_writer)
    good = Client(srv.pose_port)
    srv.clients.append(good)
    with Watch(srv, min_seconds=4.0) as w:
        data = good.read_for(4.0)
    w.check()
    docs = [json.loads(l) for l in data.split(b"\n")[:-1]]
    ts = [d["timestamp"] for d in docs]
    assert ts == sorted(ts) and len(set(ts)) == len(ts), "lines out of order or repeated"
    assert len(ts) >= 0.95 * (ts[-1] - ts[0]) * 60, (len(ts), ts[0], ts[-1])
    assert all(sorted(d["robots"]) == list(MEMBERS) for d in docs)
    # The lazy reader got whole lines only.
    lazy.sock.settimeout(1)
    for line in lazy.read_for(0.5).split(b"\n")[:-1]:
        assert sorted(json.loads(line)["robots"]) == list(MEMBERS)
    finish(srv)
