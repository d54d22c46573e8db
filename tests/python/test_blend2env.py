"""tools/blend2env.py, MORSE's .blend environments to morsim's data: the shipped output for
indoors-1/boxes against the reference (§4.4), the helpers, and, where blender-asset-tracer
and a MORSE checkout are at hand (MORSE_REPO, or the mirror this project was built from),
that running the converter again gives exactly the shipped files."""

import importlib.util
import json
import math
import os
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
ENVS = ROOT / "lib" / "api" / "environments"
TOOL = ROOT / "tools" / "blend2env.py"


def load_tool():
    spec = importlib.util.spec_from_file_location("blend2env", TOOL)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


b2e = load_tool()


def shipped(name):
    return json.loads((ENVS / (name + ".json")).read_text())


def objects(doc):
    return {o["name"]: o for o in doc["objects"]}


def world_vertices(o):
    """The mesh's vertices in the world (translate, then Euler XYZ rotate)."""
    rx, ry, rz = o.get("rotate", [0, 0, 0])
    cx, sx, cy, sy, cz, sz = math.cos(rx), math.sin(rx), math.cos(ry), math.sin(ry), math.cos(rz), math.sin(rz)
    R = [[cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx],
         [sz * cy, sz * sy * sx + cz * cx, sz * sy * cx - cz * sx],
         [-sy, cy * sx, cy * cx]]
    v = o["vertices"]
    t = o["translate"]
    out = []
    for i in range(0, len(v), 3):
        p = v[i:i + 3]
        out.append([sum(R[r][k] * p[k] for k in range(3)) + t[r] for r in range(3)])
    return out


def test_boxes_has_the_reference_boxes_and_walls():
    objs = objects(shipped("indoors-1/boxes"))
    # reference 4.4: RIGID 1 kg boxes 1 x 1 x 1.8, each with Object = its name
    for name, pos in {"BlueBox": (-3.5, -3.0, 0.97), "GreenBox": (-6.5, 6.0, 1.0),
                      "RedBox": (-7.5, 0.0, 0.99)}.items():
        o = objs[name]
        assert o["shape"] == "box" and o["mass"] == 1.0
        assert o["size"] == pytest.approx([1.0, 1.0, 1.8], abs=1e-6)
        assert o["translate"] == pytest.approx(pos, abs=1e-6)
        assert o["properties"] == {"Object": name}
    # walls: Plane at x = -17.7 (y +-14.9, z 0 to 4.4), Plane.001 at y = 14.05 (x +-22.5)
    plane = world_vertices(objs["Plane"])
    assert all(p[0] == pytest.approx(-17.71, abs=0.01) for p in plane)
    assert max(p[1] for p in plane) - min(p[1] for p in plane) == pytest.approx(29.82, abs=0.01)
    assert max(p[2] for p in plane) == pytest.approx(4.37, abs=0.01)
    p001 = world_vertices(objs["Plane.001"])
    assert all(p[1] == pytest.approx(14.05, abs=0.01) for p in p001)
    assert min(p[0] for p in p001) == pytest.approx(-22.52, abs=0.01)
    assert max(p[0] for p in p001) == pytest.approx(22.43, abs=0.01)
    # the ground object is the infinite ground plane; lamps have no physics
    assert sorted(objs) == ["BlueBox", "GreenBox", "Plane", "Plane.001", "RedBox"]


def test_shipped_data_reads_and_meshes_are_consistent():
    names = sorted(str(p.relative_to(ENVS))[:-5] for p in ENVS.rglob("*.json"))
    assert set(names) >= {"apartment", "empty", "human_tut/tutorial_scene", "indoors-1/boxes",
                          "indoors-1/indoor-1", "sandbox", "water-1/deep_water"}
    total = 0
    for n in names:
        text = (ENVS / (n + ".json")).read_text()
        total += len(text)
        doc = json.loads(text)
        assert set(doc) == {"morsim_scene", "objects", "zones"}
        seen = set()
        for o in doc["objects"]:
            assert o["name"] not in seen
            seen.add(o["name"])
            if o["shape"] == "mesh":
                nv = len(o["vertices"]) // 3
                assert len(o["vertices"]) % 3 == 0 and len(o["triangles"]) % 3 == 0
                assert all(isinstance(i, int) and 0 <= i < nv for i in o["triangles"])
                # no geometry is the ground's (every vertex at or below z = 1 mm)
                assert max(p[2] for p in world_vertices(o)) > b2e.GROUND_Z
            assert "mass" not in o or o["shape"] in ("box", "sphere", "cylinder")
    assert total < 2_000_000  # embedded in the library: kept small


def test_helpers():
    # Euler XYZ back from a matrix R = Rz Ry Rx
    for angles in [(0.3, -0.2, 1.1), (0.0, 0.0, -3.0), (1.0, 0.5, 0.0)]:
        o = {"translate": [0, 0, 0], "rotate": list(angles), "vertices": [1, 0, 0, 0, 1, 0, 0, 0, 1]}
        cols = world_vertices(o)
        R = [[cols[c][r] for c in range(3)] for r in range(3)]
        assert b2e.euler_xyz(R) == pytest.approx(angles, abs=1e-9)
    # the rotation of a scaled, rotated matrix
    c, s = math.cos(0.7), math.sin(0.7)
    m3 = [[2 * c, -3 * s, 0], [2 * s, 3 * c, 0], [0, 0, 0.5]]
    R = b2e.rotation_of(m3)
    assert R == [pytest.approx(r, abs=1e-12) for r in [[c, -s, 0], [s, c, 0], [0, 0, 1]]]
    # Blender's obmat is column-major, flat in BAT
    m3b, t = b2e.mat_from_obmat([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 5, 6, 7, 1])
    assert t == [5, 6, 7] and m3b == [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
    # welding merges equal vertices, drops degenerate and repeated triangles
    v, tris = b2e.weld([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0.00001, 0, 0], [2, 0, 0]],
                       [(0, 1, 2), (3, 1, 2), (0, 3, 1), (0, 1, 4), (2, 1, 0)])
    assert v == [[0, 0, 0], [1, 0, 0], [0, 1, 0]] and tris == [[0, 1, 2]]
    cube = [[x, y, z] for x in (-1, 1) for y in (-2, 2) for z in (0, 3)]
    assert b2e.is_cuboid(cube, [-1, -2, 0], [1, 2, 3])
    assert not b2e.is_cuboid(cube[:7] + [[0.5, 2, 3]], [-1, -2, 0], [1, 2, 3])
    text = b2e.dump({"morsim_scene": 1, "objects": [{"name": "a", "shape": "mesh",
                                                     "vertices": [0.5] * 30, "triangles": [0] * 30}],
                     "zones": []})
    assert json.loads(text)["objects"][0]["vertices"] == [0.5] * 30


def morse_repo():
    for p in [os.environ.get("MORSE_REPO"), "/work/.mirror/morse-simulator+morse/repo"]:
        if p and pathlib.Path(p).exists():
            return p
    return None


@pytest.mark.skipif(importlib.util.find_spec("blender_asset_tracer") is None
                    or importlib.util.find_spec("scipy") is None or morse_repo() is None,
                    reason="needs blender-asset-tracer, scipy and MORSE's repository (MORSE_REPO)")
def test_converter_regenerates_the_shipped_data(tmp_path):
    names = sorted(str(p.relative_to(ENVS))[:-5] for p in ENVS.rglob("*.json"))
    proc = subprocess.run([sys.executable, str(TOOL), "--morse", morse_repo(), str(tmp_path)] + names,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    for n in names:
        assert (tmp_path / (n + ".json")).read_text() == (ENVS / (n + ".json")).read_text(), n
