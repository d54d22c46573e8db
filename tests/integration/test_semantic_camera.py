"""SemanticCamera over the real server and real sockets (issue 12).

MORSE's own tests (testing/base/semantic_camera_testing.py and
semantic_camera_relative_testing.py): an ATRV with a SemanticCamera at
(0.3, 0, 0.762) in MORSE's indoors-1/boxes (BlueBox at (-3.5, -3.0),
RedBox at (-7.5, 0), GreenBox at (-6.5, 6.0), each tagged `Object`).
The camera's `rotate` is the builder's camera pre-rotation, Euler
(pi/2, pi, pi/2): x right, y down, z forward along the robot's +X.

Every world runs in lockstep, so what a reading sees is fixed in ticks.
"""

import math

import pytest

from conftest import component

RATE = 60
CAMERA_ROTATE = [math.pi / 2, math.pi, math.pi / 2]


def robot(name, pose, components=(), services=False):
    return {"name": name, "type": "ATRV", "pose": list(pose), "services": services,
            "components": list(components)}


def camera(name="robot.camera", props=None, translate=(0.3, 0.0, 0.762)):
    extra = {"translate": list(translate), "rotate": CAMERA_ROTATE}
    if props:
        extra["properties"] = props
    return component(name, "SemanticCamera", **extra)


def world(start_server, robots, environment="indoors-1/boxes", objects=None):
    s = {"morsim_scene": 1,
         "environment": {"name": environment, "tick_rate": RATE, "relative_time": True},
         "robots": robots}
    if objects:
        s["objects"] = objects
    srv = start_server(s, sync=True)
    srv.sync = srv.lockstep()
    srv.svc = srv.client()
    return srv


def reading(srv, name="robot.camera", ticks=4):
    """The record after a new reading (20 Hz in a 60 Hz world)."""
    before = srv.svc.call_ok("r0", name, "get_local_data")["timestamp"]
    for _ in range(ticks + 1):
        srv.sync.step(1)
        rec = srv.svc.call_ok("r1", name, "get_local_data")
        if rec["timestamp"] != before:
            return rec
    pytest.fail(f"{name} published nothing new in {ticks + 1} ticks")


def test_at_rest_facing_plus_x_it_sees_nothing(start_server):
    srv = world(start_server, [robot("robot", [0, 0, 0.1, 0, 0, 0], [camera()])])
    rec = reading(srv)
    assert list(rec) == ["timestamp", "visible_objects"]
    assert rec["visible_objects"] == []


def test_morse_blue_box_at_yaw_5pi_4(start_server):
    srv = world(start_server, [robot("robot", [0, 0, 0.1, 0, 0, 5 * math.pi / 4], [camera()])])
    objs = reading(srv)["visible_objects"]
    assert [o["name"] for o in objs] == ["BlueBox"]
    o = objs[0]
    assert list(o) == ["name", "description", "type", "position", "orientation"]
    assert o["description"] == "" and o["type"] == ""
    assert o["position"][0] == pytest.approx(-3.48, abs=0.1)
    assert o["position"][1] == pytest.approx(-3.0, abs=0.1)
    assert list(o["orientation"]) == ["x", "y", "z", "w"]


def test_morse_red_box_relative_in_the_camera_frame(start_server):
    srv = world(start_server, [robot("robot", [-5, 0, 0.1, 0, 0, math.pi],
                                     [camera(props={"relative": True}),
                                      camera("robot.world_camera"),
                                      component("robot.pose", "Pose",
                                                translate=[0.3, 0.0, 0.762])])])
    objs = reading(srv)["visible_objects"]
    assert [o["name"] for o in objs] == ["RedBox"]
    o = objs[0]
    # MORSE's figures, with its tolerance
    for got, want in zip(o["position"], [0, -0.2, 2.2]):
        assert got == pytest.approx(want, abs=0.1)
    for k, v in {"x": 0.5, "y": 0.5, "z": -0.5, "w": 0.5}.items():
        assert o["orientation"][k] == pytest.approx(v, abs=1e-3), o["orientation"]
    # exactly: at yaw pi the camera's x (right) is the world's +y, its y
    # (down) the world's -z, its z (forward) the world's -x
    box = srv.svc.call_ok("2", "robot.world_camera", "get_local_data")["visible_objects"][0]
    cam = srv.svc.call_ok("3", "robot.pose", "get_local_data")
    bx, by, bz = box["position"]
    # (the robot, settling on its wheels, tilts by a few 1e-5 rad)
    assert o["position"] == pytest.approx([by - cam["y"], cam["z"] - bz, cam["x"] - bx], abs=1e-3)


def test_world_pose_of_the_red_box(start_server):
    srv = world(start_server, [robot("robot", [-5, 0, 0.1, 0, 0, math.pi], [camera()])])
    o = reading(srv)["visible_objects"][0]
    assert o["name"] == "RedBox"
    assert o["position"][:2] == pytest.approx([-7.5, 0.0], abs=1e-3)
    # the box (dynamic, 1.8 m tall, its centre 0.99 m up) settles onto the floor
    assert 0.9 - 1e-3 <= o["position"][2] <= 0.99 + 1e-3
    assert o["orientation"]["w"] == pytest.approx(1.0, abs=1e-3)


def box(name, x, y, props, size=(0.5, 0.5, 0.5), z=0.25):
    return {"name": name, "shape": "box", "size": list(size), "translate": [x, y, z],
            "properties": props}


def test_a_tagged_box_in_front_is_seen_and_one_behind_a_wall_is_not(start_server):
    objects = [
        box("front", 4.0, -1.0, {"Object": True, "Label": "the front box",
                                 "Description": "in plain sight", "Type": "crate"}),
        box("hidden", 4.0, 1.0, {"Object": True}),
        # a wall between the camera and "hidden" only
        box("wall", 2.0, 0.5, {}, size=(0.2, 1.0, 3.0), z=1.5),
        # tagged, in the field of view, but behind the robot
        box("behind", -4.0, 0.0, {"Object": True}),
        # in front, not tagged
        box("plain", 4.0, 0.0, {"Object": False}),
    ]
    srv = world(start_server, [robot("robot", [0, 0, 0.1, 0, 0, 0],
                                     [camera(translate=(0.3, 0.0, 0.2))])],
                environment="empty", objects=objects)
    objs = reading(srv)["visible_objects"]
    assert [o["name"] for o in objs] == ["the front box"]
    assert objs[0]["description"] == "in plain sight" and objs[0]["type"] == "crate"
    assert objs[0]["position"] == pytest.approx([4.0, -1.0, 0.25], abs=1e-9)
    # without the occlusion test the wall hides nothing
    assert srv.svc.call_ok("1", "robot.camera", "set_property", ["noocclusion", True]) is None
    objs = reading(srv)["visible_objects"]
    assert [o["name"] for o in objs] == ["the front box", "hidden"]


def test_tag_by_type_and_the_field_of_view_edge(start_server):
    # cam_focal 35 mm: half the horizontal field of view is atan(16/35) = 24.57 deg
    half = math.atan(16 / 35)
    objects = [
        # 10 m ahead, a 0.02 m box whose centre is 0.3 deg inside / outside the edge
        box("inside", 10.0, -10.0 * math.tan(half - math.radians(0.3)), {"Type": "Bottle"},
            size=(0.02, 0.02, 0.02), z=0.3),
        box("outside", 10.0, 10.0 * math.tan(half + math.radians(0.3)), {"Type": "Bottle"},
            size=(0.02, 0.02, 0.02), z=0.3),
        box("other_type", 5.0, 1.5, {"Type": "Table"}),
        box("flagged", 6.0, 0.0, {"Bottle": 1}, size=(0.2, 0.2, 0.2), z=0.3),
    ]
    srv = world(start_server, [robot("robot", [0, 0, 0.1, 0, 0, 0],
                                     [camera(props={"tag": "Bottle"},
                                             translate=(0.0, 0.0, 0.2))])],
                environment="empty", objects=objects)
    objs = reading(srv)["visible_objects"]
    assert [o["name"] for o in objs] == ["inside", "flagged"]
    assert objs[0]["type"] == "Bottle" and objs[1]["type"] == ""
    props = srv.svc.call_ok("2", "robot.camera", "get_properties")["properties"]
    assert props["cam_focal"][0] == 35.0 and props["tag"][0] == "Bottle"
