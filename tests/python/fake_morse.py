"""A small fake MORSE server (threads, 127.0.0.1 only) for client tests that
must run without libmorsim.

It speaks MORSE's socket protocol for the scene the end-to-end tests use:
``robot`` (ATRV) with ``robot.pose`` (Pose, OUT) and ``robot.motion``
(MotionVW, IN, services set_speed/stop), and ``robot2`` with
``robot2.pose`` and ``robot2.waypoint`` (Waypoint, IN, services goto,
setdest, stop, resume, get_status). Kinematics are ideal (no physics): a
MotionVW command moves ``robot`` at v along its heading, the waypoint moves
``robot2`` straight to its goal. Time advances 1/60 s per tick, paced to
real time, or by the lockstep extension on the sync port. Every request
line received is recorded in ``requests``.
"""

import json
import math
import socket
import threading
import time

SOCKET_DS = "morse.middleware.socket_datastream.SocketDatastreamManager"
SOCKET_RM = "morse.middleware.socket_request_manager.SocketRequestManager"


def _listen(port=0):
    s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    s.bind(("127.0.0.1", port))
    s.listen(16)
    return s


class _Lines:
    def __init__(self, sock):
        self.sock = sock
        self.buf = b""

    def __iter__(self):
        while True:
            while b"\n" not in self.buf:
                try:
                    data = self.sock.recv(4096)
                except OSError:
                    return
                if not data:
                    return
                self.buf += data
            line, self.buf = self.buf.split(b"\n", 1)
            yield line.decode()


class FakeMorse:
    DT = 1.0 / 60

    def __init__(self, split_stream_lines=True):
        self.requests = []
        self.stream_input = {"robot.motion": [], "robot2.waypoint": []}
        self.split = split_stream_lines
        self.lock = threading.RLock()
        self.tick = 0
        self.t = 0.0
        self.epoch = 1.7e9
        self.robot = {"x": 0.0, "y": 0.0, "z": 0.1, "yaw": 0.0, "pitch": 0.0, "roll": 0.0}
        self.robot2 = {"x": -5.0, "y": 0.0, "z": 0.1, "yaw": 0.0, "pitch": 0.0, "roll": 0.0}
        self.vw = {"v": 0.0, "w": 0.0}
        self.goal = None  # (x, y, tolerance, speed)
        self.wp_status = "Arrived"
        self.wp_saved_speed = None
        self.goto_req = None  # (conn, id)
        self.sleeps = []  # (alarm, conn, id)
        self.stopped = threading.Event()
        self.lockstep = False
        self.servers = {}
        self.clients = []
        self.pose_clients = {"robot.pose": [], "robot2.pose": []}
        self.service = _listen()
        self.port = self.service.getsockname()[1]
        for fqn in ("robot.pose", "robot.motion", "robot2.pose", "robot2.waypoint"):
            self.servers[fqn] = _listen()
        self.sync = _listen()
        self.sync_port = self.sync.getsockname()[1]
        self.threads = []

    def stream_port(self, fqn):
        return self.servers[fqn].getsockname()[1]

    # ------------------------------------------------------------ running
    def start(self):
        self._spawn(self._accept, self.service, self._serve_client)
        for fqn, srv in self.servers.items():
            if fqn.endswith(".pose"):
                self._spawn(self._accept, srv, lambda c, f=fqn: self._add_pose_client(f, c))
            else:
                self._spawn(self._accept, srv, lambda c, f=fqn: self._read_stream(f, c))
        self._spawn(self._accept, self.sync, self._serve_sync)
        self._spawn(self._clock)
        return self

    def _spawn(self, fn, *args):
        t = threading.Thread(target=fn, args=args, daemon=True)
        t.start()
        self.threads.append(t)

    def _accept(self, srv, handler):
        while not self.stopped.is_set():
            try:
                c, _ = srv.accept()
            except OSError:
                return
            self.clients.append(c)
            self._spawn(handler, c)

    def stop(self):
        self.stopped.set()
        for s in [self.service, self.sync] + list(self.servers.values()) + self.clients:
            try:
                s.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass
            s.close()

    def _clock(self):
        next_t = time.monotonic()
        while not self.stopped.is_set():
            next_t += self.DT
            time.sleep(max(0.0, next_t - time.monotonic()))
            if not self.lockstep:
                self.run_ticks(1)

    # ------------------------------------------------------------ physics
    def run_ticks(self, n):
        for _ in range(n):
            with self.lock:
                self.tick += 1
                self.t = self.tick * self.DT
                r = self.robot
                r["yaw"] += self.vw["w"] * self.DT
                r["x"] += self.vw["v"] * math.cos(r["yaw"]) * self.DT
                r["y"] += self.vw["v"] * math.sin(r["yaw"]) * self.DT
                self._waypoint()
                for alarm, conn, rid in list(self.sleeps):
                    if self.t >= alarm - self.DT / 2:
                        self.sleeps.remove((alarm, conn, rid))
                        self._answer(conn, rid, "SUCCESS")
                for fqn, pose in (("robot.pose", self.robot), ("robot2.pose", self.robot2)):
                    rec = dict(timestamp=self.t + self.epoch, **pose)
                    self._publish(fqn, rec)

    def _waypoint(self):
        if self.goal is None:
            return
        gx, gy, tol, speed = self.goal
        r = self.robot2
        d = math.hypot(gx - r["x"], gy - r["y"])
        if d - tol <= 0:
            self.wp_status = "Arrived"
            self.goal = None
            if self.goto_req:
                conn, rid = self.goto_req
                self.goto_req = None
                self._answer(conn, rid, "SUCCESS", "Arrived")
            return
        if speed == 0:
            return
        self.wp_status = "Transit"
        step = min(speed * self.DT, d)
        r["yaw"] = math.atan2(gy - r["y"], gx - r["x"])
        r["x"] += step * math.cos(r["yaw"])
        r["y"] += step * math.sin(r["yaw"])

    def _publish(self, fqn, rec):
        data = (json.dumps(rec) + "\n").encode()
        for c in list(self.pose_clients[fqn]):
            try:
                if self.split:  # one line in two TCP segments
                    c.sendall(data[:7])
                    c.sendall(data[7:])
                else:
                    c.sendall(data)
            except OSError:
                self.pose_clients[fqn].remove(c)

    def _add_pose_client(self, fqn, c):
        with self.lock:
            self.pose_clients[fqn].append(c)

    def _read_stream(self, fqn, c):
        for line in _Lines(c):
            if not line.strip():
                continue
            rec = json.loads(line)
            with self.lock:
                self.stream_input[fqn].append(rec)
                if fqn == "robot.motion":
                    self.vw.update({k: float(rec[k]) for k in ("v", "w") if k in rec})
                else:
                    self.goal = (float(rec["x"]), float(rec["y"]),
                                 float(rec.get("tolerance", 0.5)), float(rec.get("speed", 1.0)))
                    self.wp_status = "Transit"

    # ------------------------------------------------------------ services
    def _answer(self, conn, rid, status, result=None):
        line = "%s %s" % (rid, status)
        if result:
            line += " " + json.dumps(result)
        try:
            conn.sendall((line + "\n").encode())
        except OSError:
            pass

    def details(self):
        out = {"type": "Pose", "stream_interfaces": [[SOCKET_DS, "OUT"]]}
        return {"environment": "empty", "robots": [
            {"name": "robot", "type": "ATRV", "components": {
                "robot.pose": out,
                "robot.motion": {"type": "MotionVW", "services": ["set_speed", "stop"],
                                 "service_interfaces": [SOCKET_RM],
                                 "stream_interfaces": [[SOCKET_DS, "IN"]]}}},
            {"name": "robot2", "type": "ATRV", "components": {
                "robot2.pose": out,
                "robot2.waypoint": {"type": "Waypoint",
                                    "services": ["get_status", "goto", "resume", "setdest",
                                                 "stop"],
                                    "service_interfaces": [SOCKET_RM],
                                    "stream_interfaces": [[SOCKET_DS, "IN"]]}}}]}

    def _serve_client(self, conn):
        for line in _Lines(conn):
            self.requests.append(line)
            parts = line.strip().split(None, 1)
            if len(parts) < 2:
                self._answer(conn, line.strip(), "FAILED", "Malformed request! ")
                continue
            rid, rest = parts
            if rest.strip() == "cancel":
                with self.lock:
                    if self.goto_req and self.goto_req[1] == rid:
                        c, _ = self.goto_req
                        self.goto_req = None
                        self.goal = None
                        self.wp_status = "Arrived"
                        self._answer(c, rid, "PREEMPTED")
                continue
            comp, svc, *params = rest.split(None, 2)
            args = json.loads(params[0]) if params and params[0].strip() else []
            with self.lock:
                if not self._dispatch(conn, rid, comp, svc, args):
                    return

    def _dispatch(self, conn, rid, comp, svc, args):
        a = self._answer
        if comp == "simulation" and svc == "details":
            a(conn, rid, "SUCCESS", self.details())
        elif comp == "simulation" and svc == "get_stream_port":
            if args and args[0] in self.servers:
                a(conn, rid, "SUCCESS", self.stream_port(args[0]))
            else:
                a(conn, rid, "FAILED", "Stream unavailable for component %s" % (args or [""])[0])
        elif comp == "simulation" and svc == "list_streams":
            a(conn, rid, "SUCCESS", sorted(self.servers))
        elif comp == "simulation" and svc == "quit":
            a(conn, rid, "SUCCESS")
            self.stop()
            return False
        elif comp == "time" and svc == "now":
            a(conn, rid, "SUCCESS", self.t + self.epoch)
        elif comp == "time" and svc == "sleep":
            if self.sleeps:
                a(conn, rid, "FAILED", "A service (sleep) is already running. I do not know "
                                       "what to do.")
            else:
                self.sleeps.append((self.t + float(args[0]), conn, rid))
        elif comp == "robot2.waypoint" and svc == "get_status":
            a(conn, rid, "SUCCESS", self.wp_status)
        elif comp == "robot2.waypoint" and svc == "goto":
            if len(args) < 3:
                a(conn, rid, "FAILED", "Socket service manager: wrong # of parameters for "
                                       "service goto. goto() takes from 4 to 6 arguments")
                return True
            if self.goto_req:
                c, old = self.goto_req
                self._answer(c, old, "PREEMPTED")
            x, y, z = args[:3]
            tol = args[3] if len(args) > 3 else 0.5
            speed = args[4] if len(args) > 4 else 1.0
            self.goal = (float(x), float(y), float(tol), float(speed))
            self.wp_status = "Transit"
            self.goto_req = (conn, rid)
        elif comp == "robot2.waypoint" and svc == "stop":
            self.wp_status = "Stop"
            a(conn, rid, "SUCCESS", "Stop")
        elif comp == "robot.motion" and svc == "set_speed":
            self.vw = {"v": float(args[0]), "w": float(args[1])}
            a(conn, rid, "SUCCESS")
        else:
            a(conn, rid, "FAILED", "The request %s has not been registered in Socket service "
                                   "manager" % svc)
        return True

    # ------------------------------------------------------------ lockstep
    def _serve_sync(self, conn):
        for line in _Lines(conn):
            line = line.strip()
            if line == "@lockstep":
                with self.lock:
                    self.lockstep = True
                    conn.sendall(("@lockstep %d %r\n" % (self.tick, self.t)).encode())
                continue
            if not self.lockstep:
                self.run_ticks(1)
                continue
            n = int(line) if line else 1
            self.run_ticks(n)
            with self.lock:
                conn.sendall(("%d %r\n" % (self.tick, self.t)).encode())
        with self.lock:
            self.lockstep = False
