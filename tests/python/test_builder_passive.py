"""The builder's PassiveObject and Zone write the scene's `objects` and
`zones` (doc/scene-format.md), and the library simulates them; MORSE's
environment names and tutorial scenes (issue 10)."""

import json

import pytest

import morsim.builder as B
from morsim import errors
from morsim_testlib import payload

pytestmark = pytest.mark.usefixtures("fresh_scene")


def test_passive_objects_and_zones_are_written():
    box = B.PassiveObject("props/objects", "BlackVideotape")
    box.geometry("box", size=[0.2, 0.1, 0.03], mass=0.3)
    box.translate(1, 2, 0.015)
    box.rotate(z=0.5)
    box.properties(Object=True, Label="tape", Colour="black")
    ball = B.PassiveObject("props/objects", "Ball").geometry("sphere", radius=0.1)
    ball.scale = [2.0, 2.0, 2.0]
    marker = B.PassiveObject("props/objects", "Chair")
    marker.setgraspable()
    zone = B.Zone(type="Charging")
    zone.size = [2.0, 2.0, 1.0]
    zone.translate(5, 0, 1)
    zone.rotate(z=1.0)  # MORSE warns and ignores it
    zone.properties(Battery=1)
    env = B.Environment("empty")
    doc = env.scene()
    assert doc["objects"] == [
        {"name": "box", "shape": "box", "size": [0.2, 0.1, 0.03], "mass": 0.3,
         "translate": [1.0, 2.0, 0.015], "rotate": [0.0, 0.0, 0.5],
         "properties": {"Object": True, "Label": "tape", "Colour": "black"}},
        {"name": "ball", "shape": "sphere", "radius": 0.2, "translate": [0.0, 0.0, 0.0],
         "rotate": [0.0, 0.0, 0.0]},
        {"name": "marker", "shape": "none", "translate": [0.0, 0.0, 0.0], "rotate": [0.0, 0.0, 0.0],
         "properties": {"Object": True, "Graspable": True, "Label": "Chair"}},
    ]
    # MORSE's zone is a 2 m cube scaled by `size`
    assert doc["zones"] == [{"name": "zone", "type": "Charging", "size": [4.0, 4.0, 2.0],
                             "translate": [5.0, 0.0, 1.0], "properties": {"Battery": 1}}]


def test_a_scene_without_passive_objects_has_no_sections():
    robot = B.ATRV()
    doc = B.Environment("empty").scene()
    assert "objects" not in doc and "zones" not in doc
    assert [r["name"] for r in doc["robots"]] == ["robot"]


def test_bad_geometry_is_refused_in_python():
    with pytest.raises(ValueError, match="cone"):
        B.PassiveObject("props/objects", "x").geometry("cone")


def test_the_library_simulates_what_the_builder_wrote(world):
    robot = B.ATRV()
    pose = B.Pose()
    pose.add_service("socket")
    robot.append(pose)
    crate = B.PassiveObject("props/objects", "Crate").geometry("box", size=[1, 1, 1], mass=5)
    crate.translate(0, 3, 2)
    zone = B.Zone("Danger")
    zone.translate(0, -3, 1)
    env = B.Environment("empty")
    world.load_scene(env.scene())
    world.start()
    world.step(120)  # the crate falls onto the ground
    objs = payload(world.request("1 simulation get_scene_objects"))
    assert set(objs) == {"robot", "crate", "zone"}  # MORSE names them after their variables
    assert objs["crate"][1] == pytest.approx([0, 3, 0.5], abs=0.01)
    assert objs["zone"][1] == pytest.approx([0, -3, 1])
    p = world.get_pose("crate")
    assert p.z == pytest.approx(0.5, abs=0.01)


def test_environment_names(world):
    world.set_environment("indoors-1/boxes")
    world.set_environment("apartment")  # MORSE shipped it: the empty ground, a warning
    with pytest.raises(errors.MorsimError, match="Environment 'kitchen' not found"):
        world.set_environment("kitchen")


TUTORIAL_1_SOCKETS = """\
from morsim.builder import *

# Land robot
atrv = ATRV()

pose = Pose()
pose.translate(z = 0.75)
atrv.append(pose)

motion = MotionVW()
atrv.append(motion)

# Scene configuration
motion.add_service('socket')
pose.add_service('socket')

env = Environment('indoors-1/indoor-1')
env.set_camera_location([5, -5, 6])
env.set_camera_rotation([1.0470, 0, 0.7854])
"""


def test_morse_tutorial_1_sockets_starts(world):
    """examples/tutorials/tutorial-1-sockets.py of MORSE's repository, with
    the one changed import line."""
    ns = {}
    exec(compile(TUTORIAL_1_SOCKETS, "tutorial-1-sockets.py", "exec"), ns)
    doc = ns["env"].scene()
    assert doc["environment"]["name"] == "indoors-1/indoor-1"
    world.load_scene(doc)
    world.start()
    details = payload(world.request("1 simulation details"))
    assert details["environment"] == "indoors-1/indoor-1"
    assert [r["name"] for r in details["robots"]] == ["atrv"]


def test_passive_object_from_an_environment_with_boxes(world):
    """MORSE's light_testing.py takes GreenBox out of indoors-1/boxes: it is
    that environment's box (its size, mass and properties, from the
    library's data), placed where the script puts it."""
    block = B.PassiveObject("environments/indoors-1/boxes", "GreenBox")
    block.translate(x=2.0, z=0.9)
    kept = B.PassiveObject("environments/indoors-1/boxes", "RedBox", keep_pose=True)
    doc = B.Environment("empty").scene()
    green = doc["objects"][0]
    assert green["shape"] == "box" and green["size"] == [1.0, 1.0, 1.8]
    assert green["mass"] == 1.0 and green["properties"] == {"Object": "GreenBox"}
    assert doc["objects"][1]["translate"] == [-7.5, 0.0, 0.99]
    world.load_scene(doc)
    world.start()
    world.step(60)
    objs = payload(world.request("1 simulation get_scene_objects"))
    assert objs["block"][1] == pytest.approx([2.0, 0, 0.9], abs=0.01)
    assert objs["kept"][1] == pytest.approx([-7.5, 0, 0.9], abs=0.01)
    # an object the environment does not have stays a marker
    other = B.PassiveObject("environments/indoors-1/boxes", "PinkBox")
    assert other._passive_entry()[1]["shape"] == "none"


def test_environment_json(libmorsim):
    from morsim import _lib

    lib = _lib.load()
    boxes = json.loads(lib.morsim_environment_json(b"indoors-1/boxes"))
    assert sorted(o["name"] for o in boxes["objects"]) == [
        "BlueBox", "GreenBox", "Plane", "Plane.001", "RedBox"]
    assert json.loads(lib.morsim_environment_json(b"empty"))["objects"] == []
    assert json.loads(lib.morsim_environment_json(b"indoors-1/indoor-1"))["objects"]
    assert lib.morsim_environment_json(b"laas/grande_salle") is None  # its .blend does not read
    assert lib.morsim_environment_json(b"kitchen") is None


CUBE_OBJ = ("v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n"
            "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n")


def test_a_mesh_from_an_obj_file(world, tmp_path, monkeypatch):
    (tmp_path / "rock.obj").write_text(CUBE_OBJ)
    monkeypatch.chdir(tmp_path)
    rock = B.PassiveObject("props/rocks", "Rock").geometry("mesh", file="rock.obj")
    rock.scale = [1.0, 1.0, 0.5]
    rock.translate(4, 0, 0.5)
    crate = B.PassiveObject("props/objects", "Crate").geometry("box", size=[0.4] * 3, mass=1)
    crate.translate(4, 0, 2)
    doc = B.Environment("empty").scene()
    entry = doc["objects"][0]
    assert entry["file"] == str(tmp_path / "rock.obj")  # absolute: the server may run elsewhere
    assert entry["scale"] == [1.0, 1.0, 0.5]
    world.load_scene(doc)
    world.start()
    world.step(180)
    # the crate came to rest on the rock's top face (z = 1.0), not on the ground
    assert world.get_pose("crate").z == pytest.approx(1.2, abs=0.02)
    with pytest.raises(ValueError, match="needs a file"):
        B.PassiveObject("props/rocks", "x").geometry("mesh")
