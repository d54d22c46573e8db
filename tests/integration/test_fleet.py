"""Fleets over the real server (doc/fleet-streams.md, issue 13's "Streams for
fleets"): a morsim extension, off unless a scene declares one.

A fleet's sensor stream carries one line per tick with every member's
record, keyed by robot name, each exactly the line the member's own
component stream carries; its command stream takes lines keyed by robot
name and hands each record to the member's actuator as a line of its own
stream would be. Members need no stream of their own, so 10,000 robots are
observed and driven over two sockets.

The worlds run in lockstep (the time-sync port's `@lockstep` extension), so
every figure is in ticks, never in wall time.
"""

import json
import re
import time

from conftest import component, free_block, free_ports

RATE = 60


def home(i, n):
    side = max(1, int(n ** 0.5 + 0.999999))
    return 5.0 * (i // side), 3.0 * (i % side)


def fleet_scene(n, pose_ports=None, fleet=None):
    """n ATRVs r0 .. r<n-1> on a grid facing +x (column i // side 5 m apart
    in x, row i % side 3 m apart in y: home(i)), each with a Pose
    r<i>.pose (on its own stream when pose_ports gives a first port) and a
    MotionVW r<i>.motion (no stream), and one fleet."""
    robots = []
    for i in range(n):
        hx, hy = home(i, n)
        pose_port = None if pose_ports is None else pose_ports + i
        robots.append({"name": f"r{i}", "type": "ATRV", "pose": [hx, hy, 0.1, 0, 0, 0],
                       "components": [component(f"r{i}.pose", "Pose", pose_port, services=False),
                                      component(f"r{i}.motion", "MotionVW", services=False)]})
    return {"morsim_scene": 1,
            "environment": {"tick_rate": RATE, "relative_time": True},
            "robots": robots, "fleets": [fleet]}


def start_fleet(start_server, scene, timeout=10.0):
    srv = start_server(scene, sync=True, timeout=timeout)
    # Fleet streams are bound after the components': wait for their lines.
    want = sum(1 for f in scene["fleets"] for k in ("sensor", "actuator") if f.get(k))
    deadline = time.monotonic() + timeout
    while True:
        found = re.findall(r"fleet stream (\S+) \((IN|OUT), (\d+) robots\) on port (\d+)", srv.log())
        if len(found) >= want:
            break
        assert time.monotonic() < deadline, srv.log()[-3000:]
        time.sleep(0.02)
    srv.fleet_ports = {name: int(port) for name, _, _, port in found}
    srv.svc = srv.client(timeout=30)
    srv.sync = srv.lockstep(timeout=120)
    return srv


def records(line):
    doc = json.loads(line)
    assert set(doc) == {"timestamp", "robots"}, line[:200]
    return doc


def test_fifty_robots_one_reader_one_writer(start_server):
    base = free_block(50)
    sp, ap = free_ports(2)
    scene = fleet_scene(50, pose_ports=base,
                        fleet={"name": "swarm", "robots": "r*", "sensor": "pose",
                               "actuator": "motion", "sensor_port": sp, "actuator_port": ap})
    srv = start_fleet(start_server, scene)

    # Discovery: get_stream_port answers the fleet's stream names, MORSE's
    # listing is left as it was (the 50 Pose streams only).
    assert srv.svc.call_ok("1", "simulation", "get_stream_port", ["swarm.pose"]) == sp
    assert srv.svc.call_ok("2", "simulation", "get_stream_port", ["swarm.motion"]) == ap
    assert srv.svc.call_ok("3", "simulation", "list_fleets") == {
        "swarm": {"robots": 50, "sensor": "pose", "actuator": "motion",
                  "streams": {"swarm.pose": sp, "swarm.motion": ap}}}
    names = srv.svc.call_ok("4", "simulation", "fleet_robots", ["swarm"])
    assert names == sorted(f"r{i}" for i in range(50))
    streams = srv.svc.call_ok("5", "simulation", "list_streams")
    assert sorted(streams) == sorted(f"r{i}.pose" for i in range(50))

    reader = srv.client(sp)
    pose = {f"r{i}": srv.stream(f"r{i}.pose") for i in range(50)}
    writer = srv.client(ap)
    srv.svc.call_ok("6", "simulation", "list_robots")  # every connection is accepted by now

    # One tick: one line, 50 records in name order, each byte for byte the
    # line of that robot's own Pose stream.
    srv.sync.step(1)
    raw = reader.readline()
    doc = records(raw)
    assert list(doc["robots"]) == names
    assert doc["timestamp"] == srv.sync.time
    for name, c in pose.items():
        own = c.readline()
        while json.loads(own)["timestamp"] < doc["timestamp"]:
            own = c.readline()
        assert f'"{name}": {own}' in raw, (name, own)
        assert json.dumps(doc["robots"][name]) == own
    x0 = {n: r["x"] for n, r in doc["robots"].items()}
    assert abs(doc["robots"]["r7"]["y"] - 21.0) < 1e-3

    # One writer drives three of them by name; the others stay put.
    writer.send(json.dumps({"r3": {"v": 1.0, "w": 0.0}, "r17": {"v": 1.0, "w": 0.0},
                            "r42": {"v": -1.0, "w": 0.0}}) + "\n")
    srv.svc.call_ok("7", "simulation", "list_robots")  # the line has been read
    srv.sync.step(RATE)
    line = reader.readline()
    while records(line)["timestamp"] < srv.sync.time:
        line = reader.readline()
    doc = records(line)
    moved = {n: doc["robots"][n]["x"] - x0[n] for n in names}
    assert moved["r3"] > 0.5 and moved["r17"] > 0.5, moved
    assert moved["r42"] < -0.5, moved
    still = [n for n in names if n not in ("r3", "r17", "r42") and abs(moved[n]) > 1e-3]
    assert not still, {n: moved[n] for n in still}
    # The actuators took the records as their own streams' lines would be.
    assert "stream message dropped" not in srv.log()


def test_bad_lines_are_logged_and_skipped(start_server):
    sp, ap = free_ports(2)
    scene = fleet_scene(5, fleet={"name": "swarm", "robots": ["r0", "r1", "r2", "r3", "r4"],
                                  "sensor": "pose", "actuator": "motion",
                                  "sensor_port": sp, "actuator_port": ap})
    srv = start_fleet(start_server, scene)
    reader = srv.client(sp)
    writer = srv.client(ap)
    srv.svc.call_ok("1", "simulation", "list_robots")

    # An unknown name is skipped, the known one in the same line is taken.
    writer.send('{"nobody": {"v": 1}, "r1": {"v": 1.0, "w": 0.0}}\n')
    srv.wait_log(r"fleet swarm\.motion: 1 record\(s\) for robots not in the fleet skipped \(first: 'nobody'\)")
    # Not JSON, not an object, a record that is not an object: logged, skipped.
    writer.send("this is not json\n")
    srv.wait_log(r"fleet swarm\.motion: command line skipped: not a JSON object")
    writer.send('[1, 2]\n{"r2": 5}\n')
    srv.wait_log(r"fleet swarm\.motion: 1 record\(s\) that are not JSON objects skipped \(first: robot 'r2'\)")
    # A record its actuator refuses is refused as on its own stream.
    writer.send('{"r4": {"v": "fast"}}\n')
    srv.sync.step(1)
    srv.wait_log(r"r4\.motion: stream message")

    srv.sync.step(RATE)
    line = reader.readline()
    while records(line)["timestamp"] < srv.sync.time:
        line = reader.readline()
    x = {n: r["x"] - home(int(n[1:]), 5)[0] for n, r in records(line)["robots"].items()}
    assert x["r1"] > 0.5, x         # driven
    assert abs(x["r2"]) < 1e-3, x   # its record was refused
    assert abs(x["r4"]) < 1e-3, x

    # A line over the fleet's bound (1 MiB + 1 KiB per member) closes that
    # writer and nothing else.
    huge = '{"r0": {"v": 1, "pad": "' + "x" * (1 << 21)
    writer.send(huge)
    srv.wait_log(r"fleet swarm\.motion: a command line over \d+ bytes; closing that writer")
    assert writer.wait_eof(10)
    assert srv.alive()
    w2 = srv.client(ap)
    w2.send('{"r0": {"v": 1.0, "w": 0.0}}\n')
    srv.svc.call_ok("2", "simulation", "list_robots")
    srv.sync.step(RATE)
    line = reader.readline()
    while records(line)["timestamp"] < srv.sync.time:
        line = reader.readline()
    assert records(line)["robots"]["r0"]["x"] > 0.5
    assert srv.svc.call_ok("3", "simulation", "list_robots") == [f"r{i}" for i in range(5)]


def test_ten_thousand_robots_two_sockets(start_server):
    """10,000 robots with no stream of their own: observed and driven over
    the fleet's two sockets, ports from the range after the components'."""
    n = 10000
    sp, ap = free_ports(2)
    scene = fleet_scene(n, fleet={"name": "swarm", "robots": "r*", "sensor": "pose",
                                  "actuator": "motion", "sensor_port": sp, "actuator_port": ap})
    t = time.monotonic()
    srv = start_fleet(start_server, scene, timeout=180)
    print(f"10,000 robots in a fleet: started in {time.monotonic() - t:.1f} s")
    assert srv.svc.call_ok("1", "simulation", "list_streams") is None  # none of MORSE's
    reader = srv.client(sp, timeout=120)
    writer = srv.client(ap)
    srv.svc.call_ok("2", "simulation", "list_robots")

    srv.sync.step(1)
    doc = records(reader.readline())
    assert len(doc["robots"]) == n
    x0 = {k: r["x"] for k, r in doc["robots"].items()}
    assert abs(doc["robots"]["r9999"]["x"] - 495.0) < 1e-2
    assert abs(doc["robots"]["r9999"]["y"] - 297.0) < 1e-2

    # Every even robot forwards, every odd one stays: one line for all.
    writer.send(json.dumps({f"r{i}": {"v": 1.0, "w": 0.0} for i in range(0, n, 2)}) + "\n")
    srv.svc.call_ok("3", "simulation", "list_robots", timeout=60)
    srv.sync.step(30)
    line = reader.readline()
    while records(line)["timestamp"] < srv.sync.time:
        line = reader.readline()
    doc = records(line)
    assert len(doc["robots"]) == n
    fwd = [doc["robots"][f"r{i}"]["x"] - x0[f"r{i}"] for i in range(0, n, 2)]
    rest = [doc["robots"][f"r{i}"]["x"] - x0[f"r{i}"] for i in range(1, n, 2)]
    assert min(fwd) > 0.1, min(fwd)
    assert max(abs(d) for d in rest) < 1e-3
    assert "stream message dropped" not in srv.log()


def test_a_slow_reader_loses_old_lines_never_the_world(start_server):
    """A fleet reader that stops reading holds a bounded queue (latest
    wins, as on a component stream): the world keeps stepping and serving,
    and once the reader reads again it gets whole lines, ending with the
    newest one."""
    sp, ap = free_ports(2)
    scene = fleet_scene(200, fleet={"name": "swarm", "robots": "r*", "sensor": "pose",
                                    "sensor_port": sp})
    srv = start_fleet(start_server, scene)
    slow = srv.client(sp, rcvbuf=4096)
    srv.svc.call_ok("1", "simulation", "list_robots")
    for i in range(10):
        srv.sync.step(60)
        assert srv.svc.call_ok(f"s{i}", "simulation", "list_robots")[0] == "r0"
    data = slow.read_for(2.0)
    lines = data.split(b"\n")
    assert lines[-1] == b"", "a partial line"
    stamps = [records(l)["timestamp"] for l in lines[:-1]]
    assert all(len(records(l)["robots"]) == 200 for l in lines[:-1])
    print(f"slow reader: {len(stamps)} of 600 lines")
    assert len(stamps) < 600, len(stamps)  # old lines were dropped, not queued
    assert stamps == sorted(stamps)
    assert stamps[-1] == srv.sync.time  # the newest line came through


def test_free_running_world_streams_and_is_driven(start_server):
    """Without time sync (the stream lines then go out from the sender
    thread where there is one): the reader gets whole lines with every
    member, and a driven member moves while the others stay."""
    sp, ap = free_ports(2)
    scene = fleet_scene(20, fleet={"name": "swarm", "robots": "r*", "sensor": "pose",
                                   "actuator": "motion", "sensor_port": sp, "actuator_port": ap})
    srv = start_server(scene)
    srv.wait_log(r"fleet stream swarm\.pose \(OUT, 20 robots\) on port %d" % sp)
    srv.wait_log(r"fleet stream swarm\.motion \(IN, 20 robots\) on port %d" % ap)
    reader = srv.client(sp)
    writer = srv.client(ap)
    first = records(reader.readline())
    assert len(first["robots"]) == 20
    writer.send('{"r5": {"v": 1.0, "w": 0.0}}\n')
    deadline = time.monotonic() + 20
    last = first
    while last["robots"]["r5"]["x"] - first["robots"]["r5"]["x"] < 0.3:
        assert time.monotonic() < deadline, last["robots"]["r5"]
        last = records(reader.readline())
        assert len(last["robots"]) == 20
        assert last["timestamp"] > first["timestamp"]
    moved = {n: last["robots"][n]["x"] - first["robots"][n]["x"] for n in last["robots"]}
    assert all(abs(d) < 1e-3 for n, d in moved.items() if n != "r5"), moved
