"""The network-namespace harness of the cluster tests (cluster_net.py):
namespaces made and isolated, UDP across them, the emulated link's delay
(a lower bound on the RTT) and loss (a share of datagrams), isolate and
reconnect, Cyclone DDS (ddsperf) across two namespaces with the harness's
configuration, and nothing left behind. Root only (skipped otherwise).
Every wait is bounded; the whole file takes well under a minute."""

import json
import os
import re
import select
import shutil
import subprocess
import sys
import time

import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cluster_net  # noqa: E402
from cluster_net import Net  # noqa: E402

pytestmark = pytest.mark.skipif(cluster_net.available() is not None,
                                reason=str(cluster_net.available()))

PORT = 47000  # inside the test's own namespaces: nothing else is there

# One small UDP tool, run inside a namespace with `python3 -c TOOL mode ...`.
TOOL = r"""
import json, socket, sys, time
mode, addr, port = sys.argv[1], sys.argv[2], int(sys.argv[3])
s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
if mode == "echo":                      # echo ADDR PORT: answers every datagram, 30 s at most
    s.bind((addr, port)); print("ready", flush=True)
    s.settimeout(0.5); end = time.monotonic() + 30
    while time.monotonic() < end:
        try:
            d, peer = s.recvfrom(2048)
        except socket.timeout:
            continue
        s.sendto(d, peer)
elif mode == "sink":                    # sink ADDR PORT: counts datagrams until 1.5 s idle (20 s at most)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 20)
    s.bind((addr, port)); print("ready", flush=True)
    n, seen, end, last = 0, set(), time.monotonic() + 20, None
    s.settimeout(0.1)
    while time.monotonic() < end and (last is None or time.monotonic() - last < 1.5):
        try:
            d, _ = s.recvfrom(2048)
        except socket.timeout:
            continue
        n += 1; seen.add(d); last = time.monotonic()
    print(json.dumps({"received": n, "distinct": len(seen)}), flush=True)
elif mode == "ping":                    # ping ADDR PORT N WAIT: N sequential round trips
    n, wait = int(sys.argv[4]), float(sys.argv[5])
    s.settimeout(wait); rtts = []; lost = 0
    for i in range(n):
        t0 = time.monotonic(); msg = b"%d" % i
        s.sendto(msg, (addr, port))
        try:
            while True:
                d, _ = s.recvfrom(2048)
                if d == msg:
                    rtts.append(time.monotonic() - t0); break
        except socket.timeout:
            lost += 1
    print(json.dumps({"rtts": rtts, "lost": lost}), flush=True)
elif mode == "blast":                   # blast ADDR PORT N GAP: N datagrams GAP seconds apart
    n, gap = int(sys.argv[4]), float(sys.argv[5])
    t = time.monotonic()
    for i in range(n):
        s.sendto(b"%d" % i, (addr, port))
        t += gap
        while time.monotonic() < t:
            pass
    print("sent", n, flush=True)
"""


def tool(net, node, *args, **kw):
    return net.popen(node, [sys.executable, "-c", TOOL, *map(str, args)],
                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)


def first_line(p, timeout=10.0):
    """The first stdout line of p, within timeout."""
    r, _, _ = select.select([p.stdout], [], [], timeout)
    assert r, f"no output within {timeout}s"
    line = p.stdout.readline()
    assert line, f"exited ({p.poll()}) without output: {p.stderr.read()}"
    return line.strip()


def result(p, timeout=30.0):
    out, err = p.communicate(timeout=timeout)
    assert p.returncode == 0, err
    return json.loads(out.strip().splitlines()[-1])


def echo(net, node):
    p = tool(net, node, "echo", net.addr(node), PORT)
    assert first_line(p) == "ready"
    return p


def ping(net, src, dst, n=10, wait=1.0):
    return result(tool(net, src, "ping", net.addr(dst), PORT, n, wait))


def links():
    """The emulators this machine can test: tun always, the veth topology
    (no delay), netem where the kernel has it."""
    kinds = ["tun", "veth"]
    if cluster_net.netem_works():
        kinds.append("netem")
    return kinds


def test_namespaces_exist_and_are_isolated():
    with Net(["a", "b", "c"]) as net:
        listed = cluster_net._ns_list()
        for n in "abc":
            assert net.netns(n) in listed
        addrs = {n: net.addr(n) for n in "abc"}
        assert len(set(addrs.values())) == 3
        for n in "abc":
            r = net.run(n, ["ip", "-o", "-4", "addr", "show"], timeout=10)
            assert r.returncode == 0, r.stderr
            mine = re.findall(r"^\d+: (\S+)\s+inet (\S+)", r.stdout, re.M)
            assert sorted(mine) == sorted([("lo", "127.0.0.1/8"),
                                           (cluster_net.LINK, addrs[n] + "/24")]), r.stdout
            r = net.run(n, ["ip", "-o", "link", "show", "lo"], timeout=10)
            assert "UP" in r.stdout, r.stdout
        # The host has none of the nodes' addresses, and a node cannot bind another's.
        host = subprocess.run(["ip", "-o", "-4", "addr", "show"], capture_output=True, text=True,
                              timeout=10).stdout
        for a in addrs.values():
            assert a + "/" not in host
        code = ("import socket,sys\ns=socket.socket(socket.AF_INET,socket.SOCK_DGRAM)\n"
                "try:\n s.bind((sys.argv[1],0)); print('bound')\n"
                "except OSError as e:\n print('refused', e.errno)")
        r = net.run("b", [sys.executable, "-c", code, addrs["a"]], timeout=10)
        assert r.stdout.startswith("refused"), r.stdout + r.stderr
        r = net.run("a", [sys.executable, "-c", code, addrs["a"]], timeout=10)
        assert r.stdout.startswith("bound"), r.stdout + r.stderr
        # A process in a node runs in that node's namespace.
        r = net.run("c", ["ip", "netns", "identify"], timeout=10)
        assert r.stdout.strip() == net.netns("c"), r.stdout + r.stderr


@pytest.mark.parametrize("kind", links())
def test_udp_between_nodes(kind):
    with Net(["a", "b", "c"], emulator=kind) as net:
        assert net.mode == kind
        echo(net, "b")
        echo(net, "c")
        for src, dst in (("a", "b"), ("a", "c"), ("c", "b")):
            r = ping(net, src, dst, n=10)
            assert r["lost"] == 0 and len(r["rtts"]) == 10, (src, dst, r)
        if kind == "tun":
            st = net.stats()
            assert st["forwarded"] >= 60 and st["lost"] == 0, st


def test_delay_is_a_lower_bound_on_the_rtt():
    with Net(["a", "b"], delay_ms=20) as net:
        echo(net, "b")
        r = ping(net, "a", "b", n=15, wait=2.0)
        assert r["lost"] == 0, r
        rtts = sorted(r["rtts"])
        assert rtts[len(rtts) // 2] >= 0.040, rtts
        assert rtts[0] >= 0.040, rtts  # every packet waits its delay, each way
        # Changed at run time: back to no delay (no upper-bound claim, just lower than 40 ms
        # is possible again).
        net.set_link(delay_ms=0)
        r = ping(net, "a", "b", n=15, wait=2.0)
        assert r["lost"] == 0 and min(r["rtts"]) < 0.040, r


def test_loss_drops_its_share():
    with Net(["a", "b"], loss=0.3, seed=7) as net:
        sink = tool(net, "b", "sink", net.addr("b"), PORT)
        assert first_line(sink) == "ready"
        blast = tool(net, "a", "blast", net.addr("b"), PORT, 2000, 0.0004)
        out, err = blast.communicate(timeout=30)
        assert blast.returncode == 0, err
        got = result(sink)
        share = 1 - got["received"] / 2000
        assert 0.2 <= share <= 0.4, got
        assert got["distinct"] == got["received"], got  # no duplicates
        st = net.stats()
        assert st["write_errors"] == 0, st
        assert st["lost"] + st["forwarded"] >= 2000, st
        # Loss off at run time: every datagram arrives.
        net.set_link(loss=0.0)
        echo(net, "b")
        r = ping(net, "a", "b", n=30)
        assert r["lost"] == 0, r


@pytest.mark.parametrize("kind", links())
def test_isolate_and_reconnect(kind):
    with Net(["a", "b", "c"], emulator=kind) as net:
        echo(net, "b")
        echo(net, "c")
        assert ping(net, "a", "b", n=3)["lost"] == 0
        net.isolate("b")
        r = ping(net, "a", "b", n=3, wait=0.5)
        assert r["lost"] == 3, r
        r = ping(net, "c", "b", n=2, wait=0.5)
        assert r["lost"] == 2, r
        assert ping(net, "a", "c", n=3)["lost"] == 0  # the others still talk
        net.reconnect("b")
        r = ping(net, "a", "b", n=5)
        assert r["lost"] == 0, r


def _ddsperf_sub_total(out):
    totals = [int(m) for m in re.findall(r"\btotal (\d+) lost", out)]
    return max(totals) if totals else 0


@pytest.mark.skipif(shutil.which("ddsperf") is None, reason="no ddsperf (cyclonedds-tools)")
@pytest.mark.parametrize("discovery", ["peers", "multicast"])
def test_ddsperf_across_namespaces(discovery):
    """With the harness's configuration (unicast peers), and with Cyclone's
    defaults on the link interface (multicast discovery, which the emulator
    carries to every other node)."""
    with Net(["a", "b"], delay_ms=5) as net:
        domain = 100 + os.getpid() % 100
        uri = True if discovery == "peers" else (
            '<CycloneDDS><Domain><General><Interfaces><NetworkInterface name="%s"/>'
            '</Interfaces></General></Domain></CycloneDDS>' % cluster_net.LINK)
        sub = net.popen("b", ["ddsperf", "-i", domain, "-D", "4", "sub"], uri=uri,
                        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        time.sleep(0.3)
        pub = net.run("a", ["ddsperf", "-i", domain, "-D", "3", "pub", "100Hz"], timeout=20,
                      uri=uri)
        assert pub.returncode == 0, pub.stdout + pub.stderr
        out, _ = sub.communicate(timeout=20)
        assert sub.returncode == 0, out
        assert "config:" not in out + pub.stdout + pub.stderr, out  # no config complaint
        # The two processes met (one participant each side) and data flowed.
        assert re.search(r"participant \S+: new\s*$", out, re.M), out
        assert _ddsperf_sub_total(out) >= 50, out
        st = net.stats()
        assert st["forwarded"] > 100, st  # it went over the emulated link


def test_nothing_left_after_teardown():
    before = set(cluster_net._ns_list())
    net = Net(["a", "b"], delay_ms=1)
    with net:
        p = net.popen("a", ["sleep", "30"])
        # Started outside popen, inside the namespace: found and killed too.
        q = subprocess.Popen(["ip", "netns", "exec", net.netns("b"), "sleep", "30"])
        emu = net.emu
        names = set(net.ns.values())
        assert names <= set(cluster_net._ns_list())
    assert p.poll() is not None
    assert q.wait(5) is not None
    assert emu.poll() is not None
    left = set(cluster_net._ns_list())
    assert not (names & left), left
    assert left <= before | set(), left - before
    # On an exception too.
    with pytest.raises(ZeroDivisionError):
        with Net(["a", "b"]) as net2:
            names2 = set(net2.ns.values())
            r = net2.popen("b", ["sleep", "30"])
            1 / 0
    assert r.poll() is not None
    assert not (names2 & set(cluster_net._ns_list()))


def test_stale_namespaces_of_a_dead_harness_are_removed():
    # A harness killed with SIGKILL leaves its namespaces; the next Net removes them.
    code = ("import sys, time, os; sys.path.insert(0, sys.argv[1]); import cluster_net;"
            "n = cluster_net.Net(['a', 'b']).open(); print(' '.join(n.ns.values()), flush=True);"
            "time.sleep(60)")
    p = subprocess.Popen([sys.executable, "-c", code, os.path.dirname(os.path.abspath(__file__))],
                         stdout=subprocess.PIPE, text=True)
    try:
        names = set(first_line(p, 15).split())
        assert names <= set(cluster_net._ns_list())
    finally:
        p.kill()
        p.wait(5)
    assert names <= set(cluster_net._ns_list())  # SIGKILL: no atexit
    with Net(["a"]):
        assert not (names & set(cluster_net._ns_list()))
