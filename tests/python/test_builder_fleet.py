"""The builder's Fleet (not MORSE, doc/fleet-streams.md) writes the scene's
`fleets`, and the library groups the robots: members need no stream of
their own, the fleet's streams get ports after the components'."""

import pytest

import morsim.builder as B
from morsim.world import World
from morsim_testlib import free_port_block, payload

pytestmark = pytest.mark.usefixtures("fresh_scene")


def build(n):
    robots = []
    for i in range(n):
        robot = B.ATRV("r%d" % i)
        robot.translate(x=3.0 * i)
        robot.append(B.Pose("pose"))
        robot.append(B.MotionVW("motion"))
        robots.append(robot)
    return robots


def test_fleet_entries_are_written():
    robots = build(3)
    B.Fleet("swarm", "r*", sensor="pose", actuator="motion", sensor_port=5001)
    B.Fleet("pair", robots[:2], actuator="motion")
    B.Fleet("named", ["r2"], sensor="pose")
    doc = B.Environment("empty").scene()
    assert doc["fleets"] == [
        {"name": "swarm", "robots": "r*", "sensor": "pose", "actuator": "motion",
         "sensor_port": 5001},
        {"name": "pair", "robots": ["r0", "r1"], "actuator": "motion"},
        {"name": "named", "robots": ["r2"], "sensor": "pose"},
    ]
    # No member was given a stream of its own.
    for r in doc["robots"]:
        assert all(c.get("stream") is None for c in r["components"]), r


def test_a_scene_without_fleets_has_no_section():
    build(1)
    assert "fleets" not in B.Environment("empty").scene()


@pytest.mark.parametrize("kwargs, message", [
    ({"name": "a.b", "sensor": "pose"}, "without dots"),
    ({"name": "s"}, "a sensor, an actuator or both"),
    ({"name": "s", "sensor": "r0.pose"}, "short name"),
    ({"name": "s", "sensor": "pose", "actuator_port": 70000}, "0 to 65535"),
])
def test_bad_fleets_are_refused(kwargs, message):
    with pytest.raises(ValueError, match=message):
        B.Fleet(**kwargs)


def test_the_library_serves_the_fleet():
    build(4)
    sp = free_port_block(2)
    ap = sp + 1
    B.Fleet("swarm", sensor="pose", actuator="motion", sensor_port=sp, actuator_port=ap)
    doc = B.Environment("empty").scene()
    with World() as w:
        w.set_service_port(0)
        w.load_scene(doc)
        w.start()
        assert payload(w.request("1 simulation fleet_robots [\"swarm\"]")) == ["r0", "r1", "r2", "r3"]
        fleets = payload(w.request("2 simulation list_fleets"))
        assert fleets["swarm"]["robots"] == 4
        ports = fleets["swarm"]["streams"]
        assert set(ports) == {"swarm.pose", "swarm.motion"}
        assert payload(w.request("3 simulation get_stream_port [\"swarm.motion\"]")) == ports["swarm.motion"]
        assert payload(w.request("4 simulation list_streams")) is None  # MORSE's list: none
