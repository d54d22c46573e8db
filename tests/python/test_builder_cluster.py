"""The builder's cluster calls (not MORSE; doc/cluster.md): robot.set_node()
writes the robot's `"node"`, env.set_cluster() the scene's `"cluster"`
block; the library loads both, runs the scene whole in a world that is not
a node, and gives every robot its owner in one that is (World.robot_node).
Also `morsim run`'s cluster options, which reach the world after the
scene."""

import json
import random
import signal
import time

import pytest

import morsim.builder as B
from morsim_testlib import payload, run_script

pytestmark = pytest.mark.usefixtures("fresh_scene")

SCRIPT = """
from morsim.builder import *

west = ATRV()
west.translate(-1.0, 0.0, 0.0)
east = ATRV()
east.translate(7.0, 0.0, 0.0)
pinned = ATRV()
pinned.translate(7.0, 3.0, 0.0)
pinned.set_node("a")
pose = Pose()
pinned.append(pose)
pose.add_service("socket")

env = Environment('empty', fastmode=True)
env.set_cluster(nodes=["a", "b"], rule="grid", cell=5.0, time="free", skew=3, lease=2.0,
                domain=17)
"""


def test_set_node_and_set_cluster_write_the_scene():
    doc = run_script(SCRIPT, "cluster.py")
    robots = {r["name"]: r for r in doc["robots"]}
    assert robots["pinned"]["node"] == "a"
    assert "node" not in robots["west"] and "node" not in robots["east"]
    assert doc["cluster"] == {"nodes": ["a", "b"], "rule": "grid", "cell": 5.0, "time": "free",
                              "skew": 3, "lease": 2.0, "domain": 17}


def test_no_cluster_block_without_set_cluster():
    r = B.ATRV("solo")
    r.set_node("n1")
    doc = B.Environment("empty").scene()
    assert "cluster" not in doc
    assert doc["robots"][0]["node"] == "n1"


@pytest.mark.parametrize("bad", ["", "a.b", "a b", "x" * 32, "n\u00e9"])
def test_set_node_refuses_bad_names(bad):
    r = B.ATRV("r")
    with pytest.raises(ValueError, match="node name"):
        r.set_node(bad)


@pytest.mark.parametrize("kwargs, needle", [
    ({"nodes": ["a", "a"]}, "twice"),
    ({"nodes": ["a", "b c"]}, "invalid node name"),
    ({"rule": "hash"}, "needs nodes"),
    ({"nodes": ["a"], "rule": "stripes"}, "'hash' or 'grid'"),
    ({"nodes": ["a"], "rule": "grid"}, "needs cell"),
    ({"nodes": ["a"], "rule": "hash", "cell": 2.0}, "cell is for rule='grid'"),
    ({"time": "sometimes"}, "'lockstep' or 'free'"),
    ({"time": "lockstep", "skew": 4}, "skew is for time='free'"),
])
def test_set_cluster_refuses(kwargs, needle):
    env = B.Environment("empty")
    with pytest.raises(ValueError, match=needle):
        env.set_cluster(**kwargs)


def test_set_cluster_takes_a_comma_string_and_replaces():
    env = B.Environment("empty")
    env.set_cluster(nodes="a,b,c", rule="hash")
    env.set_cluster(nodes="a,b", time="lockstep")
    assert env.scene()["cluster"] == {"nodes": ["a", "b"], "time": "lockstep"}


def test_a_world_that_is_not_a_node_runs_the_whole_scene(world):
    doc = run_script(SCRIPT, "cluster.py")
    world.load_scene(json.dumps(doc))
    world.start()
    assert world.robot_node("west") == ""
    assert world.robot("pinned").node == ""
    world.step(2)
    assert payload(world.request("1 pinned.pose get_local_data"))["x"] == pytest.approx(7.0)


def _loopback_dds(monkeypatch):
    """Cyclone DDS on 127.0.0.1 only, no multicast (a world that is a node
    starts a DDS participant; nothing here meets another test's)."""
    monkeypatch.setenv("CYCLONEDDS_URI", (
        '<CycloneDDS xmlns="https://cdds.io/config"><Domain Id="any"><General>'
        '<Interfaces><NetworkInterface address="127.0.0.1"/></Interfaces>'
        '<AllowMulticast>false</AllowMulticast></General><Discovery>'
        '<ParticipantIndex>auto</ParticipantIndex><Peers><Peer address="127.0.0.1"/></Peers>'
        '</Discovery></Domain></CycloneDDS>'))


def test_a_node_knows_every_robot_owner(world, monkeypatch):
    """Grid stripes 5 m wide: west (x = -1) is in stripe -1 -> b, east
    (x = 7) in stripe 1 -> b; pinned is a's whatever its stripe."""
    _loopback_dds(monkeypatch)
    doc = run_script(SCRIPT, "cluster.py")
    doc["cluster"]["domain"] = random.randrange(1, 233)
    world.load_scene(json.dumps(doc))
    world.set_cluster_node("a")
    world.start()
    assert world.robot_node("west") == "b"
    assert world.robot_node("east") == "b"
    assert world.robot_node("pinned") == "a"
    from morsim.errors import NotFoundError

    with pytest.raises(NotFoundError, match="no robot 'pinned.pose'"):
        world.robot_node("pinned.pose")


def test_robot_node_before_start_is_a_state_error(world):
    from morsim.errors import StateError

    world.add_robot("ATRV", "r")
    world.set_robot_node("r", "a")
    with pytest.raises(StateError, match="before the world starts"):
        world.robot_node("r")


def test_world_cluster_setters_check_their_input(world):
    from morsim.errors import InvalidArgumentError, RangeError

    with pytest.raises(InvalidArgumentError, match="invalid node name"):
        world.set_cluster_node("a b")
    with pytest.raises(RangeError, match="0 to 232"):
        world.set_cluster_domain(400)
    with pytest.raises(RangeError, match="1 to 100000"):
        world.set_cluster_time("free", 0)
    with pytest.raises(ValueError, match="'lockstep' or 'free'"):
        world.set_cluster_time("often")
    with pytest.raises(RangeError, match="0.1 to 60"):
        world.set_cluster_lease(0.0)
    with pytest.raises(InvalidArgumentError, match="comma-separated"):
        world.set_cluster_interfaces("eth0,,eth1")
    with pytest.raises(InvalidArgumentError, match="given twice"):
        world.set_cluster_rule(["a", "a"], "hash")
    world.set_cluster_interfaces(["lo", "127.0.0.1"])
    world.set_cluster_rule(["a", "b"], "grid", 2.5)
    world.set_cluster_time("free", 9)
    world.set_cluster_lease(0.5)
    world.set_cluster_domain(3)
    world.set_cluster_node("a")
    world.set_cluster_node(None)


OVERRIDDEN = """
from morsim.builder import *

ra = ATRV()
ra.set_node("a")
rb = ATRV()
rb.set_node("b")
env = Environment('empty', fastmode=True)
env.set_cluster(nodes=["a", "b"], time="lockstep", domain=17)
"""


def test_morsim_run_applies_the_cluster_options(morsim_run, tmp_path):
    """`morsim run --node b --cluster-domain D --cluster-time free:2` over a
    scene that says lockstep on domain 17: the options win (the node's log
    line names its node, domain and time)."""
    script = tmp_path / "scene.py"
    script.write_text(OVERRIDDEN)
    uri = ('<CycloneDDS xmlns="https://cdds.io/config"><Domain Id="any"><General>'
           '<Interfaces><NetworkInterface address="127.0.0.1"/></Interfaces>'
           '<AllowMulticast>false</AllowMulticast></General></Domain></CycloneDDS>')
    domain = random.choice([d for d in range(1, 233) if d != 17])
    run = morsim_run(str(script), ["--port", "0", "--node", "b", "--cluster-domain", str(domain),
                                   "--cluster-time", "free:2", "--cluster-lease", "0.5"],
                     env={"CYCLONEDDS_URI": uri})
    run.started(timeout=60)
    want = "cluster: node b of 2 on DDS domain %d, free time" % domain
    deadline = time.monotonic() + 30
    while not any(want in line for line in run.stderr_lines):
        assert time.monotonic() < deadline, "no %r in:\n%s" % (want, "\n".join(run.stderr_lines))
        time.sleep(0.1)
    run.proc.send_signal(signal.SIGINT)
    assert run.wait() == 0


@pytest.mark.parametrize("args, needle", [
    (["--cluster-time", "free:0"], "lockstep, free or free:K"),
    (["--cluster-time", "sometimes"], "lockstep, free or free:K"),
    (["--cluster-domain", "500"], "0 to 232"),
])
def test_morsim_run_refuses_bad_cluster_options(morsim_run, tmp_path, args, needle):
    script = tmp_path / "scene.py"
    script.write_text(OVERRIDDEN)
    run = morsim_run(str(script), ["--port", "0", *args])
    assert run.wait() == 2
    assert needle in "\n".join(run.output()[1])


MULTINODE = """
from morsim.builder import *

dala1 = ATRV()
dala2 = ATRV()
dala3 = ATRV()
dala3.set_node("nodeC")

env = Environment('empty')
env.configure_multinode(protocol='socket', server_address='localhost', server_port='65000',
                        distribution={"nodeA": [dala1.name], "nodeB": [dala2.name, dala3.name]})
"""


def test_configure_multinode_distribution_gives_the_nodes():
    """MORSE's distribution: the nodes in order, each listed robot's node; a
    robot's own set_node() wins."""
    doc = run_script(MULTINODE, "multinode.py")
    robots = {r["name"]: r for r in doc["robots"]}
    assert doc["cluster"] == {"nodes": ["nodeA", "nodeB"]}
    assert robots["dala1"]["node"] == "nodeA"
    assert robots["dala2"]["node"] == "nodeB"
    assert robots["dala3"]["node"] == "nodeC"


def test_configure_multinode_naming_an_unknown_robot_fails():
    B.ATRV("dala1")
    env = B.Environment("empty")
    env.configure_multinode(distribution={"nodeA": ["dala9"]})
    with pytest.raises(B.MorseBuilderError, match="'dala9', which is not a robot"):
        env.scene()


def test_configure_multinode_without_distribution_changes_nothing():
    B.ATRV("dala1")
    env = B.Environment("empty")
    env.configure_multinode()
    assert "cluster" not in env.scene()
