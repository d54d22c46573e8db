"""Passive objects, zones and environments as data, over real sockets
(issue 10: "Static and passive objects", "Environments as data").

The world runs in lockstep, so what a robot does in a number of ticks is
exact; every answer is MORSE's (reference §3.1).
"""

import json
import os
import subprocess

import pytest

from conftest import HOST, component, free_ports, scene

RATE = 60


def ticks(seconds):
    return round(seconds * RATE)


def scene_objects(world):
    return world.svc.call_ok("so", "simulation", "get_scene_objects")


def position(world, name):
    return scene_objects(world)[name][1]


@pytest.fixture
def world(start_server):
    """An ATRV `robot` at the origin with a Pose and a MotionVW; a 2 kg
    crate (0.6 m cube) 1.5 m ahead of it, a static pillar far away, a zone;
    stepped by a lockstep client."""
    s = scene([component("robot.pose", "Pose"), component("robot.motion", "MotionVW")],
              environment={"tick_rate": RATE, "relative_time": True})
    s["objects"] = [
        {"name": "crate", "shape": "box", "size": [0.6, 0.6, 0.6], "mass": 2.0,
         "translate": [1.5, 0.0, 0.3], "properties": {"Object": True, "Label": "crate"}},
        {"name": "pillar", "shape": "cylinder", "radius": 0.3, "length": 2.0,
         "translate": [0.0, 20.0, 1.0]},
    ]
    s["zones"] = [{"name": "dock", "type": "Charging", "size": [2, 2, 2], "translate": [5, 5, 1]}]
    srv = start_server(s, sync=True)
    srv.sync = srv.lockstep()
    srv.svc = srv.client()
    return srv


def test_get_scene_objects_lists_passive_objects_and_zones(world):
    objs = scene_objects(world)
    assert set(objs) == {"robot", "crate", "pillar", "dock"}
    children, pos, quat = objs["crate"]
    assert children == {}
    # (the world may have run a few ticks before the lockstep client came)
    assert pos == pytest.approx([1.5, 0.0, 0.3], abs=1e-3)
    assert quat == pytest.approx([0, 0, 0, 1], abs=1e-3)
    assert objs["dock"][1] == pytest.approx([5, 5, 1])
    assert set(objs["robot"][0]) == {"robot.pose", "robot.motion"}


def test_a_driven_robot_pushes_a_box_and_reset_puts_it_back(world):
    world.sync.step(ticks(0.5))  # everything settles
    x0 = position(world, "crate")[0]
    assert x0 == pytest.approx(1.5, abs=0.01)
    world.svc.call_ok("v", "robot.motion", "set_speed", [1.0, 0.0])
    world.sync.step(ticks(3.0))
    robot_x = position(world, "robot")[0]
    crate = position(world, "crate")
    # the ATRV (1.14 m long) drove about 3 m: the crate went ahead of it
    assert robot_x > 2.0
    assert crate[0] > x0 + 1.0, f"the crate did not move: {crate}"
    assert crate[0] > robot_x, "the crate should be in front of the robot"
    world.svc.call_ok("s", "robot.motion", "set_speed", [0.0, 0.0])
    assert world.svc.call_ok("r", "simulation", "reset_objects") == \
        "Objects restored to initial position"
    assert position(world, "crate") == pytest.approx([1.5, 0.0, 0.3], abs=1e-9)
    assert position(world, "robot") == pytest.approx([0.0, 0.0, 0.1], abs=1e-9)


def test_set_object_position_moves_a_passive_object(world):
    assert world.svc.call("m", "simulation", "set_object_position",
                          ["pillar", [4, 20, 1], [0, 0, 0.5]]) == "m SUCCESS"
    children, pos, quat = scene_objects(world)["pillar"]
    assert pos == pytest.approx([4, 20, 1])
    assert quat[2] == pytest.approx(0.24740396, abs=1e-6)  # sin(0.25): yaw 0.5
    assert world.svc.call("v", "simulation", "set_object_visibility",
                          ["crate", False, True]) == "v SUCCESS"
    assert world.svc.call("d", "simulation", "set_object_dynamics", ["crate", True]) == \
        "d SUCCESS true"
    assert world.svc.call("n", "simulation", "set_object_position", ["nothing", [0, 0, 0]]) == \
        "n FAILED \"Object 'nothing' does not appear in the scene.\""


def test_set_object_dynamics_off_holds_a_dynamic_box(world):
    world.svc.call_ok("p", "simulation", "set_object_position", ["crate", [1.5, 0, 2.0]])
    assert world.svc.call("d", "simulation", "set_object_dynamics", ["crate", False]) == \
        "d SUCCESS"
    world.sync.step(ticks(1.0))
    assert position(world, "crate")[2] == pytest.approx(2.0, abs=1e-9)
    world.svc.call_ok("d2", "simulation", "set_object_dynamics", ["crate", True])
    world.sync.step(ticks(1.5))
    assert position(world, "crate")[2] == pytest.approx(0.3, abs=0.01)


def test_set_object_position_on_a_component_moves_only_the_component(world):
    world.sync.step(1)
    before = world.svc.call_ok("p0", "robot.pose", "get_local_data")
    robot_before = position(world, "robot")
    assert world.svc.call("m", "simulation", "set_object_position",
                          ["robot.pose", [2.0, 3.0, 1.0]]) == "m SUCCESS"
    world.sync.step(1)
    after = world.svc.call_ok("p1", "robot.pose", "get_local_data")
    # (the robot under it settles by micrometres in a tick)
    assert (after["x"], after["y"], after["z"]) == pytest.approx((2.0, 3.0, 1.0), abs=1e-4)
    assert (before["x"], before["y"]) == pytest.approx((0.0, 0.0), abs=1e-3)
    robot_after = position(world, "robot")
    assert robot_after == pytest.approx(robot_before, abs=1e-4)
    # the motion component stayed where it was on the robot
    motion = scene_objects(world)["robot"][0]["robot.motion"][1]
    assert motion == pytest.approx(robot_after, abs=1e-9)


def test_indoors_boxes_has_its_three_boxes(start_server):
    s = scene([component("robot.pose", "Pose")],
              environment={"name": "indoors-1/boxes", "relative_time": True})
    srv = start_server(s, sync=True)
    sync = srv.lockstep()
    svc = srv.client()
    assert svc.call_ok("d", "simulation", "details")["environment"] == "indoors-1/boxes"
    sync.step(ticks(2.0))  # the boxes fall the few centimetres onto the ground
    objs = svc.call_ok("o", "simulation", "get_scene_objects")
    expected = {"BlueBox": (-3.5, -3.0), "GreenBox": (-6.5, 6.0), "RedBox": (-7.5, 0.0)}
    for name, (x, y) in expected.items():
        assert objs[name][1] == pytest.approx([x, y, 0.9], abs=0.01), name
    assert {"Plane", "Plane.001"} <= set(objs)
    assert "has no geometry" not in srv.log()


def test_morse_environments_without_data_start_with_one_warning(start_server):
    """MORSE's laas/grande_salle.blend does not read: the empty ground."""
    s = scene([component("robot.pose", "Pose")], environment={"name": "laas/grande_salle"})
    srv = start_server(s)
    svc = srv.client()
    assert svc.call_ok("d", "simulation", "details")["environment"] == "laas/grande_salle"
    assert srv.log().count("has no geometry in morsim yet") == 1


def test_an_environment_morse_never_shipped_is_an_error(server_binary, tmp_path):
    path = tmp_path / "scene.json"
    path.write_text(json.dumps({"morsim_scene": 1, "environment": {"name": "indoors-1/mansion"}}))
    port = free_ports(1)[0]
    proc = subprocess.run([server_binary, "--bind", HOST, "--port", str(port), "--scene", str(path)],
                          stdin=subprocess.DEVNULL, capture_output=True, timeout=20)
    assert proc.returncode != 0
    assert b"Environment 'indoors-1/mansion' not found" in proc.stderr
