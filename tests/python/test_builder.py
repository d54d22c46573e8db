"""Builder semantics without a server (and without libmorsim: the type
registry is replaced by a fixed one)."""

import json
import math

import pytest

import morsim.builder as B
from morsim import catalogue
from morsim.builder import environment as envmod
from morsim.errors import MorseBuilderError, MorseBuilderUnexportableError, NotSupportedError

REGISTRY = {"ATRV": "robot", "Pose": "sensor", "MotionVW": "actuator", "Waypoint": "actuator",
            "Keyboard": "actuator", "VideoCamera": "sensor", "Morsy": "robot"}


@pytest.fixture(autouse=True)
def fresh_scene():
    B.reset_scene()
    B.use_type_registry(REGISTRY)
    yield
    B.use_type_registry(None)
    B.reset_scene()


def robot_entry(scene, name):
    return next(r for r in scene["robots"] if r["name"] == name)


def comp_entry(scene, fqn):
    for r in scene["robots"]:
        for c in r["components"]:
            if c["name"] == fqn:
                return c
    raise KeyError(fqn)


# ------------------------------------------------------------------ names

def test_names_come_from_variables_and_hierarchy():
    robot = B.ATRV()
    pose = B.Pose()
    robot.append(pose)
    motion = B.MotionVW()
    robot.append(motion)
    assert pose.basename == "pose" and motion.basename == "motion"
    assert robot.name == "ATRV"  # raw name until the Environment exists
    B.Environment("empty")
    assert robot.name == "robot"
    assert pose.name == "robot.pose"
    assert motion.name == "robot.motion"


def test_explicit_names_win_over_variables():
    robot = B.ATRV("mana")
    sensor = B.Pose("my_pose")
    robot.append(sensor)
    other = B.MotionVW()
    other.name = "drive"
    robot.append(other)
    B.Environment("empty")
    assert robot.name == "mana"
    assert sensor.name == "mana.my_pose"
    assert other.name == "mana.drive"


@pytest.mark.parametrize("bad", ["a.b", "robot.pose", "."])
def test_dots_are_rejected(bad):
    with pytest.raises(SyntaxError, match=r"Invalid component name: <%s>\. Dots are not allowed\."
                       % bad.replace(".", r"\.")):
        B.ATRV(bad)
    p = B.Pose()
    with pytest.raises(SyntaxError):
        p.name = bad


def test_clashes_get_numbered_suffixes():
    robot = B.ATRV("robot")
    robot2 = B.ATRV("robot")
    pose = B.Pose()
    robot.append(pose)
    B.Environment("empty")
    assert robot.name == "robot"
    assert robot2.name == "robot_001"
    assert pose.name == "robot.pose"


def test_two_children_with_the_same_variable_name():
    robot = B.ATRV()
    pose = B.Pose()
    robot.append(pose)
    pose = B.Pose()  # rebinds the variable: the second sensor is also "pose"
    robot.append(pose)
    env = B.Environment("empty")
    names = [c["name"] for c in robot_entry(env.scene(), "robot")["components"]]
    assert names == ["robot.pose", "robot.pose_001"]


def test_robots_created_in_a_loop_with_close_context():
    for i in range(3):
        m = B.Morsy()
        m.translate(x=i)
        B.AbstractComponent.close_context()
    env = B.Environment("empty")
    assert [r["name"] for r in env.scene()["robots"]] == ["m", "m_001", "m_002"]
    assert [r["translate"][0] for r in env.scene()["robots"]] == [0.0, 1.0, 2.0]


def test_children_of_loop_robots_do_not_clash():
    for i in range(2):
        m = B.ATRV()
        pose = B.Pose()
        m.append(pose)
        B.AbstractComponent.close_context()
    env = B.Environment("empty")
    fqns = [c["name"] for r in env.scene()["robots"] for c in r["components"]]
    assert fqns == ["m.pose", "m_001.pose"]


def test_names_inside_a_method_use_self_dict():
    class MyRobot:
        def __init__(self):
            self.robot = B.ATRV()
            self.pose = B.Pose()
            self.robot.append(self.pose)

    class MyEnv:  # the shape MORSE's test harness generates
        def setUpEnv(self):
            r = MyRobot()
            robot = r.robot
            env = B.Environment("empty")
            return env

    env = MyEnv().setUpEnv()
    scene = env.scene()
    assert robot_entry(scene, "robot")["components"][0]["name"] == "robot.pose"


def test_renaming_can_be_turned_off():
    robot = B.ATRV()
    B.Environment("empty", component_renaming=False)
    assert robot.name == "ATRV"


def test_unnamed_robot_is_a_clear_error():
    B.ATRV()  # never bound to a variable
    env = B.Environment("empty")
    with pytest.raises(MorseBuilderError, match="has no name"):
        env.scene()


def test_unnamed_component_is_a_clear_error():
    robot = B.ATRV()
    robot.append(B.Pose())  # no variable: keeps its raw name
    env = B.Environment("empty")
    with pytest.raises(MorseBuilderError, match="Pose 'Pose' of robot 'robot' has no name"):
        env.scene()


def test_component_not_attached_to_a_robot_is_an_error():
    robot = B.ATRV()
    pose = B.Pose()
    env = B.Environment("empty")
    with pytest.raises(MorseBuilderError, match="not attached to any robot"):
        env.scene()
    assert robot.name == "robot" and pose.basename == "pose"


def test_runner_names_components_created_after_the_environment():
    env = B.Environment("empty")
    robot = B.ATRV()
    pose = B.Pose()
    robot.append(pose)
    env.name_from_namespace({"robot": robot})
    assert pose.name == "robot.pose"


def test_raw_names_are_blender_like():
    a, b, c = B.Pose(), B.Pose(), B.Pose()
    assert [a.name, b.name, c.name] == ["Pose", "Pose.001", "Pose.002"]


# ------------------------------------------------------------- poses

def test_translate_and_rotate_accumulate():
    robot = B.ATRV()
    robot.translate(1.0, 2.0)
    robot.translate(z=0.5)
    robot.rotate(z=math.pi / 2)
    robot.rotate(z=math.pi / 2)
    env = B.Environment("empty")
    r = robot_entry(env.scene(), "robot")
    assert r["translate"] == [1.0, 2.0, 0.5]
    assert r["rotate"] == [0.0, 0.0, math.pi]


def test_nested_component_pose_is_composed_into_the_robot_frame():
    robot = B.ATRV()
    mount = B.Pose()
    mount.translate(x=1.0)
    mount.rotate(z=math.pi / 2)
    robot.append(mount)
    tip = B.MotionVW()
    tip.translate(x=1.0)
    mount.append(tip)
    env = B.Environment("empty")
    c = comp_entry(env.scene(), "robot.mount.tip")
    assert c["translate"] == pytest.approx([1.0, 1.0, 0.0], abs=1e-12)
    assert c["rotate"] == pytest.approx([0.0, 0.0, math.pi / 2], abs=1e-12)


def test_euler_round_trip():
    from morsim.builder._core import euler_to_matrix, matrix_to_euler

    for angles in ([0.1, 0.2, 0.3], [-1.0, 0.5, 2.5], [math.pi / 16, math.pi / 8, math.pi / 2]):
        assert matrix_to_euler(euler_to_matrix(*angles)) == pytest.approx(angles, abs=1e-12)


def test_camera_rotate_permutes_arguments():
    cam = B.VideoCamera()
    # MORSE's VideoCamera starts pre-rotated to Euler (pi/2, pi, pi/2)
    assert cam.rotation_euler == [math.pi / 2, math.pi, math.pi / 2]
    cam.rotate(x=1.0, y=2.0, z=3.0)
    assert cam.rotation_euler == [math.pi / 2 + 2.0, math.pi + 3.0, math.pi / 2 + 1.0]


# ---------------------------------------------------- properties, streams

def test_properties_frequency_level_and_robot_extras():
    robot = B.ATRV()
    robot.set_mass(25)
    robot.set_friction(0.5)
    motion = B.MotionVW()
    motion.properties(ControlType="Position")
    motion.frequency(30)
    motion.level("default")
    robot.append(motion)
    env = B.Environment("empty")
    scene = env.scene()
    r = robot_entry(scene, "robot")
    assert r["properties"] == {"mass": 25.0, "friction": 0.5}
    c = comp_entry(scene, "robot.motion")
    assert c["properties"] == {"ControlType": "Position"}
    assert c["frequency"] == 30
    assert c["level"] == "default"
    assert motion.property_value("ControlType") == "Position"


def test_streams_services_and_port_hints():
    robot = B.ATRV()
    pose = B.Pose()
    pose.add_stream("socket", port=61001)
    robot.append(pose)
    motion = B.MotionVW()
    motion.add_interface("socket")
    robot.append(motion)
    wp = B.Waypoint()
    wp.add_service("socket")
    robot.append(wp)
    env = B.Environment("empty")
    scene = env.scene()
    assert comp_entry(scene, "robot.pose")["stream"] == {"port": 61001}
    assert comp_entry(scene, "robot.pose")["services"] is False
    assert comp_entry(scene, "robot.motion")["stream"] == {"port": 0}
    assert comp_entry(scene, "robot.motion")["services"] is True
    assert "stream" not in comp_entry(scene, "robot.wp")
    assert comp_entry(scene, "robot.wp")["services"] is True


def test_last_socket_stream_wins():
    robot = B.ATRV()
    pose = B.Pose()
    pose.add_stream("socket", port=61001)
    pose.add_stream("socket", port=61005)
    robot.append(pose)
    env = B.Environment("empty")
    assert comp_entry(env.scene(), "robot.pose")["stream"] == {"port": 61005}


def test_other_middlewares_are_ignored_with_a_warning(caplog):
    robot = B.ATRV()
    pose = B.Pose()
    pose.add_stream("ros", topic="/pose")
    robot.append(pose)
    env = B.Environment("empty")
    assert "stream" not in comp_entry(env.scene(), "robot.pose")
    assert any("'ros' streams are not supported" in r.message for r in caplog.records)


def test_default_interface_applies_at_environment_creation():
    robot = B.ATRV()
    robot.add_default_interface("socket")
    pose = B.Pose()
    pose.add_stream("socket", port=62000)  # an explicit stream is kept
    robot.append(pose)
    motion = B.MotionVW()
    robot.append(motion)
    env = B.Environment("empty")
    scene = env.scene()
    assert comp_entry(scene, "robot.pose") ["stream"] == {"port": 62000}
    assert comp_entry(scene, "robot.pose")["services"] is True
    assert comp_entry(scene, "robot.motion")["stream"] == {"port": 0}
    assert comp_entry(scene, "robot.motion")["services"] is True


def test_unexportable_component_raises():
    kb = B.Keyboard()
    with pytest.raises(MorseBuilderUnexportableError):
        kb.add_stream("socket")
    kb.add_interface("socket")  # services only, as MORSE does


def test_bad_port_hint():
    p = B.Pose()
    with pytest.raises(ValueError):
        p.add_stream("socket", port=70000)


def test_alter_with_a_custom_modifier_class_is_not_supported():
    # alter() itself: tests/python/test_builder_alter.py
    p = B.Pose()
    with pytest.raises(NotSupportedError, match=r"Pose\.alter\('', classpath='my\.Modifier'\)"):
        p.alter("", "my.Modifier")


# --------------------------------------------------- unsupported classes

def test_unsupported_class_raises_at_construction_naming_it():
    with pytest.raises(NotSupportedError, match=r"^GPS is not supported yet by morsim") as e:
        B.GPS()
    assert "Pose" in str(e.value) and "VideoCamera" in str(e.value)
    with pytest.raises(NotSupportedError, match=r"^Pioneer3DX is not supported yet"):
        B.Pioneer3DX()
    with pytest.raises(NotSupportedError, match=r"^Teleport is not supported yet"):
        B.Teleport("tp")


def test_every_catalogue_class_exists():
    for name in list(catalogue.ROBOTS) + catalogue.SENSORS + catalogue.ACTUATORS:
        cls = getattr(B, name)
        assert cls.__name__ == name
    assert issubclass(B.ATRV, B.GroundRobot)
    assert issubclass(B.Pioneer3DX, B.WheeledRobot)
    assert issubclass(B.Pose, B.SensorCreator)
    assert issubclass(B.Waypoint, B.ActuatorCreator)


def test_star_import_exports_math_and_classes():
    ns = {}
    exec("from morsim.builder import *", ns)
    for name in ("math", "ATRV", "Pose", "MotionVW", "Waypoint", "Environment",
                 "TimeStrategies", "PassiveObject", "Zone", "Robot"):
        assert name in ns, name
    ns2 = {}
    exec("from morsim.builder.sensors import *\nfrom morsim.builder.actuators import *\n"
         "from morsim.builder.robots import *\nfrom morsim.builder.blenderobjects import *", ns2)
    assert {"Pose", "MotionVW", "ATRV", "Cube"} <= set(ns2)


def test_custom_robot_class_needs_a_catalogue_base():
    with pytest.raises(NotSupportedError, match="use a catalogue robot class"):
        B.Robot("my_robot.blend")

    class MyATRV(B.ATRV):
        pass

    bot = MyATRV()
    B.Environment("empty")
    assert bot.name == "bot" and bot._morsim_type == "ATRV"


# ---------------------------------------------------------- environment

def test_environment_options():
    robot = B.ATRV()
    env = B.Environment("indoors-1/boxes", fastmode=True)
    env.set_time_strategy(B.TimeStrategies.FixedSimulationStep)
    env.simulator_frequency(120)
    env.set_time_scale(accelerate_by=2)
    env.use_relative_time(True)
    env.configure_stream_manager("socket", time_sync=True, sync_port=6123)
    env.properties(longitude=43.6, latitude=1.43, altitude=135.0)
    env.set_gravity(3.7)
    env.set_camera_location([1, 2, 3])  # the CameraFP (the camarafp services)
    env.show_framerate(True)
    env.add_service("socket")
    e = env.scene()["environment"]
    assert e == {"name": "indoors-1/boxes", "time_strategy": "fast", "tick_rate": 120,
                 "time_scale": 2.0, "relative_time": True, "time_sync": True, "sync_port": 6123,
                 "gravity": 3.7, "camera": {"location": [1.0, 2.0, 3.0]},
                 "properties": {"longitude": 43.6, "latitude": 1.43, "altitude": 135.0}}
    assert robot.name == "robot"


def test_camera_options_place_the_camerafp(caplog):
    env = B.Environment("empty")
    env.set_camera_rotation((1.3300, 0, 0.7854))
    env.set_camera_clip(clip_end=250)
    env.set_camera_focal_length(35)
    env.place_camera([10, -10, 3])  # MORSE's deprecated name, with its warning
    assert "deprecated" in caplog.text
    assert env.scene()["environment"]["camera"] == {
        "rotation": [1.33, 0.0, 0.7854], "clip_start": 0.1, "clip_end": 250.0,
        "focal_length": 35.0, "location": [10.0, -10.0, 3.0]}
    with pytest.raises(TypeError):
        env.set_camera_location([1, 2])
    with pytest.raises(TypeError):
        env.set_camera_rotation("abc")


def test_time_scale_needs_exactly_one_factor():
    env = B.Environment("empty")
    with pytest.raises(ValueError):
        env.set_time_scale()
    with pytest.raises(ValueError):
        env.set_time_scale(slowdown_by=2, accelerate_by=2)
    env.set_time_scale(slowdown_by=4)
    assert env.scene()["environment"]["time_scale"] == 0.25


def test_bad_time_strategy():
    env = B.Environment("empty")
    with pytest.raises(ValueError):
        env.set_time_strategy(7)
    env.set_time_strategy(B.TimeStrategies.BestEffort)
    assert env.scene()["environment"]["time_strategy"] == "realtime"


def test_auto_tune_raises_tick_rate_to_the_fastest_component():
    robot = B.ATRV()
    pose = B.Pose()
    pose.frequency(100)
    robot.append(pose)
    env = B.Environment("empty")
    assert env.scene()["environment"]["tick_rate"] == 100
    B.reset_scene()
    robot = B.ATRV()
    pose = B.Pose()
    pose.frequency(100)
    robot.append(pose)
    env = B.Environment("empty", auto_tune_time=False)
    assert "tick_rate" not in env.scene()["environment"]


def test_viewer_options_log_one_line_each(caplog):
    import logging

    caplog.set_level(logging.INFO, logger="morsim.builder")
    env = B.Environment("empty")
    env.set_camera_speed(1.0)
    env.set_camera_speed(3.0)
    env.set_horizon_color((0, 0, 0))
    msgs = [r.message for r in caplog.records if "viewer option" in r.message]
    assert len(msgs) == 2


def test_passive_objects_and_zones_are_not_robots():
    robot = B.ATRV()
    box = B.PassiveObject("props/objects", "BlackVideotape")
    box.translate(1, 1, 0)
    zone = B.Zone(type="Charging")
    zone.size = [2.0, 2.0, 1.0]
    env = B.Environment("empty")
    scene = env.scene()
    assert [r["name"] for r in scene["robots"]] == ["robot"]
    assert zone.size == [2.0, 2.0, 1.0]
    assert box.name == "box"  # named after its variable, as in MORSE
    # written in sections of their own (tests/python/test_builder_passive.py)
    assert [o["name"] for o in scene["objects"]] == ["box"]
    assert scene["zones"][0]["type"] == "Charging"


# ------------------------------------------------------- scene documents

def test_scene_document_shape_and_json_round_trip(tmp_path):
    robot = B.ATRV()
    robot.translate(x=1.5)
    pose = B.Pose()
    pose.add_stream("socket", port=61234)
    robot.append(pose)
    motion = B.MotionVW()
    motion.add_interface("socket")
    robot.append(motion)
    robot2 = B.ATRV()
    robot2.translate(x=-3.0)
    wp = B.Waypoint()
    wp.add_interface("socket")
    robot2.append(wp)
    env = B.Environment("empty")
    env.use_relative_time(True)
    scene = env.scene()
    assert scene["morsim_scene"] == 1
    assert [r["name"] for r in scene["robots"]] == ["robot", "robot2"]
    assert [c["name"] for c in scene["robots"][0]["components"]] == ["robot.pose", "robot.motion"]
    assert scene["robots"][1]["components"][0]["type"] == "Waypoint"
    path = tmp_path / "scene.json"
    env.save_scene(str(path))
    assert envmod.load_scene_file(str(path)) == scene
    env.save(str(tmp_path / "via_save.json"))
    assert json.loads((tmp_path / "via_save.json").read_text()) == scene
    # only documented keys (doc/scene-format.md) are emitted
    allowed_env = {"name", "time_strategy", "tick_rate", "time_scale", "relative_time",
                   "gravity", "time_sync", "sync_port", "properties"}
    allowed_robot = {"name", "type", "translate", "rotate", "pose", "properties", "services",
                     "components"}
    allowed_comp = {"name", "type", "pose", "translate", "rotate", "frequency", "level",
                    "properties", "stream", "services"}
    assert set(scene) == {"morsim_scene", "environment", "robots"}
    assert set(scene["environment"]) <= allowed_env
    for r in scene["robots"]:
        assert set(r) <= allowed_robot
        for c in r["components"]:
            assert set(c) <= allowed_comp


def test_load_scene_file_rejects_other_json(tmp_path):
    p = tmp_path / "x.json"
    p.write_text("{\"robots\": []}")
    with pytest.raises(MorseBuilderError):
        envmod.load_scene_file(str(p))


def test_export_command_writes_the_scene(tmp_path, monkeypatch):
    from morsim import cli

    script = tmp_path / "scene.py"
    script.write_text(
        "from morsim.builder import *\n"
        "robot = ATRV()\n"
        "pose = Pose()\n"
        "pose.add_stream('socket')\n"
        "robot.append(pose)\n"
        "env = Environment('empty')\n")
    out = tmp_path / "scene.json"
    assert cli.main(["export", str(script), "-o", str(out)]) == 0
    scene = json.loads(out.read_text())
    assert scene["robots"][0]["components"][0]["name"] == "robot.pose"
