"""Network namespaces for the cluster tests (issue 15): one namespace per
node, joined through a link emulator with a one-way delay and a loss
probability per packet, changeable at run time.

    with Net(nodes=["a", "b"], delay_ms=20, loss=0.05) as net:
        p = net.popen("a", ["morsim-server", ...])   # runs inside node a
        net.addr("b")                                # "10.<x>.0.2"
        net.set_link(delay_ms=0, loss=0.3)
        net.isolate("b"); net.reconnect("b")

Each node's namespace (``mst-<pid>-<k>-<node>``) has ``lo`` up and one link
interface ``mst0`` with the address 10.<x>.0.<i+1>/24. The link emulator is
one of:

* ``netem``: where ``tc qdisc ... netem`` works (probed once), a veth pair per
  node to a bridge in a namespace of its own, with netem (delay, loss) on the
  bridge side of each pair, so that a packet from a to b is delayed and
  dropped once, on its way out of the bridge to b (netem's own random
  numbers: `seed` is not used there);
* ``tun`` (kernels without sch_netem, such as this project's machines): a TUN
  device (IFF_TUN | IFF_NO_PI, multicast on) in each namespace, all served by
  one emulator process (this file run with ``--emulate``, a subprocess of the
  harness that setns()es into each namespace to create its TUN). Each IPv4
  packet goes to the node that has its destination address (multicast and
  broadcast: to every other node) after the delay, unless dropped with the
  probability ``loss`` (random.Random(seed)), drawn per packet and per
  destination. The emulator is driven through its stdin (one JSON command a
  line, one JSON answer a line on its stdout) and exits when its stdin closes.

``MORSIM_NET_EMULATOR=tun|netem|veth`` forces one (``veth``: the netem
topology without qdiscs, for delay 0 and loss 0 only, to test that topology on
a kernel without netem).

``net.popen(node, argv, **kw)`` runs a process inside a node (``ip netns
exec``) with ``CYCLONEDDS_URI`` set to ``net.cyclone_uri(node)``: Cyclone DDS
on the node's link interface only, no multicast, unicast discovery of every
node's address, quick SPDP.

Teardown (the end of the ``with``, ``close()``, and atexit for anything still
open) kills every process the harness started and every process left inside
its namespaces, stops the emulator and deletes the namespaces. Namespaces
left by a harness whose process died (SIGKILL) are deleted by the next Net.
Every wait is bounded.

Standard library only; needs root (``Net.available()`` says why not).
"""

import atexit
import contextlib
import ctypes
import heapq
import json
import os
import random
import re
import select
import shutil
import signal
import socket
import struct
import subprocess
import sys
import time

PREFIX = "mst-"
LINK = "mst0"  # the link interface's name inside every node's namespace
_NS_RE = re.compile(r"^mst-(\d+)-(\d+)-(\S+)$")
_OPEN = []  # Nets not yet closed, for atexit
_counter = [0]
_netem_ok = [None]

CLONE_NEWNET = 0x40000000
TUNSETIFF = 0x400454CA
IFF_TUN = 0x0001
IFF_NO_PI = 0x1000
PR_SET_PDEATHSIG = 1


def _run(argv, timeout=10.0, check=True, **kw):
    r = subprocess.run(argv, stdin=subprocess.DEVNULL, capture_output=True, text=True,
                       timeout=timeout, **kw)
    if check and r.returncode != 0:
        raise RuntimeError(f"{' '.join(argv)}: exit {r.returncode}: {r.stderr.strip()}")
    return r


def _libc():
    return ctypes.CDLL(None, use_errno=True)


def _die_with_parent():
    """preexec_fn: SIGKILL when the harness's process dies."""
    try:
        _libc().prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    except Exception:
        pass


def available():
    """None if namespaces can be made here, else the reason."""
    if os.geteuid() != 0:
        return "needs root (network namespaces)"
    if not shutil.which("ip"):
        return "no `ip` (iproute2)"
    return None


def _ns_list():
    r = _run(["ip", "netns", "list"], check=False)
    return [line.split()[0] for line in r.stdout.splitlines() if line.strip()]


def _ns_pids(ns):
    r = _run(["ip", "netns", "pids", ns], check=False)
    return [int(x) for x in r.stdout.split() if x.isdigit()]


def _kill_ns(ns, grace=2.0):
    """Kills what runs in namespace ns (TERM, then KILL), then deletes it."""
    pids = _ns_pids(ns)
    for sig in (signal.SIGTERM, signal.SIGKILL):
        for p in pids:
            try:
                os.kill(p, sig)
            except ProcessLookupError:
                pass
        deadline = time.monotonic() + grace
        while pids and time.monotonic() < deadline:
            time.sleep(0.05)
            pids = _ns_pids(ns)
        if not pids:
            break
    _run(["ip", "netns", "del", ns], check=False)


def _pid_alive(pid):
    try:
        os.kill(pid, 0)
        return True
    except ProcessLookupError:
        return False
    except PermissionError:
        return True


def cleanup_stale():
    """Deletes namespaces of harnesses whose process is gone."""
    for ns in _ns_list():
        m = _NS_RE.match(ns)
        if m and int(m.group(1)) != os.getpid() and not _pid_alive(int(m.group(1))):
            _kill_ns(ns)


def netem_works():
    """Probes once whether `tc qdisc add ... netem` works on this kernel."""
    if _netem_ok[0] is None:
        ns = f"{PREFIX}{os.getpid()}-999999-probe"  # matches _NS_RE: a stale one is removed
        ok = False
        try:
            _run(["ip", "netns", "add", ns])
            _run(["ip", "-n", ns, "link", "add", "pa", "type", "veth", "peer", "name", "pb"])
            ok = _run(["ip", "netns", "exec", ns, "tc", "qdisc", "add", "dev", "pa", "root",
                       "netem", "delay", "1ms"], check=False).returncode == 0
        except (RuntimeError, OSError, subprocess.TimeoutExpired):
            ok = False
        finally:
            _run(["ip", "netns", "del", ns], check=False)
        _netem_ok[0] = ok
    return _netem_ok[0]


class Net:
    def __init__(self, nodes=("a", "b"), delay_ms=0, loss=0.0, seed=1, emulator=None,
                 start_timeout=10.0):
        why = available()
        if why:
            raise RuntimeError(why)
        self.nodes = list(nodes)
        if not self.nodes or len(set(self.nodes)) != len(self.nodes) or len(self.nodes) > 250:
            raise ValueError(f"bad node list {nodes!r}")
        for n in self.nodes:
            if not re.fullmatch(r"[A-Za-z0-9_]{1,20}", n):
                raise ValueError(f"bad node name {n!r}")
        self.delay_ms = float(delay_ms)
        self.loss = float(loss)
        self.seed = seed
        self.start_timeout = start_timeout
        self.k = _counter[0]
        _counter[0] += 1
        self.x = 20 + (os.getpid() * 7 + self.k) % 200  # 10.<x>.0.0/24
        self.ns = {n: f"{PREFIX}{os.getpid()}-{self.k}-{n}" for n in self.nodes}
        self.bridge_ns = f"{PREFIX}{os.getpid()}-{self.k}-br"
        self._addr = {n: f"10.{self.x}.0.{i + 1}" for i, n in enumerate(self.nodes)}
        self.procs = []
        self.emu = None
        self._emu_out = b""
        self.isolated = set()
        self.closed = False
        self.opened = False
        forced = emulator or os.environ.get("MORSIM_NET_EMULATOR")
        if forced:
            if forced not in ("tun", "netem", "veth"):
                raise ValueError(f"unknown emulator {forced!r}")
            self.mode = forced
        else:
            self.mode = "netem" if netem_works() else "tun"
        if self.mode == "veth" and (self.delay_ms or self.loss):
            raise RuntimeError("the veth emulator has no delay or loss (no netem)")

    # -- life cycle
    def __enter__(self):
        self.open()
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def open(self):
        if self.opened:
            return self
        self.opened = True
        _OPEN.append(self)
        cleanup_stale()
        try:
            for n in self.nodes:
                _run(["ip", "netns", "add", self.ns[n]])
                _run(["ip", "-n", self.ns[n], "link", "set", "lo", "up"])
            if self.mode == "tun":
                self._open_tun()
            else:
                self._open_veth()
            for n in self.nodes:
                ns = self.ns[n]
                _run(["ip", "-n", ns, "addr", "add", f"{self._addr[n]}/24", "dev", LINK])
                _run(["ip", "-n", ns, "link", "set", LINK, "multicast", "on", "up"])
                # Multicast goes out on the link too (unused by the DDS config,
                # but a node has no other way out).
                _run(["ip", "-n", ns, "route", "add", "224.0.0.0/4", "dev", LINK], check=False)
        except BaseException:
            self.close()
            raise
        return self

    def _open_tun(self):
        spec = {"ns": [self.ns[n] for n in self.nodes], "addr": [self._addr[n] for n in self.nodes],
                "ifname": LINK, "delay_ms": self.delay_ms, "loss": self.loss, "seed": self.seed,
                "broadcast": f"10.{self.x}.0.255"}
        self.emu = subprocess.Popen([sys.executable, os.path.abspath(__file__), "--emulate",
                                     json.dumps(spec)],
                                    stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                    stderr=subprocess.PIPE, preexec_fn=_die_with_parent)
        ans = self._emu_answer(self.start_timeout)
        if ans.get("ok") is not True:
            raise RuntimeError(f"link emulator did not start: {ans}")

    def _open_veth(self):
        br = self.bridge_ns
        _run(["ip", "netns", "add", br])
        _run(["ip", "-n", br, "link", "set", "lo", "up"])
        _run(["ip", "-n", br, "link", "add", "br0", "type", "bridge"])
        _run(["ip", "-n", br, "link", "set", "br0", "up"])
        for i, n in enumerate(self.nodes):
            port = f"p{i}"
            _run(["ip", "-n", br, "link", "add", port, "type", "veth", "peer", "name", LINK,
                  "netns", self.ns[n]])
            _run(["ip", "-n", br, "link", "set", port, "master", "br0"])
            _run(["ip", "-n", br, "link", "set", port, "up"])
        if self.mode == "netem":
            self._apply_netem("add")

    def _apply_netem(self, verb):
        for i, _ in enumerate(self.nodes):
            argv = ["ip", "netns", "exec", self.bridge_ns, "tc", "qdisc", verb, "dev", f"p{i}",
                    "root", "netem", "limit", "100000", "delay", f"{self.delay_ms}ms",
                    "loss", f"{self.loss * 100}%"]  # both always: `change` replaces the lot
            _run(argv)

    def close(self):
        if self.closed:
            return
        self.closed = True
        for p in self.procs:
            if p.poll() is None:
                try:
                    p.terminate()
                except OSError:
                    pass
        deadline = time.monotonic() + 3.0
        for p in self.procs:
            try:
                p.wait(max(0.0, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                p.kill()
                try:
                    p.wait(2.0)
                except subprocess.TimeoutExpired:
                    pass
        for n in self.nodes:
            if self.ns[n] in _ns_list():
                _kill_ns(self.ns[n])
        if self.emu is not None:
            try:
                self.emu.stdin.close()  # the emulator exits at EOF
            except OSError:
                pass
            try:
                self.emu.wait(3.0)
            except subprocess.TimeoutExpired:
                self.emu.kill()
                self.emu.wait(2.0)
            for f in (self.emu.stdout, self.emu.stderr):
                try:
                    f.close()
                except OSError:
                    pass
        if self.mode != "tun" and self.bridge_ns in _ns_list():
            _kill_ns(self.bridge_ns)
        if self in _OPEN:
            _OPEN.remove(self)

    # -- the emulator's control pipe
    def _emu_answer(self, timeout):
        deadline = time.monotonic() + timeout
        fd = self.emu.stdout.fileno()
        while b"\n" not in self._emu_out:
            left = deadline - time.monotonic()
            if left <= 0:
                raise RuntimeError("link emulator did not answer within %.1fs" % timeout)
            r, _, _ = select.select([fd], [], [], left)
            if r:
                chunk = os.read(fd, 65536)
                if not chunk:
                    err = self.emu.stderr.read().decode(errors="replace") if self.emu.poll() is not None else ""
                    raise RuntimeError(f"link emulator exited: {err[-2000:]}")
                self._emu_out += chunk
        line, _, self._emu_out = self._emu_out.partition(b"\n")
        return json.loads(line)

    def _emu(self, **cmd):
        self.emu.stdin.write((json.dumps(cmd) + "\n").encode())
        self.emu.stdin.flush()
        ans = self._emu_answer(5.0)
        if ans.get("ok") is not True:
            raise RuntimeError(f"link emulator refused {cmd}: {ans}")
        return ans

    # -- the links
    def set_link(self, delay_ms=None, loss=None):
        """New one-way delay and/or loss for every link (new packets)."""
        if delay_ms is not None:
            self.delay_ms = float(delay_ms)
        if loss is not None:
            self.loss = float(loss)
        if self.mode == "tun":
            self._emu(cmd="set", delay_ms=self.delay_ms, loss=self.loss)
        elif self.mode == "netem":
            self._apply_netem("change")
        elif self.delay_ms or self.loss:
            raise RuntimeError("the veth emulator has no delay or loss (no netem)")

    def isolate(self, node):
        """Cuts node off: nothing in or out of its link (queued packets too)."""
        i = self.nodes.index(node)
        self.isolated.add(node)
        if self.mode == "tun":
            self._emu(cmd="isolate", node=i)
        else:
            _run(["ip", "-n", self.bridge_ns, "link", "set", f"p{i}", "down"])

    def reconnect(self, node):
        i = self.nodes.index(node)
        self.isolated.discard(node)
        if self.mode == "tun":
            self._emu(cmd="reconnect", node=i)
        else:
            _run(["ip", "-n", self.bridge_ns, "link", "set", f"p{i}", "up"])

    def stats(self):
        """The TUN emulator's counters: {"forwarded": n, "lost": n, "cut": n, ...}."""
        if self.mode != "tun":
            return {}
        return self._emu(cmd="stats")

    # -- the nodes
    def addr(self, node):
        return self._addr[node]

    def netns(self, node):
        return self.ns[node]

    def cyclone_uri(self, node, extra_discovery="", extra_domain=""):
        """CYCLONEDDS_URI (inline XML, Cyclone DDS 0.10) for a process on node:
        the node's link interface only, no multicast, unicast discovery of
        every node's address (participant indices picked automatically, up to
        MaxAutoParticipantIndex processes a node), SPDP every 200 ms."""
        peers = "".join(f'<Peer address="{self._addr[n]}"/>' for n in self.nodes)
        return ('<CycloneDDS xmlns="https://cdds.io/config"><Domain Id="any">'
                '<General>'
                f'<Interfaces><NetworkInterface address="{self._addr[node]}"/></Interfaces>'
                '<AllowMulticast>false</AllowMulticast>'
                '</General>'
                '<Discovery>'
                '<ParticipantIndex>auto</ParticipantIndex>'
                '<MaxAutoParticipantIndex>30</MaxAutoParticipantIndex>'
                f'<Peers>{peers}</Peers>'
                '<SPDPInterval>200ms</SPDPInterval>'
                f'{extra_discovery}'
                '</Discovery>'
                f'{extra_domain}'
                '</Domain></CycloneDDS>')

    @contextlib.contextmanager
    def inside(self, node):
        """The calling thread runs in node's namespace for the block: sockets
        made there (clients of a node's 127.0.0.1 ports) stay in it after."""
        libc = _libc()
        own = os.open("/proc/thread-self/ns/net", os.O_RDONLY)
        try:
            target = os.open(f"/var/run/netns/{self.ns[node]}", os.O_RDONLY)
            try:
                if libc.setns(target, CLONE_NEWNET) != 0:
                    raise OSError(ctypes.get_errno(), f"setns {self.ns[node]}")
            finally:
                os.close(target)
            try:
                yield self
            finally:
                if libc.setns(own, CLONE_NEWNET) != 0:
                    raise OSError(ctypes.get_errno(), "setns back")
        finally:
            os.close(own)

    def connect(self, node, port, host="127.0.0.1", timeout=5.0):
        """A TCP socket connected to host:port inside node."""
        with self.inside(node):
            return socket.create_connection((host, port), timeout=timeout)

    def env(self, node, env=None, uri=True):
        """env (default: this process's) with CYCLONEDDS_URI set to
        cyclone_uri(node); uri=False: without any CYCLONEDDS_URI (Cyclone's
        defaults: multicast discovery, which the emulators carry too); a
        string: that URI."""
        e = dict(os.environ if env is None else env)
        e.pop("CYCLONEDDS_URI", None)
        if uri is True:
            e["CYCLONEDDS_URI"] = self.cyclone_uri(node)
        elif uri:
            e["CYCLONEDDS_URI"] = uri
        return e

    def popen(self, node, argv, env=None, uri=True, die_with_parent=True, **kw):
        """subprocess.Popen of argv inside node's namespace, CYCLONEDDS_URI set
        (see env()). Killed at teardown (and by the kernel if this process
        dies first)."""
        if self.closed or not self.opened:
            raise RuntimeError("Net is not open")
        cmd = ["ip", "netns", "exec", self.ns[node], *[str(a) for a in argv]]
        kw.setdefault("stdin", subprocess.DEVNULL)
        if die_with_parent:
            kw["preexec_fn"] = _die_with_parent
        p = subprocess.Popen(cmd, env=self.env(node, env, uri), **kw)
        self.procs.append(p)
        return p

    def run(self, node, argv, timeout=30.0, uri=True, **kw):
        """subprocess.run inside node (bounded), output captured as text."""
        cmd = ["ip", "netns", "exec", self.ns[node], *[str(a) for a in argv]]
        env = self.env(node, kw.pop("env", None), uri)
        return subprocess.run(cmd, env=env, stdin=subprocess.DEVNULL, capture_output=True,
                              text=True, timeout=timeout, **kw)


@atexit.register
def _close_all():
    for net in list(_OPEN):
        try:
            net.close()
        except Exception:
            pass


# ---------------------------------------------------------------------------
# The TUN link emulator (a subprocess: python3 cluster_net.py --emulate SPEC)

def _open_tun_in(ns, ifname, libc):
    own = os.open("/proc/self/ns/net", os.O_RDONLY)
    target = os.open(f"/var/run/netns/{ns}", os.O_RDONLY)
    try:
        if libc.setns(target, CLONE_NEWNET) != 0:
            raise OSError(ctypes.get_errno(), f"setns {ns}")
        try:
            fd = os.open("/dev/net/tun", os.O_RDWR | os.O_NONBLOCK)
            import fcntl
            ifr = struct.pack("16sH22x", ifname.encode(), IFF_TUN | IFF_NO_PI)
            fcntl.ioctl(fd, TUNSETIFF, ifr)
        finally:
            if libc.setns(own, CLONE_NEWNET) != 0:
                raise OSError(ctypes.get_errno(), "setns back")
    finally:
        os.close(target)
        os.close(own)
    return fd


def _emulate(spec):
    _die_with_parent()
    libc = _libc()
    out = sys.stdout.buffer

    def answer(obj):
        out.write((json.dumps(obj) + "\n").encode())
        out.flush()

    try:
        fds = [_open_tun_in(ns, spec["ifname"], libc) for ns in spec["ns"]]
    except OSError as e:
        answer({"ok": False, "error": str(e)})
        return 1
    addr = {bytes(int(b) for b in a.split(".")): i for i, a in enumerate(spec["addr"])}
    bcast = bytes(int(b) for b in spec["broadcast"].split("."))
    n = len(fds)
    delay = spec["delay_ms"] / 1000.0
    loss = spec["loss"]
    rng = random.Random(spec["seed"])
    cut = set()
    heap = []  # (due, seq, src, dst, packet)
    seq = 0
    st = {"forwarded": 0, "lost": 0, "cut": 0, "unroutable": 0, "write_errors": 0, "received": 0}
    ctl = sys.stdin.buffer.fileno()
    ctl_buf = b""
    fd_index = {fd: i for i, fd in enumerate(fds)}
    answer({"ok": True})
    while True:
        now = time.monotonic()
        while heap and heap[0][0] <= now:
            _, _, src, dst, pkt = heapq.heappop(heap)
            if src in cut or dst in cut:
                st["cut"] += 1
                continue
            try:
                os.write(fds[dst], pkt)
                st["forwarded"] += 1
            except OSError:
                st["write_errors"] += 1
        timeout = max(0.0, heap[0][0] - time.monotonic()) if heap else 1.0
        r, _, _ = select.select(fds + [ctl], [], [], timeout)
        for fd in r:
            if fd == ctl:
                chunk = os.read(ctl, 65536)
                if not chunk:
                    return 0  # the harness closed the pipe (or died)
                ctl_buf += chunk
                while b"\n" in ctl_buf:
                    line, _, ctl_buf = ctl_buf.partition(b"\n")
                    try:
                        c = json.loads(line)
                        if c["cmd"] == "set":
                            delay = float(c["delay_ms"]) / 1000.0
                            loss = float(c["loss"])
                        elif c["cmd"] == "isolate":
                            cut.add(int(c["node"]))
                        elif c["cmd"] == "reconnect":
                            cut.discard(int(c["node"]))
                        elif c["cmd"] == "stats":
                            answer(dict(st, ok=True, queued=len(heap)))
                            continue
                        else:
                            raise ValueError("unknown command")
                        answer({"ok": True})
                    except (ValueError, KeyError, TypeError) as e:
                        answer({"ok": False, "error": str(e)})
                continue
            src = fd_index[fd]
            for _ in range(64):  # a burst, then the others' turn
                try:
                    pkt = os.read(fd, 65536)
                except BlockingIOError:
                    break
                except OSError:
                    break
                if len(pkt) < 20 or pkt[0] >> 4 != 4:
                    continue  # IPv4 only (IPv6 router solicitations and such)
                st["received"] += 1
                dst_ip = pkt[16:20]
                if dst_ip in addr:
                    dsts = [addr[dst_ip]] if addr[dst_ip] != src else []
                elif 224 <= dst_ip[0] <= 239 or dst_ip == bcast or dst_ip == b"\xff\xff\xff\xff":
                    dsts = [j for j in range(n) if j != src]
                else:
                    dsts = []
                if not dsts:
                    st["unroutable"] += 1
                due = time.monotonic() + delay
                for dst in dsts:
                    if src in cut or dst in cut:
                        st["cut"] += 1
                        continue
                    if loss > 0 and rng.random() < loss:
                        st["lost"] += 1
                        continue
                    seq += 1
                    heapq.heappush(heap, (due, seq, src, dst, pkt))


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "--emulate":
        sys.exit(_emulate(json.loads(sys.argv[2])))
    sys.exit("usage: cluster_net.py --emulate SPEC (started by Net)")
