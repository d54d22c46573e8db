"""The builder's alter(...) (MORSE's signature) writes the scene's
`modifiers` (doc/scene-format.md), and the library applies them (issue 10)."""

import statistics

import pytest

import morsim.builder as B
from morsim import catalogue, errors
from morsim.errors import NotSupportedError

pytestmark = pytest.mark.usefixtures("fresh_scene")


@pytest.fixture
def world(world):
    """conftest's world, on relative time."""
    world.set_relative_time(True)
    return world


def pose_entry(scene):
    return next(c for r in scene["robots"] for c in r["components"] if c["name"] == "robot.pose")


def noisy_robot():
    robot = B.ATRV()
    pose = B.Pose()
    robot.append(pose)
    return robot, pose


def test_alter_writes_the_modifiers_in_order(libmorsim):
    robot, pose = noisy_robot()
    pose.alter("Noise", pos_std=0.1, rot_std=0.02)
    pose.alter("Noise", pos_std={"x": 0.3}, _2D="True")
    pose.alter("Noise")
    env = B.Environment("empty")
    assert pose_entry(env.scene())["modifiers"] == [
        {"name": "Noise", "properties": {"pos_std": 0.1, "rot_std": 0.02}},
        {"name": "Noise", "properties": {"pos_std": {"x": 0.3}, "_2D": "True"}},
        {"name": "Noise"},
    ]


def test_no_alter_no_modifiers_key(libmorsim):
    robot, pose = noisy_robot()
    assert "modifiers" not in pose_entry(B.Environment("empty").scene())


def test_what_morsim_cannot_do_is_not_supported_by_name(libmorsim):
    robot, pose = noisy_robot()
    motion = B.MotionVW()
    robot.append(motion)
    # a class morsim has none of (MORSE's own classes are taken by their
    # classpath: test_builder_perception's OdometryNoise)
    with pytest.raises(NotSupportedError, match="classpath"):
        pose.alter("", "my.modifiers.CustomModifier")
    with pytest.raises(NotSupportedError, match="direction='IN'"):
        pose.alter("Noise", direction="IN")
    with pytest.raises(NotSupportedError, match="only sensors and actuators"):
        robot.alter("Noise")
    with pytest.raises(TypeError, match="pos_std"):
        pose.alter("Noise", pos_std=object())
    pose.alter("Noise", direction="OUT")  # its own direction is fine
    if catalogue.description("Pose").get("modifiers") is None:
        pytest.skip("this library does not list its modifiers in morsim_types_json()")
    with pytest.raises(NotSupportedError, match="'Compass'.*Pose.*Noise"):
        pose.alter("Compass")
    with pytest.raises(NotSupportedError, match="'Noise'.*MotionVW"):
        motion.alter("Noise")


def test_the_library_applies_the_noise(world):
    robot, pose = noisy_robot()
    pose.alter("Noise", pos_std=0.1, rot_std=0.05)
    world.load_scene(B.Environment("empty").scene())
    world.start()
    xs, yaws = [], []
    for _ in range(200):
        world.step(1)
        d = world.get_data("robot.pose")
        xs.append(d["x"])
        yaws.append(d["yaw"])
    # a robot at rest: the spread is the noise
    assert 0.08 < statistics.pstdev(xs) < 0.12
    assert 0.04 < statistics.pstdev(yaws) < 0.06


def test_bad_parameters_are_refused_when_the_scene_loads(world):
    robot, pose = noisy_robot()
    pose.alter("Noise", pos_sd=0.1)
    with pytest.raises(errors.NoPropertyError, match="pos_sd"):
        world.load_scene(B.Environment("empty").scene())
    B.reset_scene()
    robot, pose = noisy_robot()
    pose.alter("Noise", pos_std=-1)
    with pytest.raises(errors.RangeError, match="pos_std"):
        world.load_scene(B.Environment("empty").scene())


def test_the_world_api_adds_modifiers_too(world):
    world.add_robot("ATRV", "r")
    pose = world.add_component("Pose", "r.pose")
    pose.add_modifier("feet")
    with pytest.raises(errors.InvalidArgumentError, match="unknown modifier 'Compass'"):
        pose.add_modifier("Compass")
    with pytest.raises(errors.RangeError, match="rot_std"):
        pose.add_modifier("Noise", rot_std=10)
    world.start()
    world.step(1)
    # an ATRV rests with its origin at z = 0.10 m: 0.328 ft
    assert abs(world.get_data("r.pose")["z"] - 0.10 * 3.2808399) < 1e-3
