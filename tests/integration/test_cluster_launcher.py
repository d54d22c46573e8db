"""`morsim cluster SCENE --nodes a,b` (bindings/python/morsim/cli.py,
doc/cluster.md "Starting a cluster"): one real morsim-server per node on
this machine, Cyclone DDS between them over the loopback interface only
(unicast, a DDS domain of the test's own), each node's service port at
BASE + 20 i from a free block (never MORSE's defaults).

* a builder script with robot.set_node() and env.set_cluster(): both nodes
  answer `simulation list_robots` with the whole scene, every line of their
  output comes prefixed with its node, and one SIGINT to the launcher stops
  both nodes (each says "stopped by signal") and the launcher exits 0;
* a node killed with SIGKILL: the launcher stops the other one and exits
  non-zero, saying which node failed;
* bad node lists are refused before anything starts.

Bounded: every wait has a deadline.
"""

import glob
import json
import os
import random
import re
import signal
import socket
import subprocess
import sys
import time

import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from conftest import ALARMING, REPO, Client, free_block  # noqa: E402

sys.path.insert(0, os.path.join(REPO, "tests", "python"))
from morsim_testlib import sanitizer_preload  # noqa: E402

BINDINGS = os.path.join(REPO, "bindings", "python")
DEADLINE_S = 30.0  # for both nodes to discover each other and answer, on two shared cores


def _library():
    p = os.environ.get("MORSIM_LIBRARY")
    if p:
        return p
    found = glob.glob(os.path.join(REPO, "build*", "lib", "libmorsim.so.0"))
    return max(found, key=os.path.getmtime) if found else None


def _loopback_dds():
    """Cyclone DDS 0.10 on 127.0.0.1 only, no multicast, unicast discovery
    of the local participants: the nodes find each other and nothing else."""
    return ('<CycloneDDS xmlns="https://cdds.io/config"><Domain Id="any"><General>'
            '<Interfaces><NetworkInterface address="127.0.0.1"/></Interfaces>'
            '<AllowMulticast>false</AllowMulticast></General>'
            '<Discovery><ParticipantIndex>auto</ParticipantIndex>'
            '<MaxAutoParticipantIndex>30</MaxAutoParticipantIndex>'
            '<Peers><Peer address="127.0.0.1"/></Peers><SPDPInterval>200ms</SPDPInterval>'
            '</Discovery></Domain></CycloneDDS>')


@pytest.fixture
def cluster_env(server_binary):
    r = subprocess.run([server_binary, "--help"], capture_output=True, text=True, timeout=10)
    if "--node" not in r.stdout:
        pytest.skip(f"{server_binary} has no --node")
    lib = _library()
    if not lib:
        pytest.skip("libmorsim not found: set MORSIM_LIBRARY (ctest does)")
    env = dict(os.environ, PYTHONPATH=BINDINGS, MORSIM_SERVER=server_binary,
               MORSIM_LIBRARY=lib, CYCLONEDDS_URI=_loopback_dds(), PYTHONDONTWRITEBYTECODE="1")
    # A sanitized library in the launcher's interpreter needs its runtimes
    # first (the ASan stage); the interpreter's leaks are not ours.
    runtimes = sanitizer_preload(lib)
    if runtimes:
        env["LD_PRELOAD"] = ":".join(runtimes)
        env["ASAN_OPTIONS"] = "detect_leaks=0:abort_on_error=1"
    return env


class Launch:
    """`python -m morsim cluster ...` with its output in a file."""

    def __init__(self, env, tmp_path, scene, nodes, extra=()):
        self.base = free_block(20 * (len(nodes) - 1) + 11)
        self.nodes = nodes
        self.domain = random.randrange(1, 233)
        self.out_path = tmp_path / "launcher.out"
        self.out = open(self.out_path, "wb")
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "morsim", "cluster", str(scene), "--nodes", ",".join(nodes),
             "--port", str(self.base), "--cluster-domain", str(self.domain), "--", "--fast",
             *extra],
            env=env, stdin=subprocess.DEVNULL, stdout=self.out, stderr=subprocess.STDOUT,
            cwd=str(tmp_path))

    def port(self, i):
        return self.base + 20 * i

    def text(self):
        return self.out_path.read_text(errors="replace")

    def wait_text(self, pattern, timeout=DEADLINE_S):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            m = re.search(pattern, self.text(), re.M)
            if m:
                return m
            assert self.proc.poll() is None, "launcher exited early:\n" + self.text()
            time.sleep(0.1)
        raise AssertionError(f"no {pattern!r} within {timeout} s:\n" + self.text())

    def ask(self, i, line, timeout=DEADLINE_S):
        """The answer to one request on node i's service port, retrying the
        connection until the node listens."""
        deadline = time.monotonic() + timeout
        while True:
            try:
                c = Client(self.port(i), timeout=timeout)
            except OSError:
                if time.monotonic() > deadline:
                    raise
                assert self.proc.poll() is None, "launcher exited early:\n" + self.text()
                time.sleep(0.1)
                continue
            try:
                c.send(line + "\n")
                return c.readline(timeout)
            finally:
                c.close()

    def wait_exit(self, timeout=30.0):
        try:
            return self.proc.wait(timeout)
        except subprocess.TimeoutExpired:
            raise AssertionError("launcher still running:\n" + self.text()) from None

    def close(self):
        if self.proc.poll() is None:
            self.proc.kill()  # its nodes die with it (PR_SET_PDEATHSIG)
            self.proc.wait(10)
        self.out.close()


@pytest.fixture
def launches():
    started = []
    yield started
    for launch in started:
        launch.close()


BUILDER_SCRIPT = """
from morsim.builder import *

ra = ATRV()
ra.translate(0.0, 0.0, 0.0)
ra.set_node("a")
ra.add_service("socket")
rb = ATRV()
rb.translate(4.0, 0.0, 0.0)
rb.set_node("b")
rb.add_service("socket")

env = Environment("empty")
env.set_cluster(nodes=["a", "b"], time="lockstep")
"""


def test_two_nodes_answer_and_one_sigint_stops_both(cluster_env, tmp_path, launches):
    script = tmp_path / "two_nodes.py"
    script.write_text(BUILDER_SCRIPT)
    launch = Launch(cluster_env, tmp_path, script, ["a", "b"])
    launches.append(launch)
    for i in range(2):
        answer = launch.ask(i, f"{i + 1} simulation list_robots")
        assert answer.startswith(f"{i + 1} SUCCESS "), answer
        assert sorted(json.loads(answer.split(" ", 2)[2])) == ["ra", "rb"], answer
    launch.wait_text(r"^\[a\] .*listening on port %d" % launch.port(0))
    launch.wait_text(r"^\[b\] .*listening on port %d" % launch.port(1))
    launch.proc.send_signal(signal.SIGINT)
    assert launch.wait_exit() == 0, launch.text()
    text = launch.text()
    for node in "ab":
        assert re.search(r"^\[%s\] \[morsim\]\[INFO\] stopped by signal" % node, text, re.M), text
    # every line is a node's or the launcher's own
    for line in text.splitlines():
        assert re.match(r"\[(a|b|cluster)\] ", line), line
    assert not ALARMING.search(text), text


JSON_SCENE = {
    "morsim_scene": 1,
    "cluster": {"nodes": ["a", "b"], "rule": "hash"},
    "robots": [{"name": "r%d" % i, "type": "ATRV", "translate": [2.0 * i, 0, 0],
                "services": True} for i in range(4)],
}


def test_a_killed_node_stops_the_other_and_fails(cluster_env, tmp_path, launches):
    scene = tmp_path / "hash.json"
    scene.write_text(json.dumps(JSON_SCENE))
    launch = Launch(cluster_env, tmp_path, scene, ["a", "b"])
    launches.append(launch)
    for i in range(2):
        answer = launch.ask(i, f"{i + 1} simulation list_robots")
        assert answer.startswith(f"{i + 1} SUCCESS "), answer
    pid_b = int(launch.wait_text(r"^\[cluster\] node b: pid (\d+)").group(1))
    os.kill(pid_b, signal.SIGKILL)
    status = launch.wait_exit()
    text = launch.text()
    assert status != 0, text
    assert re.search(r"^\[cluster\] node b killed by SIGKILL: stopping the others", text, re.M), text
    assert re.search(r"^\[a\] \[morsim\]\[INFO\] stopped by signal", text, re.M), text
    # node a's port is closed: it really stopped
    with pytest.raises(OSError):
        socket.create_connection(("127.0.0.1", launch.port(0)), timeout=2).close()


@pytest.mark.parametrize("nodes, needle", [
    ("a,a", "given twice"),
    ("a,b c", "invalid node name"),
    ("a,,b", "invalid node name"),
])
def test_bad_node_lists_are_refused(cluster_env, tmp_path, nodes, needle):
    scene = tmp_path / "s.json"
    scene.write_text(json.dumps(JSON_SCENE))
    r = subprocess.run([sys.executable, "-m", "morsim", "cluster", str(scene), "--nodes", nodes],
                       env=cluster_env, capture_output=True, text=True, timeout=60)
    assert r.returncode == 2, r
    assert needle in r.stderr, r.stderr
    assert "pid" not in r.stdout, r.stdout  # nothing started


@pytest.mark.parametrize("port, needle", [
    ("0", "needs a base port"),
    ("65530", "beyond 65535"),
])
def test_bad_base_ports_are_refused(cluster_env, tmp_path, port, needle):
    scene = tmp_path / "s.json"
    scene.write_text(json.dumps(JSON_SCENE))
    r = subprocess.run([sys.executable, "-m", "morsim", "cluster", str(scene), "--nodes", "a,b",
                        "--port", port], env=cluster_env, capture_output=True, text=True,
                       timeout=60)
    assert r.returncode == 1, r
    assert needle in r.stderr, r.stderr
    assert "pid" not in r.stdout, r.stdout
