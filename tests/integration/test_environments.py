"""MORSE's environments with their real geometry (issue 11), over real sockets: morsim-server
starts in each shipped environment (lib/api/environments/, made from MORSE's .blend files by
tools/blend2env.py) and `simulation get_scene_objects` lists the environment's named objects
where the data puts them."""

import json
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
