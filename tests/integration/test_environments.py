"""MORSE's environments with their real geometry (issue 11), over real sockets: morsim-server
starts in each shipped environment (lib/api/environments/, made from MORSE's .blend files by
tools/blend2env.py) and `simulation get_scene_objects` lists the environment's named objects
where the data puts them."""

import json
import math
import pathlib

import pytest

from conftest import component, scene

ENVS = pathlib.Path(__file__).resolve().parents[2] / "lib" / "api" / "environments"
NAMES = sorted(str(p.relative_to(ENVS))[:-5] for p in ENVS.rglob("*.json"))


def data(name):
    return json.loads((ENVS / (name + ".json")).read_text())


def test_every_morse_environment_that_reads_is_shipped():
    assert {"apartment", "empty", "human_tut/tutorial_scene", "indoors-1/boxes",
            "indoors-1/indoor-1", "sandbox", "water-1/deep_water"} <= set(NAMES)


@pytest.mark.parametrize("env", NAMES)
def test_server_starts_with_the_environments_objects(start_server, env):
    doc = data(env)
    srv = start_server(scene([component("robot.pose", "Pose")], environment={"name": env}))
    svc = srv.client()
    assert svc.call_ok("d", "simulation", "details")["environment"] == env
    objs = svc.call_ok("o", "simulation", "get_scene_objects")
    expected = {o["name"] for o in doc["objects"]} | {z["name"] for z in doc["zones"]}
    assert set(objs) == expected | {"robot"}
    for o in doc["objects"]:
        if "mass" in o:
            continue  # bodies may have started to settle
        assert objs[o["name"]][1] == pytest.approx(o.get("translate", [0, 0, 0]), abs=1e-6), o["name"]
    assert "has no geometry" not in srv.log()


def test_indoor_1_objects_as_morse_names_them(start_server):
    """MORSE's tutorial-1-sockets.py scene: the boxes and furniture of indoor-1 by their
    Blender names, at the .blend's positions."""
    srv = start_server(scene([component("robot.pose", "Pose")],
                             environment={"name": "indoors-1/indoor-1"}))
    svc = srv.client()
    objs = svc.call_ok("o", "simulation", "get_scene_objects")
    assert {"Plane", "Plane.001", "Shelf_1.001", "Desk_1.001", "YellowBox", "RedBox", "GreenBox",
            "PinkBox", "Bottle1", "whiteboard"} <= set(objs)
    assert objs["Plane"][1] == pytest.approx([-17.712151, 0.383968, 2.152156], abs=1e-6)


def test_sick_scan_in_indoor_1_sees_its_walls(start_server):
    """A Sick (180 degrees, 181 rays, 30 m) 1 m above the origin of indoors-1/indoor-1 on an
    ATRV facing -x: ahead, wall Plane at x = -17.71; to the right (+y), Plane.001 at
    y = 14.05 or the furniture before it; from the left edge of Plane on (y = -14.53, 39.4
    degrees left of ahead) the room is open and the rays read the range."""
    s = scene([component("robot.sick", "Sick", translate=[0.0, 0.0, 0.9])],
              environment={"name": "indoors-1/indoor-1"})
    s["robots"][0]["pose"] = [0.0, 0.0, 0.1, 0.0, 0.0, math.pi]
    try:
        srv = start_server(s)
    except RuntimeError as e:
        if "unknown component type 'Sick'" in str(e):
            pytest.skip("this build has no Sick type")
        raise
    svc = srv.client()
    rec = svc.call_ok("s", "robot.sick", "get_local_data")
    ranges, points = rec["range_list"], rec["point_list"]
    assert len(ranges) == 181
    # index 0 is the rightmost ray (-90 degrees: +y in the world), 90 straight ahead (-x)
    assert ranges[90] == pytest.approx(17.712, abs=0.01)
    assert points[90] == pytest.approx([17.712, 0.0, 0.0], abs=0.01)
    for i in range(0, 90):  # right of ahead: -x,+y quadrant, bounded by both walls
        a = math.radians(90 - i)  # angle from -x towards +y
        bound = min(17.712 / math.cos(a) if math.cos(a) > 1e-9 else math.inf, 14.047 / math.sin(a) if a > 0 else math.inf)
        assert ranges[i] <= bound + 0.01, i
        assert ranges[i] < 30.0, i
    for i in range(91, 90 + 38):  # left of ahead, still in front of Plane
        assert ranges[i] <= 17.712 / math.cos(math.radians(i - 90)) + 0.01, i
    for i in range(90 + 41, 181):  # past Plane's end: open
        assert ranges[i] == pytest.approx(30.0), i
        assert points[i] == [0.0, 0.0, 0.0]
