"""The ctypes layer: the prototype table against the header, errors,
World objects and the registry (the last ones need libmorsim)."""

import json
import os
import re
import socket

import pytest

from morsim_testlib import REPO
from morsim import _lib, catalogue, errors

HEADER = os.path.join(REPO, "include", "morsim", "morsim.h")


def header_functions():
    text = open(HEADER).read()
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    return set(re.findall(r"MORSIM_EXTERN[^;(]*?\b(morsim_\w+)\s*\(", text))


def test_prototype_table_covers_the_header_exactly():
    assert header_functions() == set(_lib.PROTOTYPES)


def test_every_header_error_name_has_an_exception_class():
    text = open(HEADER).read()
    names = re.findall(r"XX\((E[A-Z]+), -\d+,", text)
    assert names
    for n in names:
        assert errors.error_class("MORSIM_" + n) is not errors.MorsimError, n


def test_library_not_found_is_a_clear_error(monkeypatch, tmp_path):
    monkeypatch.setenv("MORSIM_LIBRARY", str(tmp_path / "nope.so"))
    _lib._reset_for_tests()
    try:
        with pytest.raises(errors.LibraryNotFoundError, match="nope.so"):
            _lib.load()
    finally:
        _lib._reset_for_tests()


# ------------------------------------------------------------ with the library

@pytest.fixture
def lib(libmorsim):
    return _lib.load()


@pytest.fixture
def world(lib):
    from morsim.world import World

    w = World()
    yield w
    w.close()


def test_version_matches_the_bindings(lib):
    assert lib.version()[:2] == _lib.BINDINGS_VERSION[:2]
    assert lib.missing == []


def test_registered_types_are_in_morse_catalogue(lib):
    types = lib.registered_types()
    assert ("ATRV", "robot") in types
    assert ("Pose", "sensor") in types
    assert ("MotionVW", "actuator") in types
    for name, kind in types:
        assert catalogue.kind_of(name) == kind, (name, kind)


def test_negative_codes_become_exceptions_with_errmsg(world):
    with pytest.raises(errors.RangeError) as e:
        world.set_tick_rate(-1)
    assert e.value.name == "MORSIM_ERANGE" and e.value.code < 0
    assert e.value.function == "morsim_world_set_tick_rate"
    assert e.value.detail  # the world's message
    with pytest.raises(errors.UnknownTypeError):
        world.add_robot("NoSuchRobot", "r")
    with pytest.raises(errors.MorsimError):
        world.add_component("Pose", "ghost.pose")  # no robot "ghost"


def test_memory_budget_and_unthrottled_strategy(world):
    with pytest.raises(errors.RangeError) as e:
        world.set_memory_budget(1000)
    assert "memory budget" in e.value.detail
    world.set_memory_budget(64 << 20)
    world.set_time_strategy("unthrottled")
    world.set_service_port(0)  # any free port, never MORSE's 4000
    world.start()
    assert world.request("m time mode") == 'm SUCCESS "Fixed Simulation Step"\n'


def test_load_scene_rejects_unknown_keys_naming_them(world):
    scene = {"morsim_scene": 1, "robots": [{"name": "r", "type": "ATRV", "colour": "red"}]}
    with pytest.raises(errors.MorsimError) as e:
        world.load_scene(scene)
    assert "colour" in str(e.value)


def test_world_in_process_step_request_and_data(world):
    world.load_scene({"morsim_scene": 1, "environment": {"relative_time": True},
                      "robots": [{"name": "robot", "type": "ATRV", "components": [
                          {"name": "robot.pose", "type": "Pose", "services": True}]}]})
    world.set_service_port(0)
    world.start()
    assert 0 < world.service_port < 65536
    world.step(60)
    assert world.tick_count == 60
    assert world.time == pytest.approx(1.0)
    answer = world.request("7 simulation list_robots []")
    assert answer.startswith("7 SUCCESS") and '"robot"' in answer
    data = world.get_data("robot.pose")
    assert data["z"] == pytest.approx(0.10, abs=0.05)
    pose = world.robot("robot").pose
    assert pose.z == pytest.approx(0.10, abs=0.05)


def test_entities_keep_their_world_alive(lib):
    import gc

    from morsim.world import World

    w = World()
    w.load_scene({"morsim_scene": 1, "robots": [{"name": "robot", "type": "ATRV"}]})
    w.set_service_port(0)
    w.start()
    robot = w.robot("robot")
    del w
    gc.collect()
    assert robot.pose.z == pytest.approx(0.10, abs=0.05)
    robot.world.close()
    robot.world.close()  # idempotent
    with pytest.raises(ValueError):
        robot.pose


def test_builder_scene_round_trips_through_the_library(lib, tmp_path, ports):
    """The builder's JSON, saved to a file and loaded by the library, gives
    the same names, types, streams and port hints."""
    import morsim.builder as B

    B.reset_scene()
    robot = B.ATRV()
    robot.translate(x=2.0)
    pose = B.Pose()
    pose.add_stream("socket", port=ports + 1)
    robot.append(pose)
    motion = B.MotionVW()
    motion.add_interface("socket", port=ports + 2)
    robot.append(motion)
    env = B.Environment("empty")
    path = tmp_path / "scene.json"
    env.save_scene(str(path))
    B.reset_scene()

    from morsim.world import World

    with World() as w:
        w.load_scene_file(str(path))
        w.set_service_port(0)
        w.start()
        assert w.stream_port("robot.pose") == ports + 1
        assert w.stream_port("robot.motion") == ports + 2
        assert w.get_pose("robot").x == pytest.approx(2.0)
        details = json.loads(w.request("1 simulation details").split(" ", 2)[2])
    comps = details["robots"][0]["components"]
    assert details["robots"][0]["name"] == "robot"
    assert comps["robot.pose"]["type"] == "Pose"
    assert comps["robot.pose"]["stream_interfaces"][0][1] == "OUT"
    assert comps["robot.motion"]["stream_interfaces"][0][1] == "IN"
    assert "set_speed" in comps["robot.motion"]["services"]
    assert "services" not in comps["robot.pose"]


def test_builder_robot_properties_reach_the_library(lib, tmp_path):
    """robot.properties(Obstacle=True) is a free game property the library
    keeps (MORSE's get_properties does not list it); GroundRobot and
    set_mass() are the robot's declared properties."""
    import morsim.builder as B

    B.reset_scene()
    robot = B.ATRV()
    robot.properties(Obstacle=True, Catch_me="yes", GroundRobot=False)
    robot.set_mass(30)
    pose = B.Pose()
    pose.properties(Label="front")
    robot.append(pose)
    robot.add_service("socket")
    env = B.Environment("empty")
    path = tmp_path / "scene.json"
    env.save_scene(str(path))
    B.reset_scene()

    from morsim.world import World

    with World() as w:
        w.load_scene_file(str(path))
        w.set_service_port(0)
        w.start()
        assert w.robot("robot").game_property("Obstacle") is True
        assert w.robot("robot").game_property("Catch_me") == "yes"
        assert w.robot("robot.pose").game_property("Label") == "front"
        with pytest.raises(errors.NoPropertyError):
            w.robot("robot").game_property("GroundRobot")  # declared, not free
        props = json.loads(w.request("1 robot get_properties").split(" ", 2)[2])["properties"]
    assert list(props) == ["NoGravity", "GroundRobot"]
    assert props["GroundRobot"][:2] == [False, "bool"]


def test_busy_service_ports_raise_port_error(lib, ports):
    from morsim.world import World

    held = []
    try:
        for p in range(ports, ports + 11):
            s = socket.socket()
            s.bind(("127.0.0.1", p))
            s.listen(1)
            held.append(s)
        with World() as w:
            w.load_scene({"morsim_scene": 1, "robots": [{"name": "r", "type": "ATRV"}]})
            w.set_service_port(ports)
            with pytest.raises(errors.PortError) as e:
                w.start()
            assert str(ports) in str(e.value)
    finally:
        for s in held:
            s.close()


def test_log_callback_receives_library_lines(world):
    got = []
    world.set_log_callback(lambda level, msg: got.append((level, msg)))
    world.set_log_level("debug")
    world.load_scene({"morsim_scene": 1, "robots": [{"name": "r", "type": "ATRV"}]})
    world.set_service_port(0)
    world.start()
    assert any("listening on port %d" % world.service_port in m for _, m in got), got
    assert all(isinstance(lvl, int) and 0 <= lvl <= 3 for lvl, _ in got)
    world.set_log_callback(None)


def test_run_in_a_thread_and_stop_async(world):
    import threading

    world.load_scene({"morsim_scene": 1, "robots": [{"name": "r", "type": "ATRV"}]})
    world.set_service_port(0)
    world.start()
    port = world.service_port
    t = threading.Thread(target=world.run, daemon=True)
    t.start()
    with socket.create_connection(("127.0.0.1", port), timeout=10) as s:
        s.sendall(b"1 simulation list_robots\n")
        assert s.recv(4096) == b'1 SUCCESS ["r"]\n'
    world.stop_async()
    t.join(10)
    assert not t.is_alive()
    assert world.tick_count > 0 and not world.quit_requested


def test_same_seed_same_trajectory(lib):
    """World.set_seed binds morsim_world_set_seed: the same scene, seed and
    inputs give bit-identical poses."""
    from morsim.world import World

    def trajectory(seed):
        with World() as w:
            w.set_seed(seed)
            w.load_scene({"morsim_scene": 1, "robots": [{"name": "robot", "type": "ATRV",
                          "components": [{"name": "robot.motion", "type": "MotionVW",
                                          "services": True}]}]})
            w.set_service_port(0)
            w.start()
            assert w.request("1 robot.motion set_speed [1.0, 0.5]") == "1 SUCCESS\n"
            w.step(120)
            return w.get_pose("robot").as_dict()

    a, b = trajectory(7), trajectory(7)
    assert a == b
    assert a["x"] > 0.5
