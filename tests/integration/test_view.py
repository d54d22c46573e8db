"""The live view over real sockets: a Foxglove WebSocket client (the
`websockets` package) against morsim-server --view (doc/view.md).

`websockets` comes from PyPI (tests/python/requirements-view.txt), into a
venv under /tmp on first use when the interpreter running the tests lacks
it; the tests skip when it cannot be installed.
"""

import asyncio
import fcntl
import json
import os
import re
import socket
import struct
import subprocess
import sys
import time

import pytest

from conftest import HOST, component, free_ports, scene

HERE = os.path.dirname(os.path.abspath(__file__))
REQ = os.path.join(os.path.dirname(HERE), "python", "requirements-view.txt")
SUBPROTOCOL = "foxglove.websocket.v1"


def _websockets():
    try:
        import websockets  # noqa: F401
        return websockets
    except ImportError:
        pass
    ver = "%d.%d.%d" % sys.version_info[:3]
    venv = "/tmp/morsim-test-view-%s" % ver
    exe = os.path.join(venv, "bin", "python")
    with open(venv + ".lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        ok = os.access(exe, os.X_OK) and subprocess.run(
            [exe, "-c", "import websockets"], capture_output=True, timeout=60).returncode == 0
        if not ok:
            r = subprocess.run([sys.executable, "-m", "venv", "--clear", venv], capture_output=True,
                               text=True, timeout=300)
            if r.returncode != 0:
                pytest.skip("cannot create a venv for websockets: %s" % r.stderr[-500:])
            r = subprocess.run([exe, "-m", "pip", "install", "-q", "--disable-pip-version-check",
                                "--retries", "1", "--timeout", "20", "-r", REQ],
                               capture_output=True, text=True, timeout=600)
            if r.returncode != 0:
                pytest.skip("cannot install websockets from PyPI: %s" % r.stderr[-800:])
    site = subprocess.run([exe, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                          capture_output=True, text=True, timeout=60).stdout.strip()
    sys.path.append(site)
    import websockets
    return websockets


class Viewer:
    """A blocking Foxglove WebSocket client with timeouts everywhere."""

    def __init__(self, port, timeout=5.0):
        self.ws_mod = _websockets()
        self.loop = asyncio.new_event_loop()
        self.timeout = timeout
        self.ws = self._run(self.ws_mod.connect("ws://%s:%d" % (HOST, port),
                                                subprotocols=[SUBPROTOCOL], max_size=None,
                                                ping_interval=None,
                                                open_timeout=timeout))
        self.info = self.recv_json("serverInfo")
        self.channels = {c["topic"]: c for c in self.recv_json("advertise")["channels"]}
        self.services = {s["name"]: s for s in self.recv_json("advertiseServices")["services"]}
        self.statuses = []
        self.next_sub = 1

    def _run(self, coro, timeout=None):
        return self.loop.run_until_complete(asyncio.wait_for(coro, timeout or self.timeout))

    def send(self, msg):
        self._run(self.ws.send(json.dumps(msg) if isinstance(msg, dict) else msg))

    def recv(self, timeout=None):
        return self._run(self.ws.recv(), timeout)

    def recv_json(self, op, timeout=None):
        deadline = time.monotonic() + (timeout or self.timeout)
        while True:
            m = self.recv(max(0.01, deadline - time.monotonic()))
            if isinstance(m, str):
                d = json.loads(m)
                if d.get("op") == op:
                    return d
                if d.get("op") == "status":
                    self.statuses.append(d)

    def subscribe(self, topic):
        sid = self.next_sub
        self.next_sub += 1
        self.send({"op": "subscribe",
                   "subscriptions": [{"id": sid, "channelId": self.channels[topic]["id"]}]})
        return sid

    def messages(self, sid, n, timeout=None):
        """The next n messageData payloads of subscription sid: (ns, bytes)."""
        out = []
        deadline = time.monotonic() + (timeout or self.timeout)
        while len(out) < n:
            m = self.recv(max(0.01, deadline - time.monotonic()))
            if isinstance(m, bytes) and m[0] == 1:
                sub, ns = struct.unpack("<IQ", m[1:13])
                if sub == sid:
                    out.append((ns, m[13:]))
            elif isinstance(m, str):
                d = json.loads(m)
                if d.get("op") == "status":
                    self.statuses.append(d)
        return out

    def status(self, timeout=None):
        if self.statuses:
            return self.statuses.pop(0)
        return self.recv_json("status", timeout)

    def call(self, name, params=None, call_id=1, timeout=None):
        sid = self.services[name]["id"]
        payload = b"" if params is None else json.dumps(params).encode()
        self.send(b"\x02" + struct.pack("<III", sid, call_id, 4) + b"json" + payload)
        deadline = time.monotonic() + (timeout or self.timeout)
        while True:
            m = self.recv(max(0.01, deadline - time.monotonic()))
            if isinstance(m, bytes) and m[0] == 3:
                service, cid, elen = struct.unpack("<III", m[1:13])
                if (service, cid) == (sid, call_id):
                    assert m[13:13 + elen] == b"json"
                    return json.loads(m[13 + elen:])

    def advertise(self, chan_id, topic, schema_name="MotionVW"):
        self.send({"op": "advertise", "channels": [
            {"id": chan_id, "topic": topic, "encoding": "json", "schemaName": schema_name}]})

    def publish(self, chan_id, record):
        self.send(b"\x01" + struct.pack("<I", chan_id) + json.dumps(record).encode())

    def close(self):
        try:
            self._run(self.ws.close(), 2)
        except Exception:
            pass
        self.loop.close()


@pytest.fixture(autouse=True)
def view_built(server_binary):
    """Skips when libmorsim was built without the view (MORSIM_VIEW off):
    the option is then refused before --help is reached."""
    r = subprocess.run([server_binary, "--view=0", "--help"], capture_output=True, text=True,
                       timeout=30)
    if r.returncode != 0 and "without libwebsockets" in r.stderr + r.stdout:
        pytest.skip("morsim-server was built without the live view (MORSIM_VIEW=OFF)")


def view_port(srv, timeout=5.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        m = re.search(r"live view \(Foxglove WebSocket\) on ws://[^:]+:(\d+)", srv.log())
        if m:
            return int(m.group(1))
        time.sleep(0.02)
    raise AssertionError("no live view line in the log:\n" + srv.log())


def view_scene():
    p, m, l = free_ports(3)
    s = scene([component("robot.pose", "Pose", p), component("robot.motion", "MotionVW", m),
               component("robot.sick", "Sick", l)],
              environment={"relative_time": True})
    s["objects"] = [{"name": "crate", "shape": "box", "size": [1, 1, 1],
                     "pose": [3, 0, 0.5, 0, 0, 0]}]
    return s


@pytest.fixture
def viewed(start_server):
    srv = start_server(view_scene(), args=["--view=0"])
    srv.view_port = view_port(srv)
    viewers = []

    def viewer(**kw):
        v = Viewer(srv.view_port, **kw)
        viewers.append(v)
        return v
    srv.viewer = viewer
    yield srv
    for v in viewers:
        v.close()


def test_server_info_channels_and_schemas(viewed):
    v = viewed.viewer()
    assert v.info["op"] == "serverInfo"
    assert {"clientPublish", "services"} <= set(v.info["capabilities"])
    assert v.info["supportedEncodings"] == ["json"]
    assert v.info["sessionId"] and v.info["sessionId"] == viewed.viewer().info["sessionId"]
    topics = set(v.channels)
    assert {"robot.pose", "robot.motion", "robot.sick", "robot.sick/scan", "/tf", "/scene",
            "/log"} <= topics
    pose = v.channels["robot.pose"]
    assert pose["encoding"] == "json" and pose["schemaName"] == "Pose"
    schema = json.loads(pose["schema"])
    assert schema["type"] == "object"
    assert list(schema["properties"]) == ["timestamp", "x", "y", "z", "yaw", "pitch", "roll"]
    assert schema["properties"]["x"]["type"] == "number"
    sick = json.loads(v.channels["robot.sick"]["schema"])
    assert sick["properties"]["range_list"]["type"] == "array"
    assert sick["properties"]["point_list"]["items"]["maxItems"] == 3
    assert v.channels["/tf"]["schemaName"] == "foxglove.FrameTransforms"
    assert v.channels["/scene"]["schemaName"] == "foxglove.SceneUpdate"
    assert v.channels["/log"]["schemaName"] == "foxglove.Log"
    assert v.channels["robot.sick/scan"]["schemaName"] == "foxglove.LaserScan"
    assert len({c["id"] for c in v.channels.values()}) == len(v.channels)
    names = set(v.services)
    assert {"simulation/list_robots", "time/now", "robot.pose/get_local_data",
            "robot.motion/set_speed", "robot.sick/get_properties"} <= names


def test_messages_are_the_stream_lines(viewed):
    reader = viewed.stream("robot.pose")
    v = viewed.viewer()
    sid = v.subscribe("robot.pose")
    got = v.messages(sid, 20)
    lines = set()
    deadline = time.monotonic() + 5
    want = {payload for _, payload in got}
    while not want <= lines and time.monotonic() < deadline:
        lines.add(reader.readline_bytes()[:-1])
    missing = want - lines
    # The stream reader started first: every view message is one of its lines.
    assert not missing, f"{len(missing)} view payloads were never stream lines: {sorted(missing)[:2]}"
    for ns, payload in got:
        rec = json.loads(payload)
        assert abs(ns * 1e-9 - rec["timestamp"]) < 1e-6
    stamps = [ns for ns, _ in got]
    assert stamps == sorted(stamps) and len(set(stamps)) == len(stamps)


def test_unsubscribe_stops_messages(viewed):
    v = viewed.viewer()
    sid = v.subscribe("robot.pose")
    v.messages(sid, 3)
    v.send({"op": "unsubscribe", "subscriptionIds": [sid]})
    time.sleep(0.3)
    # drain what was in flight, then nothing more for that subscription
    end = time.monotonic() + 0.5
    while time.monotonic() < end:
        try:
            v.recv(0.1)
        except asyncio.TimeoutError:
            pass
    with pytest.raises(asyncio.TimeoutError):
        v.messages(sid, 1, timeout=0.5)


def test_publish_into_motion_moves_the_robot(viewed):
    svc = viewed.client()
    x0 = svc.call_ok("p", "robot.pose", "get_local_data")["x"]
    v = viewed.viewer()
    v.advertise(7, "robot.motion")
    deadline = time.monotonic() + 10
    x = x0
    while time.monotonic() < deadline and x < x0 + 0.5:
        v.publish(7, {"v": 1.0, "w": 0.0})
        time.sleep(0.1)
        x = svc.call_ok("p", "robot.pose", "get_local_data")["x"]
    assert x > x0 + 0.5, f"the robot did not move: x {x0} -> {x}"
    # not an actuator, or not advertised: an error status, nothing moves
    v.advertise(8, "robot.pose")
    assert v.status()["level"] == 2
    v.publish(99, {"v": 5})
    assert "not advertised" in v.status()["message"]


def test_teleop_twist_drives_motion_vw(viewed):
    """Foxglove's Teleop panel publishes geometry_msgs Twists: on a MotionVW
    they are its v (linear.x) and w (angular.z)."""
    svc = viewed.client()
    p0 = svc.call_ok("p", "robot.pose", "get_local_data")
    v = viewed.viewer()
    v.advertise(3, "robot.motion", "geometry_msgs/msg/Twist")
    twist = {"linear": {"x": 0.0, "y": 0.0, "z": 0.0}, "angular": {"x": 0.0, "y": 0.0, "z": 1.0}}
    deadline = time.monotonic() + 10
    yaw = p0["yaw"]
    while time.monotonic() < deadline and abs(yaw - p0["yaw"]) < 0.3:
        v.publish(3, twist)
        time.sleep(0.1)
        p = svc.call_ok("p", "robot.pose", "get_local_data")
        yaw = p["yaw"]
    assert abs(yaw - p0["yaw"]) >= 0.3, f"the robot did not turn: {p0['yaw']} -> {yaw}"
    assert abs(p["x"] - p0["x"]) < 0.2, "a pure rotation moved the robot"


def test_services(viewed):
    v = viewed.viewer()
    assert v.call("simulation/list_robots") == {"status": "SUCCESS", "result": ["robot"]}
    assert v.call("simulation/list_robots", params=[]) == {"status": "SUCCESS", "result": ["robot"]}
    r = v.call("robot.pose/get_local_data", call_id=2)
    assert r["status"] == "SUCCESS" and set(r["result"]) >= {"x", "y", "z", "yaw"}
    r = v.call("robot.motion/set_speed", params=[0.5, 0.1], call_id=3)
    assert r["status"] == "SUCCESS"
    r = v.call("robot.motion/set_speed", params=["fast"], call_id=4)
    assert r["status"] == "FAILED" and isinstance(r["result"], str)
    r = v.call("time/now", call_id=5)
    assert r["status"] == "SUCCESS" and isinstance(r["result"], float)
    # an unknown service id: an error status, the connection stays
    v.send(b"\x02" + struct.pack("<III", 100000, 6, 4) + b"json")
    assert v.status()["level"] == 2
    assert v.call("simulation/list_robots", call_id=7)["status"] == "SUCCESS"


def test_frames_scene_scan_and_log(viewed):
    v = viewed.viewer()
    tf = v.subscribe("/tf")
    tfs = json.loads(v.messages(tf, 1)[0][1])["transforms"]
    by_child = {t["child_frame_id"]: t for t in tfs}
    assert by_child["robot"]["parent_frame_id"] == "world"
    assert by_child["robot.pose"]["parent_frame_id"] == "robot"
    assert abs(by_child["robot"]["translation"]["z"]) < 1.0
    assert set(by_child["robot"]["rotation"]) == {"x", "y", "z", "w"}
    sc = v.subscribe("/scene")
    ents = {e["id"]: e for e in json.loads(v.messages(sc, 1)[0][1])["entities"]}
    assert ents["robot"]["frame_id"] == "robot" and ents["robot"]["frame_locked"]
    assert len(ents["robot"]["cubes"]) == 1 and ents["robot"]["cubes"][0]["size"]["x"] > 0
    crate = ents["crate"]
    assert crate["frame_id"] == "world"
    assert crate["cubes"][0]["size"] == {"x": 1.0, "y": 1.0, "z": 1.0}
    assert crate["cubes"][0]["pose"]["position"]["x"] == 3.0
    # later updates carry what moves: the robot, not the static crate
    later = {e["id"] for e in json.loads(v.messages(sc, 1)[0][1])["entities"]}
    assert "robot" in later and "crate" not in later
    scan = v.subscribe("robot.sick/scan")
    s = json.loads(v.messages(scan, 1)[0][1])
    assert s["frame_id"] == "robot.sick" and len(s["ranges"]) == 181
    assert abs(s["start_angle"] + 1.5707963) < 1e-6 and abs(s["end_angle"] - 1.5707963) < 1e-6
    # the crate is 3 m ahead of the robot: the middle ray sees it
    assert 1.5 < s["ranges"][90] < 3.0
    log = v.subscribe("/log")
    time.sleep(0.1)
    w1, w2 = viewed.stream("robot.motion"), viewed.stream("robot.motion")
    deadline = time.monotonic() + 5
    msgs = []
    while time.monotonic() < deadline and not any("writers connected" in m["message"] for m in msgs):
        msgs += [json.loads(p) for _, p in v.messages(log, 1)]
    m = [m for m in msgs if "writers connected" in m["message"]][0]
    assert m["level"] == 2 and m["name"] == "morsim" and set(m["timestamp"]) == {"sec", "nsec"}
    w1.close()
    w2.close()


def _raw_viewer(port, rcvbuf=4096):
    """A viewer that completes the handshake, subscribes to everything and
    then never reads: its receive window stays tiny."""
    s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, rcvbuf)
    s.settimeout(5)
    s.connect((HOST, port))
    s.sendall(b"GET / HTTP/1.1\r\nHost: x\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
              b"Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n"
              b"Sec-WebSocket-Protocol: foxglove.websocket.v1\r\n\r\n")
    head = b""
    while b"\r\n\r\n" not in head:
        head += s.recv(1)
    assert head.startswith(b"HTTP/1.1 101"), head
    subs = [{"id": i, "channelId": i} for i in range(1, 30)]
    payload = json.dumps({"op": "subscribe", "subscriptions": subs}).encode()
    mask = b"\x01\x02\x03\x04"
    frame = bytes([0x81, 0x80 | 126]) + struct.pack(">H", len(payload)) + mask + \
        bytes(b ^ mask[i % 4] for i, b in enumerate(payload))
    s.sendall(frame)
    return s


def test_a_viewer_that_never_reads_does_not_slow_the_world(viewed):
    stalled = [_raw_viewer(viewed.view_port) for _ in range(3)]
    svc = viewed.client()
    t0 = svc.call_ok("t", "time", "now")
    wall0 = time.monotonic()
    time.sleep(3.0)
    t1 = svc.call_ok("t", "time", "now")
    wall = time.monotonic() - wall0
    stats = svc.call_ok("s", "time", "statistics")
    # Real time is asked: a gated or stalled world would be far behind.
    assert t1 - t0 > 0.5 * wall, f"{t1 - t0:.2f} simulated s in {wall:.2f} s"
    assert stats["real_time_factor"] > 0.5, stats
    # Another viewer is served meanwhile, with fresh data.
    v = viewed.viewer()
    sid = v.subscribe("robot.pose")
    ns, payload = v.messages(sid, 1)[0]
    assert abs(ns * 1e-9 - svc.call_ok("t", "time", "now")) < 1.0
    for s in stalled:
        s.close()


def test_garbage_gets_an_error_and_the_server_keeps_serving(viewed):
    v = viewed.viewer()
    v.send("this is not JSON")
    assert v.status()["message"] == "not valid JSON"
    v.send("[1, 2, 3]")
    assert v.status()["level"] == 2
    v.send({"op": "fly"})
    assert "unsupported op" in v.status()["message"]
    v.send({"op": "subscribe", "subscriptions": "all"})
    assert v.status()["level"] == 2
    v.send({"op": "subscribe", "subscriptions": [{"id": 1, "channelId": 99999}]})
    assert "no such channel" in v.status()["message"]
    v.send(b"\x7f\x00")
    assert "unknown binary opcode" in v.status()["message"]
    v.send(b"")
    assert v.status()["level"] == 2
    v.send(b"\x02\x01")
    assert "truncated" in v.status()["message"]
    assert v.call("simulation/list_robots")["status"] == "SUCCESS"
    # a frame over the limit closes that viewer (1009), nobody else
    big = viewed.viewer()
    closed = big.ws_mod.exceptions.ConnectionClosed
    with pytest.raises(closed) as e:
        big.send("x" * (2 << 20))
        for _ in range(100000):
            big.recv(5)
    rcvd = getattr(e.value, "rcvd", None)
    assert (rcvd.code if rcvd is not None else e.value.code) == 1009
    # bytes that are no HTTP at all
    raw = socket.create_connection((HOST, viewed.view_port), timeout=5)
    raw.sendall(os.urandom(4096) + b"\r\n\r\n")
    raw.settimeout(5)
    try:
        while raw.recv(65536):
            pass
    except (ConnectionResetError, socket.timeout):
        pass
    raw.close()
    # a plain HTTP request: an HTTP answer, not a hang
    h = socket.create_connection((HOST, viewed.view_port), timeout=5)
    h.sendall(b"GET /nothing HTTP/1.1\r\nHost: x\r\n\r\n")
    assert h.recv(64).startswith(b"HTTP/1.1 ")
    h.close()
    assert v.call("simulation/list_robots", call_id=2)["status"] == "SUCCESS"
    fresh = viewed.viewer()
    assert fresh.info["op"] == "serverInfo"
    assert viewed.client().call_ok("r", "simulation", "list_robots") == ["robot"]


def test_connection_limit(start_server):
    srv = start_server(view_scene(), args=["--view=0", "--max-connections=2"])
    port = view_port(srv)
    a, b = Viewer(port), Viewer(port)
    try:
        with pytest.raises(Exception):
            Viewer(port, timeout=3)
        a.close()
        deadline = time.monotonic() + 5
        c = None
        while c is None and time.monotonic() < deadline:
            try:
                c = Viewer(port, timeout=2)
            except Exception:
                time.sleep(0.1)
        assert c is not None, "no viewer accepted after one left"
        c.close()
    finally:
        b.close()


def test_a_busy_view_port_fails_the_start(viewed, server_binary, tmp_path):
    port = viewed.view_port
    r = subprocess.run([server_binary, "--port", "0", "--view", str(port)], capture_output=True,
                       text=True, timeout=30)
    assert r.returncode == 1 and "live view port" in r.stderr, r.stderr[-2000:]


def test_view_is_off_by_default(start_server):
    srv = start_server(view_scene())
    assert "live view" not in srv.log()


def test_morsim_run_view(tmp_path, server_binary):
    sys.path.insert(0, os.path.join(os.path.dirname(HERE), "python"))
    from morsim_testlib import MorsimRun
    # ctest sets MORSIM_LIBRARY; by hand, the library next to the server tested
    lib = os.environ.get("MORSIM_LIBRARY") or os.path.join(
        os.path.dirname(os.path.dirname(server_binary)), "lib", "libmorsim.so.0")
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(view_scene()))
    run = MorsimRun(str(path), ["--port", "0", "--view", "0"], env={"MORSIM_LIBRARY": lib})
    try:
        ports = run.started()
        assert ports["view"] > 0
        v = Viewer(ports["view"])
        assert "robot.pose" in v.channels and v.info["op"] == "serverInfo"
        sid = v.subscribe("robot.pose")
        assert "x" in json.loads(v.messages(sid, 1)[0][1])
        v.close()
    finally:
        run.kill()


def test_view_inputs_are_recorded_and_resimulate(start_server, tmp_path):
    """What a viewer sends (service calls, clientPublish into an actuator)
    is recorded like the service port's and the stream's inputs, so that the
    recording re-simulates byte for byte."""
    sys.path.insert(0, os.path.join(os.path.dirname(HERE), "python"))
    from mcap_testlib import ensure_mcap
    from morsim_testlib import sanitizer_preload
    mcap_path = ensure_mcap()
    from mcap.reader import make_reader

    path = str(tmp_path / "view.mcap")
    srv = start_server(view_scene(), args=["--view=0", "--record", path, "--seed", "3"])
    v = Viewer(view_port(srv))
    assert v.call("simulation/list_robots") == {"status": "SUCCESS", "result": ["robot"]}
    assert v.call("robot.motion/set_speed", params=[0.5, 0.1], call_id=2)["status"] == "SUCCESS"
    v.advertise(7, "robot.motion")
    svc = srv.client()
    x0 = svc.call_ok("p", "robot.pose", "get_local_data")["x"]
    deadline, x = time.monotonic() + 10, x0
    while time.monotonic() < deadline and x < x0 + 0.5:
        v.publish(7, {"v": 1.0, "w": 0.0})
        time.sleep(0.1)
        x = svc.call_ok("p", "robot.pose", "get_local_data")["x"]
    v.close()
    _, rc = srv.quit()
    assert rc == 0, srv.log()

    with open(path, "rb") as f:
        msgs = [(ch.topic, m.data) for _s, ch, m in make_reader(f).iter_messages()]
    reqs = [json.loads(d)["line"] for t, d in msgs if t == "/morsim/service/request"]
    answers = [json.loads(d)["line"] for t, d in msgs if t == "/morsim/service/answer"]
    assert any(r.startswith("v") and r.endswith(" simulation list_robots") for r in reqs), reqs
    assert any(r.startswith("v") and r.endswith("robot.motion set_speed [0.5, 0.1]") for r in reqs), reqs
    assert any(a.startswith("v") and a.endswith('SUCCESS ["robot"]') for a in answers), answers
    motion = [json.loads(d) for t, d in msgs if t == "/robot.motion"]
    assert motion and all(m == {"v": 1.0, "w": 0.0} for m in motion), motion[:3]

    env = dict(os.environ)
    repo = os.path.dirname(os.path.dirname(HERE))
    env["PYTHONPATH"] = os.pathsep.join(
        p for p in (os.path.join(repo, "bindings", "python"), mcap_path, env.get("PYTHONPATH", "")) if p)
    runtimes = sanitizer_preload(env.get("MORSIM_LIBRARY"))
    if runtimes:
        env["LD_PRELOAD"] = ":".join(runtimes)
        env["ASAN_OPTIONS"] = "detect_leaks=0:abort_on_error=1"
    r = subprocess.run([sys.executable, "-m", "morsim", "replay", "--resimulate", path],
                       capture_output=True, text=True, timeout=120, env=env)
    assert r.returncode == 0 and "byte-identical" in r.stdout, r.stdout + r.stderr
