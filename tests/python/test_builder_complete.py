"""Builder completeness (issue 10): names of robots and components built
inside functions and classes as MORSE's builder resolves them,
Environment.add_interface, free game properties, make_ghost/make_external.

The scripts are written the way MORSE scripts are; MORSE's rules
(src/morse/builder/abstractcomponent.py, environment.py):

* ``append`` names the child after a variable of its caller, looking at
  ``self.__dict__`` first when the caller is a method;
* ``close_context`` and the Environment name the components never appended
  (the robots) after the caller's *local* variables, with ``obj.name = var``;
* the Environment's frame is the caller of the outermost ``__init__`` on the
  stack (so a subclass of Environment names the script's robots).
"""

import json
import logging

import pytest

import morsim.builder as B
from morsim.errors import MorseBuilderError, NotSupportedError

REGISTRY = {"ATRV": "robot", "Pose": "sensor", "MotionVW": "actuator", "Waypoint": "actuator",
            "Morsy": "robot"}


@pytest.fixture(autouse=True)
def fresh_scene():
    B.reset_scene()
    B.use_type_registry(REGISTRY)
    yield
    B.use_type_registry(None)
    B.reset_scene()


def robot_names(scene):
    return [r["name"] for r in scene["robots"]]


def component_names(scene):
    return [c["name"] for r in scene["robots"] for c in r["components"]]


# ---------------------------------------------------------- functions


def make_robot(x):
    """A MORSE-style helper: builds a robot, returns it; the Environment
    names it after the caller's variable, append names its children."""
    robot = B.ATRV()
    robot.translate(x=x)
    pose = B.Pose()
    robot.append(pose)
    motion = B.MotionVW()
    robot.append(motion)
    return robot


def test_a_function_that_builds_and_returns_a_robot():
    mana = make_robot(0)
    minnie = make_robot(2)
    env = B.Environment("empty")
    scene = env.scene()
    assert robot_names(scene) == ["mana", "minnie"]
    assert component_names(scene) == ["mana.pose", "mana.motion", "minnie.pose", "minnie.motion"]
    assert [r["translate"][0] for r in scene["robots"]] == [0.0, 2.0]


def test_close_context_in_a_function_names_robots_as_name_would():
    def add_robot(x):
        robot = B.Morsy()
        robot.translate(x=x)
        B.AbstractComponent.close_context()  # the frame of add_robot
        return robot

    first = add_robot(0)
    second = add_robot(1)
    # MORSE's close_context sets obj.name: Blender makes the second one unique
    assert (first.name, second.name) == ("robot", "robot.001")
    env = B.Environment("empty")
    assert robot_names(env.scene()) == ["robot", "robot_001"]
    # the variables of the Environment's frame do not rename a named robot
    assert (first.basename, second.basename) == ("robot", "robot")


def test_the_environment_built_in_a_function_names_its_locals():
    def main():
        robot = B.ATRV()
        waypoint = B.Waypoint()
        robot.append(waypoint)
        return B.Environment("empty")

    env = main()
    scene = env.scene()
    assert robot_names(scene) == ["robot"]
    assert component_names(scene) == ["robot.waypoint"]


def test_robots_outside_the_environments_function_stay_unnamed():
    # MORSE looks at the locals of the function that builds the Environment
    # only: this robot keeps its raw name there; morsim stops instead.
    robot = B.ATRV()

    def setup():
        return B.Environment("empty")

    env = setup()
    assert robot.basename is None
    with pytest.raises(MorseBuilderError, match="the ATRV robot 'ATRV' has no name"):
        env.scene()
    # nor does the runner's pass over the globals name what existed before
    env.name_from_namespace({"robot": robot})
    assert robot.basename is None


def test_the_runner_names_objects_created_after_the_environment():
    env = B.Environment("empty")
    late = B.ATRV()
    pose = B.Pose()
    late.append(pose)
    env.name_from_namespace({"late": late})
    assert component_names(env.scene()) == ["late.pose"]


def test_an_appended_child_is_named_by_append_only():
    def add_pose(robot):
        robot.append(B.Pose())  # no variable: append has nothing to name it after
        return robot.children[-1]

    robot = B.ATRV()
    pose = add_pose(robot)
    env = B.Environment("empty")
    assert pose.basename is None  # MORSE's close_context skips appended components
    with pytest.raises(MorseBuilderError, match="Pose 'Pose' of robot 'robot' has no name"):
        env.scene()


# ------------------------------------------------------------ classes


class Scene:
    """Robots as attributes of an object built in __init__ (MORSE: "some silly
    guy decided to write a class to describe a robot")."""

    def __init__(self):
        self.atrv = B.ATRV()
        self.gps_like = B.Pose()
        self.atrv.append(self.gps_like)  # named after self.gps_like
        self.drive = B.MotionVW()
        self.drive.name = "motion"  # an explicit name wins
        self.atrv.append(self.drive)


def test_a_class_whose_init_builds_robots_as_attributes():
    scene = Scene()
    robot = scene.atrv  # the Environment's frame names the robot
    env = B.Environment("empty")
    doc = env.scene()
    assert robot_names(doc) == ["robot"]
    assert component_names(doc) == ["robot.gps_like", "robot.motion"]


def test_attributes_alone_do_not_name_a_robot():
    scene = Scene()
    env = B.Environment("empty")
    # MORSE's Environment looks at local variables, not at attributes
    assert scene.atrv.basename is None
    with pytest.raises(MorseBuilderError, match="has no name"):
        env.scene()


def test_close_context_in_a_method_ignores_self():
    class Builder:
        def build(self):
            self.robot = B.ATRV()
            B.AbstractComponent.close_context()  # locals only: `self` is no component

    b = Builder()
    b.build()
    assert b.robot.basename is None
    keep = b.robot
    B.Environment("empty")
    assert keep.name == "keep"


def test_the_environment_built_in_a_class_init_names_from_its_caller():
    class Sim:
        def __init__(self):
            robot = B.ATRV()
            pose = B.Pose()
            robot.append(pose)
            self.robot = robot
            self.env = B.Environment("empty")

    sim = Sim()
    # the outermost __init__ is Sim's: MORSE names from Sim()'s caller, where
    # no variable holds the robot
    assert sim.robot.basename is None
    robot = sim.robot  # bound too late: the Environment already ran
    with pytest.raises(MorseBuilderError, match="has no name"):
        sim.env.scene()
    assert robot.basename is None


def test_a_subclass_of_environment_names_the_scripts_robots():
    class MyEnvironment(B.Environment):
        def __init__(self):
            B.Environment.__init__(self, "empty", fastmode=True)
            self.set_gravity(3.7)

    rover = B.ATRV()
    pose = B.Pose()
    rover.append(pose)
    env = MyEnvironment()
    doc = env.scene()
    assert robot_names(doc) == ["rover"]
    assert component_names(doc) == ["rover.pose"]
    assert doc["environment"]["gravity"] == 3.7


class Explorer(B.ATRV):
    """A robot class that equips itself (MORSE's robots.py style)."""

    def __init__(self, name=None):
        B.ATRV.__init__(self, name)
        self.pose = B.Pose()
        self.append(self.pose)
        self.arm = B.Pose()
        self.append(self.arm)
        self.tip = B.Pose()
        self.arm.append(self.tip)  # nested: a component of a component


def test_a_robot_class_names_its_own_and_nested_components():
    explorer = Explorer()
    other = Explorer("scout")
    doc = B.Environment("empty").scene()
    assert robot_names(doc) == ["explorer", "scout"]
    assert component_names(doc) == ["explorer.pose", "explorer.arm", "explorer.arm.tip",
                                    "scout.pose", "scout.arm", "scout.arm.tip"]
    assert other.tip.name == "scout.arm.tip"


# ----------------------------------------------------- duplicates


def test_unnamed_duplicates_are_numbered_as_blender_does():
    robots = [B.ATRV() for _ in range(3)]  # a list: no variable names them
    assert [r.name for r in robots] == ["ATRV", "ATRV.001", "ATRV.002"]
    env = B.Environment("empty")
    with pytest.raises(MorseBuilderError, match="the ATRV robot 'ATRV' has no name"):
        env.scene()


def test_the_same_variable_in_a_loop_of_calls():
    for i in range(3):
        m = make_robot(i)
        B.AbstractComponent.close_context()
    assert m.name == "m.002"  # before the Environment: Blender's unique names
    doc = B.Environment("empty").scene()
    assert robot_names(doc) == ["m", "m_001", "m_002"]
    assert component_names(doc)[::2] == ["m.pose", "m_001.pose", "m_002.pose"]


def test_a_robot_may_not_take_a_passive_objects_name():
    def furnish():
        B.PassiveObject("props/objects", "Crate")  # bound to no variable: keeps its prefix

    furnish()
    robot = B.ATRV("Crate")
    doc = B.Environment("empty").scene()
    assert robot_names(doc) == ["Crate_001"]
    assert [o["name"] for o in doc["objects"]] == ["Crate"]
    assert robot.basename == "Crate"


# ------------------------------------------------ passive objects


def test_passive_objects_and_zones_are_named_after_their_variables():
    """MORSE's gripper_testing.py grabs `tape1` and ptu_testing.py looks at
    `chair`: the Environment renames passive objects as it names robots."""
    robot = B.ATRV("robot")
    tape1 = B.PassiveObject(prefix="BlackVideotape")
    tape1.properties(Object=True, Graspable=True, Label="BlackTape")
    tape1.translate(x=5, y=5, z=0)
    chair = B.PassiveObject(prefix="RollingChair")
    chair.setgraspable()  # the Label is the name it has now, as in MORSE
    B.PassiveObject(prefix="Table")  # no variable: keeps the prefix
    labelled = B.PassiveObject(prefix="Lamp")
    labelled.name = "lamp_1"  # an explicit name wins
    charging = B.Zone(type="Charging")

    def helper():
        inner = B.PassiveObject(prefix="Shelf")  # a local of another frame
        return inner

    shelf = helper()
    env = B.Environment("empty")
    doc = env.scene()
    assert [o["name"] for o in doc["objects"]] == ["tape1", "chair", "Table", "lamp_1", "shelf"]
    assert doc["objects"][1]["properties"]["Label"] == "RollingChair"
    assert [z["name"] for z in doc["zones"]] == ["charging"]
    assert robot_names(doc) == ["robot"]
    assert shelf.name == "shelf"


# --------------------------------------------------- environment API


def test_environment_add_interface_socket():
    robot = B.ATRV()
    env = B.Environment("empty")
    env.add_interface("socket")
    env.add_service("socket")
    doc = env.scene()
    assert robot_names(doc) == ["robot"]
    assert "services" not in doc["environment"]


def test_environment_add_interface_other_middlewares_warn(caplog):
    robot = B.ATRV()
    env = B.Environment("empty")
    with caplog.at_level(logging.WARNING, logger="morsim.builder"):
        env.add_interface("ros")
    assert any("'ros' ignored" in r.getMessage() for r in caplog.records)
    assert robot_names(env.scene()) == ["robot"]


@pytest.mark.parametrize("call", ["add_interface", "add_service"])
def test_an_unknown_middleware_is_an_error(call):
    env = B.Environment("empty")
    with pytest.raises(MorseBuilderError, match=r"MORSE has no service middleware 'sokcet'"):
        getattr(env, call)("sokcet")
    pose = B.Pose()
    with pytest.raises(MorseBuilderError, match=r"Pose.add_service\('moos'\)"):
        getattr(pose, call)("moos")  # MORSE's moos has streams only


def test_components_add_interface_socket():
    robot = B.ATRV()
    robot.add_interface("socket")  # a robot: services only (MORSE finds no stream direction)
    pose = B.Pose()
    pose.add_interface("socket", port=61500)
    robot.append(pose)
    doc = B.Environment("empty").scene()
    assert doc["robots"][0]["services"] is True
    comp = doc["robots"][0]["components"][0]
    assert comp["services"] is True and comp["stream"] == {"port": 61500}


# --------------------------------------------------------- properties


def test_free_game_properties_on_robots_reach_the_scene():
    robot = B.ATRV()
    robot.properties(Obstacle=True, Catch_me="yes", Weight=3)
    robot.properties(Weight=4)  # set again: the last value wins
    pose = B.Pose()
    robot.append(pose)
    env = B.Environment("empty")
    props = env.scene()["robots"][0]["properties"]
    assert props == {"Obstacle": True, "Catch_me": "yes", "Weight": 4}
    assert robot.property_value("Obstacle") is True
    assert robot.property_value("Missing") is None


def test_properties_on_every_kind_of_object():
    robot = B.ATRV()
    pose = B.Pose()
    pose.properties(Tag="front")
    robot.append(pose)
    box = B.PassiveObject("props/objects", "Crate")
    box.properties(Label="crate")
    zone = B.Zone("Danger")
    zone.properties(Level=2)
    cube = B.Cube("helper")
    cube.properties(Colour="red")
    env = B.Environment("empty")
    env.properties(latitude=43.6, longitude=1.45)
    doc = env.scene()
    assert doc["robots"][0]["components"][0]["properties"] == {"Tag": "front"}
    assert doc["objects"][0]["properties"] == {"Label": "crate"}
    assert doc["zones"][0]["properties"] == {"Level": 2}
    assert doc["environment"]["properties"] == {"latitude": 43.6, "longitude": 1.45}
    assert cube.property_value("Colour") == "red"
    with pytest.raises(TypeError, match="only bool, int, float, str"):
        robot.properties(Bad=object())


# ------------------------------------------------- make_ghost/external


def test_make_ghost_is_refused_with_what_a_ghost_is():
    ghost = B.ATRV()
    with pytest.raises(NotSupportedError, match=r"ATRV.make_ghost\(\): morsim cannot simulate "
                       r"a ghost robot yet .*no collisions"):
        ghost.make_ghost(alpha=0.2)


def test_make_external_is_refused_naming_multinode():
    other = B.ATRV("other")
    with pytest.raises(NotSupportedError, match=r"ATRV.make_external\(\): multi-node simulation "
                       r"is not supported by morsim: no other node would move other"):
        other.make_external()


# ------------------------------------------ end to end, in the library


def payload(answer):
    rid, status, rest = answer.rstrip("\n").split(" ", 2)
    assert status == "SUCCESS", answer
    return json.loads(rest)


def test_names_and_free_properties_reach_the_library(libmorsim):
    """A robot class built in a function: the library knows the names the
    builder resolved, keeps the free game properties (lib/components), and
    get_properties lists the declared ones only, as MORSE's did."""
    from morsim.world import World

    B.use_type_registry(None)  # the library's own types

    def build():
        explorer = Explorer()
        explorer.properties(Obstacle=True, Catch_me="yes")
        explorer.add_service("socket")
        explorer.tip.properties(Label="tip")
        return B.Environment("empty")

    env = build()
    with World() as world:
        world.set_service_port(0)
        world.load_scene(json.dumps(env.scene()))
        world.start()
        assert world.robot("explorer").game_property("Obstacle") is True
        assert world.robot("explorer").game_property("Catch_me") == "yes"
        assert world.robot("explorer.arm.tip").game_property("Label") == "tip"
        props = payload(world.request("1 explorer get_properties"))["properties"]
        assert "Obstacle" not in props and "GroundRobot" in props


# ------------------------------------------------------- morsim run

MORSE_STYLE_SCRIPT = '''\
from morsim.builder import *


class Explorer(ATRV):
    def __init__(self, name=None):
        ATRV.__init__(self, name)
        self.pose = Pose()
        self.append(self.pose)
        self.pose.add_service('socket')


def make_rover(x):
    rover = ATRV()
    rover.translate(x=x)
    motion = MotionVW()
    rover.append(motion)
    motion.add_interface('socket')
    return rover


class MyEnv():
    def setUpEnv(self):
        explorer = Explorer()
        explorer.properties(Obstacle=True)
        left = make_rover(3)
        right = make_rover(-3)
        crate = PassiveObject(prefix='Crate')
        crate.translate(y=4)
        env = Environment('empty', fastmode=True)
        env.add_interface('socket')


MyEnv().setUpEnv()
'''


def ask(port, line):
    import socket

    with socket.create_connection(("127.0.0.1", port), timeout=10) as s:
        s.sendall(line.encode() + b"\n")
        data = b""
        while not data.endswith(b"\n"):
            chunk = s.recv(65536)
            if not chunk:
                break
            data += chunk
    return data.decode()


def test_a_morse_style_script_under_morsim_run(morsim_run, tmp_path):
    """The shape of MORSE's test harness (a class's setUpEnv), a robot class,
    a function that returns robots, a passive object, env.add_interface: the
    names a client sees are MORSE's."""
    script = tmp_path / "scene.py"
    script.write_text(MORSE_STYLE_SCRIPT)
    run = morsim_run(str(script), ["--port", "0"])
    ports = run.started()
    assert payload(ask(ports["service"], "1 simulation list_robots")) == [
        "explorer", "left", "right"]
    objs = payload(ask(ports["service"], "2 simulation get_scene_objects"))
    assert set(objs) == {"explorer", "left", "right", "crate"}
    details = payload(ask(ports["service"], "3 simulation details"))
    comps = {c for r in details["robots"] for c in r["components"]}
    assert comps == {"explorer.pose", "left.motion", "right.motion"}
    assert ask(ports["service"], "4 explorer.pose get_local_data").split(" ")[1] == "SUCCESS"
