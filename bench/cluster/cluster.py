#!/usr/bin/env python3
"""bench/cluster: issue 15's cluster benchmark (doc/cluster.md), stdlib only.

For nodes in NODES (1: the whole scene in one process, no --node) x robots per
node in ROBOTS, kinematic (and dynamic up to --dynamic-max robots a node), it
starts one morsim-server per node, unthrottled, lockstep, lets the cluster
warm up, then measures a fixed wall window:

* sim s / wall s: from `time now` on every node before and after the window
  (relative time); the cluster's factor is its slowest node's;
* CPU s per sim s: utime + stime of every node's process (/proc/PID/stat)
  over the window, summed, per simulated second (the link emulator's CPU,
  with --delay, is given apart);
* ticks per CPU s of one node, compared with the same node's own robots alone
  in one process (the "alone" run: `per` robots, no cluster): the mirroring
  share of a node's tick is 1 - (cluster ticks/CPU s) / (alone ticks/CPU s);
* mirror latency (median, worst) and DDS bytes per robot per tick from the
  `cluster status` service when the server has it (else n/a).

Without --delay the nodes talk over this machine's loopback (Cyclone DDS
unicast on 127.0.0.1, no multicast). With --delay MS every cluster row is run
again in network namespaces (tests/integration/cluster_net.py's Net, a
userspace TUN link emulator where the kernel has no netem) with MS ms one-way
delay on the links.

Every row is one JSON object on a line (--json FILE); table.py prints them.
"""
import argparse
import json
import math
import os
import re
import socket
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
TICK = os.sysconf("SC_CLK_TCK")
BASE_PORT = 41000 + (os.getpid() % 50) * 40
LISTENING = re.compile(rb"Socket service manager now listening on port (\d+)\.")


def side_of(total):
    return max(1, int(total ** 0.5 + 0.999))


def grid_cell(total, n):
    """The "grid" rule's stripe width for the generated scene: node k owns
    columns [k m, (k + 1) m) of the side x side grid (m = ceil(side / n)),
    one contiguous block each."""
    side = side_of(total)
    return 1.5 * -(-side // n)


def scene(total, kinematic, nodes, domain, rate, rule="hash"):
    side = side_of(total)
    robots = []
    for i in range(total):
        robots.append({"name": f"r{i}", "type": "ATRV", "kinematic": kinematic, "services": False,
                       "pose": [1.5 * (i % side), 1.5 * (i // side), 0.1, 0, 0, 0],
                       "components": [{"name": f"r{i}.motion", "type": "MotionVW", "services": True}]})
    doc = {"morsim_scene": 1,
           "environment": {"name": "empty", "tick_rate": rate, "relative_time": True},
           "robots": robots}
    if nodes:
        doc["cluster"] = {"nodes": nodes, "rule": rule, "time": "lockstep", "domain": domain}
        if rule == "grid":
            doc["cluster"]["cell"] = grid_cell(total, len(nodes))
    return doc


def owner(name, n, rule="hash", total=0):
    """doc/cluster.md's rules: "hash", FNV-1a 64 of the name, mod n; "grid",
    floor(x / cell) mod n of the robot's start x (scene() above)."""
    if rule == "grid":
        i = int(name[1:])
        x = 1.5 * (i % side_of(total))
        return int(math.floor(x / grid_cell(total, n))) % n
    h = 0xcbf29ce484222325
    for b in name.encode():
        h = ((h ^ b) * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
    return h % n


def drive(line, names, batch=2000, v=0.5):
    """set_speed [v, 0.2] on every robot's MotionVW (scale.c's circle: the
    grid turns as one, no robot meets another), pipelined in batches."""
    for k in range(0, len(names), batch):
        chunk = names[k:k + batch]
        line.sock.sendall("".join(f"{k + j} {nm}.motion set_speed [{v}, 0.2]\n"
                                  for j, nm in enumerate(chunk)).encode())
        for _ in chunk:
            while b"\n" not in line.buf:
                d = line.sock.recv(1 << 20)
                if not d:
                    raise ConnectionError("closed while driving")
                line.buf += d
            ans, line.buf = line.buf.split(b"\n", 1)
            if b"SUCCESS" not in ans:
                raise RuntimeError("set_speed: " + ans.decode("utf-8", "replace"))


def now(line, rid):
    """`time now`, None while the node has not joined its cluster."""
    return line.ok(rid, "time", "now")


def cpu_s(pid):
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICK


class Line:
    def __init__(self, sock, timeout):
        self.sock, self.buf = sock, b""
        self.sock.settimeout(timeout)

    def call(self, rid, comp, svc, params=None):
        line = f"{rid} {comp} {svc}" + ("" if params is None else " " + json.dumps(params))
        self.sock.sendall(line.encode() + b"\n")
        while b"\n" not in self.buf:
            d = self.sock.recv(65536)
            if not d:
                raise ConnectionError("closed")
            self.buf += d
        ans, self.buf = self.buf.split(b"\n", 1)
        return ans.decode()

    def ok(self, rid, comp, svc, params=None):
        ans = self.call(rid, comp, svc, params)
        pre = f"{rid} SUCCESS"
        if not ans.startswith(pre):
            raise RuntimeError(ans)
        rest = ans[len(pre):].strip()
        return json.loads(rest) if rest else None


def loopback_uri():
    return ('<CycloneDDS xmlns="https://cdds.io/config"><Domain Id="any"><General>'
            '<Interfaces><NetworkInterface address="127.0.0.1"/></Interfaces>'
            '<AllowMulticast>false</AllowMulticast></General><Discovery>'
            '<ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>30'
            '</MaxAutoParticipantIndex><Peers><Peer address="127.0.0.1"/></Peers>'
            '<SPDPInterval>200ms</SPDPInterval></Discovery></Domain></CycloneDDS>')


def run_row(a, nodes, per, kinematic, delay_ms, work):
    """One row: len(nodes) processes (nodes empty: one process, the whole
    scene of per robots, no cluster). Returns the row's dict."""
    n = max(1, len(nodes))
    total = per * n
    domain = 1 + (os.getpid() + int(time.time())) % 200
    path = os.path.join(work, f"scene-{n}-{per}-{int(kinematic)}.json")
    with open(path, "w") as f:
        json.dump(scene(total, kinematic, nodes, domain, a.rate, a.rule), f)
    row = {"nodes": len(nodes), "per_node": per, "robots": total, "kinematic": kinematic,
           "delay_ms": delay_ms, "window_s": a.seconds, "ok": False, "rule": a.rule if nodes else None}
    net = None
    procs, socks, logs = {}, {}, {}
    names = nodes or ["whole"]
    try:
        if delay_ms is not None:
            sys.path.insert(0, os.path.join(ROOT, "tests", "integration"))
            import cluster_net
            net = cluster_net.Net(nodes, delay_ms=delay_ms)
            net.open()
            row["link"] = net.mode
        for i, name in enumerate(names):
            port = 47000 if net else BASE_PORT + 20 * i
            cmd = [a.server, "--bind", "127.0.0.1", "--port", str(port), "--scene", path,
                   "--unthrottled", "--log-level", "info"]  # info: the port bound
            if nodes:
                cmd += ["--node", name, "--cluster-domain", str(domain), "--cluster-time", "lockstep"]
            logs[name] = open(os.path.join(work, f"{name}.log"), "wb")
            if net:
                procs[name] = (net.popen(name, cmd, stdout=logs[name], stderr=subprocess.STDOUT), port)
            else:
                env = dict(os.environ)
                env.setdefault("CYCLONEDDS_URI", loopback_uri())
                procs[name] = (subprocess.Popen(cmd, stdout=logs[name], stderr=subprocess.STDOUT,
                                                stdin=subprocess.DEVNULL, env=env), port)
        deadline = time.monotonic() + a.start_timeout
        for name, (p, _) in procs.items():
            while name not in socks:
                if p.poll() is not None:
                    raise RuntimeError(f"{name} exited {p.returncode}: " + tail(work, name))
                if time.monotonic() > deadline:
                    raise RuntimeError(f"{name} did not answer within {a.start_timeout}s: " + tail(work, name))
                port = bound_port(work, name)
                try:
                    if port is None:
                        raise OSError("not listening yet")
                    s = net.connect(name, port, timeout=1.0) if net else \
                        socket.create_connection(("127.0.0.1", port), timeout=1.0)
                    socks[name] = Line(s, a.call_timeout)
                    procs[name] = (p, port)
                except OSError:
                    time.sleep(0.1)
        row["start_s"] = round(a.start_timeout - (deadline - time.monotonic()), 2)
        t = time.monotonic()
        every = [f"r{i}" for i in range(total)]
        for i, name in enumerate(names):
            drive(socks[name], [r for r in every if not nodes or owner(r, n, a.rule, total) == i])
        row["drive_s"] = round(time.monotonic() - t, 2)
        changer = None
        if a.change:
            # Every robot's speed changes every a.change ticks (0.5 and 0.6
            # m/s in turn), from a connection of its own per node, for the
            # whole row (every row gets the same commands).
            import threading
            stop = threading.Event()
            csocks = {}
            for name, (p, port) in procs.items():
                s = net.connect(name, port, timeout=5.0) if net else \
                    socket.create_connection(("127.0.0.1", port), timeout=5.0)
                csocks[name] = Line(s, a.call_timeout)
            mine = {name: [r for r in every if not nodes or owner(r, n, a.rule, total) == i] for i, name in enumerate(names)}
            row["changes"] = 0

            def change_loop():
                first = names[0]
                last, k = None, 0
                while not stop.is_set():
                    t_now = now(csocks[first], 5)
                    if t_now is None or (last is not None and (t_now - last) * a.rate < a.change):
                        time.sleep(0.002)
                        continue
                    last, k = t_now, k + 1
                    for name in names:
                        drive(csocks[name], mine[name], v=0.6 if k % 2 else 0.5)
                    row["changes"] += 1

            changer = threading.Thread(target=change_loop, daemon=True)
            changer.start()
        # Warm up: every node past a few ticks (a cluster starts when all have joined).
        wdl = time.monotonic() + a.start_timeout
        t0 = {}
        while len(t0) < len(socks):
            t0 = {k: v for k, v in ((k, now(c, 1)) for k, c in socks.items()) if v is not None}
            if time.monotonic() > wdl:
                raise RuntimeError("the cluster did not start")
            time.sleep(0.1)
        while True:
            t1 = {k: now(c, 2) for k, c in socks.items()}
            if all(t1[k] - t0[k] >= a.warmup / a.rate for k in socks):
                break
            if time.monotonic() > wdl:
                raise RuntimeError(f"no {a.warmup} ticks within {a.start_timeout}s: {t0} -> {t1}")
            time.sleep(0.2)
        pids = {k: p.pid for k, (p, _) in procs.items()}
        emu = net.emu.pid if net and getattr(net, "emu", None) is not None else None
        c0 = {k: cpu_s(pid) for k, pid in pids.items()}
        e0 = cpu_s(emu) if emu else 0.0
        s0 = {k: c.ok(3, "time", "now") for k, c in socks.items()}
        w0 = time.monotonic()
        st0 = status(socks) if nodes else {}
        time.sleep(a.seconds)
        s1 = {k: c.ok(4, "time", "now") for k, c in socks.items()}
        w1 = time.monotonic()
        c1 = {k: cpu_s(pid) for k, pid in pids.items()}
        e1 = cpu_s(emu) if emu else 0.0
        st1 = status(socks) if nodes else {}
        wall = w1 - w0
        sim = {k: s1[k] - s0[k] for k in socks}
        cpu = {k: c1[k] - c0[k] for k in socks}
        row["rtf"] = min(sim.values()) / wall
        row["rtf_nodes"] = {k: round(v / wall, 3) for k, v in sim.items()}
        row["cpu_per_sim_s"] = sum(cpu.values()) / max(1e-9, min(sim.values()))
        row["ticks_per_cpu_s"] = {k: sim[k] * a.rate / max(1e-9, cpu[k]) for k in socks}
        row["cpu_nodes"] = {k: round(v, 2) for k, v in cpu.items()}
        if emu:
            row["emulator_cpu_per_sim_s"] = (e1 - e0) / max(1e-9, min(sim.values()))
        if st1:
            lat = [v["mirror_latency"] for v in st1.values() if "mirror_latency" in v]
            if lat:
                row["mirror_median_s"] = statistics.median(x["median"] for x in lat)
                row["mirror_worst_s"] = max(x["worst"] for x in lat)
            row["robots_owned"] = {k: v["nodes"][k]["robots"] for k, v in st1.items()}
            row["held_ticks"] = {k: v.get("held_ticks", 0) - st0.get(k, {}).get("held_ticks", 0)
                                 for k, v in st1.items()}
            def delta(key):
                return {k: st1[k].get(key, 0) - st0.get(k, {}).get(key, 0) for k in st1}
            for key in ("tick", "state_bytes_sent", "state_samples_sent", "state_bytes_received",
                        "state_samples_received"):
                row["d_" + key] = delta(key)
            b, t = row["d_state_bytes_sent"], row["d_tick"]
            if all(t[k] > 0 for k in t):
                # Payload bytes a node published per tick per robot it owns
                # (the NodeState samples' robots sequence; RTPS headers out).
                row["bytes_per_robot_tick"] = statistics.median(
                    b[k] / t[k] / max(1, row["robots_owned"][k]) for k in t)
        row["ok"] = True
        if changer:
            stop.set()
            changer.join(30)
            for c in csocks.values():
                c.sock.close()
    except Exception as e:  # noqa: BLE001: a row that fails is reported, the table goes on
        row["why"] = str(e)[:400]
    finally:
        for s in socks.values():
            try:
                s.sock.close()
            except OSError:
                pass
        for p, _ in procs.values():
            if p.poll() is None:
                p.terminate()
        for p, _ in procs.values():
            try:
                p.wait(5)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait(5)
        for f in logs.values():
            f.close()
        warn = {}
        for name in logs:
            lines = [ln for ln in tail(work, name, 1 << 20).splitlines() if "WARN" in ln or "ERROR" in ln]
            if lines:
                warn[name] = [len(lines), lines[0][:200]]
        if warn:
            row["log_warnings"] = warn
        if net:
            net.close()
    return row


def status(socks):
    out = {}
    for k, c in socks.items():
        try:
            out[k] = c.ok(9, "cluster", "status")
        except Exception:  # noqa: BLE001: the service may not exist yet
            return {}
    return out


def tail(work, name, n=600):
    try:
        with open(os.path.join(work, f"{name}.log"), "rb") as f:
            return f.read()[-n:].decode("utf-8", "replace")
    except OSError:
        return ""


def bound_port(work, name):
    """The service port node `name` bound, from its log (None: not yet).
    The port it is given is only the first it tries: when that one is taken
    (by another program's client, whose ephemeral ports share the range) it
    takes one of the next ten, as MORSE did."""
    try:
        with open(os.path.join(work, f"{name}.log"), "rb") as f:
            m = LISTENING.search(f.read(1 << 16))
    except OSError:
        return None
    return int(m.group(1)) if m else None


def ints(s):
    return [int(x) for x in s.split(",") if x]


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--server", default=os.environ.get("MORSIM_SERVER"))
    p.add_argument("--nodes", default=None, help="default 1,2,4 (--quick: 1,2)")
    p.add_argument("--robots", default=None, help="robots per node, default 1000,5000,25000 (--quick: 100,1000)")
    p.add_argument("--dynamic-max", type=int, default=None, help="dynamic rows up to this per node, default 5000 (--quick: 0)")
    p.add_argument("--seconds", type=float, default=None, help="wall window per row, default 6 (--quick: 3)")
    p.add_argument("--warmup", type=int, default=20, help="ticks before the window")
    p.add_argument("--rate", type=int, default=60, help="tick rate (Hz) of the scene")
    p.add_argument("--delay", type=float, action="append", default=[],
                   help="also run the cluster rows with this one-way link delay (ms), in namespaces")
    p.add_argument("--delay-max", type=int, default=5000,
                   help="delayed rows up to this many robots a node (the emulator is one process)")
    p.add_argument("--start-timeout", type=float, default=60.0)
    p.add_argument("--call-timeout", type=float, default=30.0)
    p.add_argument("--quick", action="store_true", help="nodes 1,2 x 100,1000 kinematic, 3 s windows, no delay")
    p.add_argument("--json", help="append rows here (one JSON object a line)")
    p.add_argument("--rule", choices=("hash", "grid"), default="hash",
                   help="the cluster rows' ownership rule (doc/cluster.md): hash of the name (default) "
                        "or grid, stripes along x, one contiguous block of the scene a node")
    p.add_argument("--change", type=int, default=0,
                   help="every robot's speed changes every this many ticks (0: a steady circle)")
    a = p.parse_args()
    for key, full, quick in (("nodes", "1,2,4", "1,2"), ("robots", "1000,5000,25000", "100,1000"),
                             ("dynamic_max", 5000, 0), ("seconds", 6.0, 3.0)):
        if getattr(a, key) is None:
            setattr(a, key, quick if a.quick else full)
    if not a.server:
        for d in ("build-clbench", "build"):
            cand = os.path.join(ROOT, d, "tools", "morsim-server")
            if os.access(cand, os.X_OK):
                a.server = cand
                break
    if not a.server:
        p.error("no morsim-server: give --server")
    letters = "abcdefghijklmnopqrstuvwxyz"
    out = open(a.json, "a") if a.json else None
    print(f"# server {a.server}; load average {open('/proc/loadavg').read().split()[:3]}; "
          f"{os.cpu_count()} CPUs", flush=True)
    with tempfile.TemporaryDirectory(prefix="morsim-clbench-") as work:
        for per in ints(a.robots):
            for kinematic in (True, False):
                if not kinematic and per > a.dynamic_max:
                    continue
                plan = []
                for n in ints(a.nodes):
                    if n == 1:
                        plan.append(([], per, None, "alone"))
                    else:
                        plan.append(([], per * n, None, "whole"))
                        plan.append((list(letters[:n]), per, None, "cluster"))
                        for d in (a.delay if per <= a.delay_max and not a.quick else []):
                            plan.append((list(letters[:n]), per, d, "cluster"))
                for nodes, count, delay, role in plan:
                    row = run_row(a, nodes, count, kinematic, delay, work)
                    row["role"] = role
                    row["change_ticks"] = a.change
                    if role == "whole":
                        row["of_nodes"] = count // per
                    row["load"] = open("/proc/loadavg").read().split()[0]
                    print(json.dumps(row), flush=True)
                    if out:
                        out.write(json.dumps(row) + "\n")
                        out.flush()
    if out:
        out.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
