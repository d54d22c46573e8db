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


# --- the conversion rules on objects made by hand (no .blend needed) -------------------------

COLLIDES = b2e.OB_COLLISION
RIGID = b2e.OB_COLLISION | b2e.OB_DYNAMIC | b2e.OB_RIGID_BODY | b2e.OB_BOUNDS


def cube(h=(0.5, 0.5, 0.5), c=(0, 0, 0)):
    verts = [[c[0] + x * h[0], c[1] + y * h[1], c[2] + z * h[2]] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]
    polys = [[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]]
    return verts, polys


def obmat(t=(0, 0, 0), yaw=0.0, scale=(1, 1, 1)):
    c, s = math.cos(yaw), math.sin(yaw)
    cols = [[c * scale[0], s * scale[0], 0, 0], [-s * scale[1], c * scale[1], 0, 0], [0, 0, scale[2], 0],
            [t[0], t[1], t[2], 1]]
    return [x for col in cols for x in col]


def convert(*objs):
    report = []
    doc = b2e.convert_objects(list(objs), report)
    return objects(doc), doc["zones"], report


def test_rules_static_geometry():
    v, p = cube()
    tri_v = [[0, 0, 0], [1, 0, 0], [0, 0, 1]]
    objs, _, _ = convert(
        b2e.Obj("crate", gameflag=COLLIDES, verts=v, polys=p, obmat=obmat((1, 2, 0.5))),
        # a rotated, scaled triangle: world vertices are kept through translate/rotate
        b2e.Obj("sail", gameflag=COLLIDES, verts=tri_v, polys=[[0, 1, 2]],
                obmat=obmat((3, 0, 0), math.pi / 2, (2, 1, 1))),
        # flat at z = 0: the ground's
        b2e.Obj("Ground", gameflag=COLLIDES, verts=[[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]],
                polys=[[0, 1, 2, 3]]),
        b2e.Obj("Floor", gameflag=COLLIDES, verts=[[-1, -1, 0], [1, -1, 0], [1, 1, 0]], polys=[[0, 1, 2]],
                props={"Label": "floor"}),
        # visuals: no collision
        b2e.Obj("mesh_visual", gameflag=0, verts=v, polys=p),
        b2e.Obj("marker", gameflag=0, kind=b2e.OB_EMPTY, props={"Object": True}),
        b2e.Obj("Scene_Script_Holder", gameflag=0, kind=b2e.OB_EMPTY, props={"environment_file": "x"}),
        b2e.Obj("ghost", gameflag=COLLIDES | b2e.OB_GHOST, verts=v, polys=p),
        # collision bounds on a static object
        # (sphere: BGE's Radius times the scale, whatever the mesh)
        b2e.Obj("ball", gameflag=COLLIDES | b2e.OB_BOUNDS, bounds=b2e.BOUND_SPHERE, verts=v, polys=p,
                obmat=obmat((0, 5, 1), 0, (1, 2, 1)), inertia=0.5),
        # primitive bounds are centred on the object's origin, not on its mesh
        b2e.Obj("shelf", gameflag=COLLIDES | b2e.OB_BOUNDS, bounds=b2e.BOUND_BOX,
                verts=cube(c=(0, 0, 0.5))[0], polys=p, obmat=obmat((4, 0, 0))),
        b2e.Obj("post", gameflag=COLLIDES | b2e.OB_BOUNDS, bounds=b2e.BOUND_CYLINDER, verts=v, polys=p,
                obmat=obmat((0, 6, 1), 0, (0.2, 0.2, 4))),
    )
    assert objs["crate"] == {"name": "crate", "shape": "box", "size": [1.0, 1.0, 1.0], "translate": [1.0, 2.0, 0.5]}
    sail = objs["sail"]
    assert sail["shape"] == "mesh" and sail["triangles"] == [0, 1, 2]
    assert sail["rotate"] == pytest.approx([0, 0, math.pi / 2], abs=1e-6)
    assert world_vertices(sail) == [pytest.approx(x, abs=1e-4) for x in ([3, 0, 0], [3, 2, 0], [3, 0, 1])]
    assert "Ground" not in objs
    assert objs["Floor"] == {"name": "Floor", "shape": "none", "translate": [0.0, 0.0, 0.0], "properties": {"Label": "floor"}}
    assert "mesh_visual" not in objs and objs["marker"]["shape"] == "none"
    assert "Scene_Script_Holder" not in objs  # MORSE's own, which morsim makes itself
    assert objs["ghost"]["shape"] == "none"
    assert objs["ball"]["shape"] == "sphere" and objs["ball"]["radius"] == 1.0
    assert objs["post"]["shape"] == "cylinder" and objs["post"]["radius"] == pytest.approx(0.1)
    assert objs["post"]["length"] == pytest.approx(4.0)
    assert objs["shelf"] == {"name": "shelf", "shape": "box", "size": [1.0, 1.0, 1.0], "translate": [4.0, 0.0, 0.0]}
    assert "mass" not in objs["crate"] and "mass" not in objs["ball"]


def test_rules_bodies_compounds_zones():
    v, p = cube()
    objs, zones, report = convert(
        b2e.Obj("box", gameflag=RIGID, verts=v, polys=p, mass=2.0, obmat=obmat((0, 0, 1), 0.5, (1, 2, 3)),
                props={"Object": True}),
        # no bounds: BGE's sphere of radius `inertia` (times the scale)
        b2e.Obj("pebble", gameflag=RIGID & ~b2e.OB_BOUNDS, verts=v, polys=p, inertia=0.3,
                obmat=obmat((2, 0, 1), 0, (2, 2, 2))),
        b2e.Obj("hull", gameflag=RIGID, bounds=b2e.BOUND_CONVEX_HULL, verts=v, polys=p),
        # a compound body: the root's mass, one box round its children's shapes
        b2e.Obj("cart", kind=b2e.OB_EMPTY, gameflag=RIGID | b2e.OB_CHILD, mass=3.0, obmat=obmat((10, 0, 0))),
        b2e.Obj("cart_a", gameflag=RIGID | b2e.OB_CHILD, verts=cube(c=(0, 0, 0.5))[0], polys=p, parent="cart",
                obmat=obmat((10, 0, 0))),
        b2e.Obj("cart_b", gameflag=RIGID | b2e.OB_CHILD, verts=v, polys=p, parent="cart", obmat=obmat((12, 0, 1))),
        # a compound of one child: that child's shape and place, the root's mass
        b2e.Obj("crate", kind=b2e.OB_EMPTY, gameflag=RIGID | b2e.OB_CHILD, mass=4.0, obmat=obmat((0, 9, 0)),
                props={"Object": True}),
        b2e.Obj("crate_bb", gameflag=RIGID | b2e.OB_CHILD, verts=v, polys=p, parent="crate",
                obmat=obmat((0, 9, 0.5), 0.3, (2, 1, 1))),
        # a body under a parent that is no compound: static
        b2e.Obj("ramp", kind=b2e.OB_EMPTY, gameflag=0, props={"Object": True}),
        b2e.Obj("ramp_bb", gameflag=RIGID, verts=v, polys=p, parent="ramp", obmat=obmat((0, -5, 1))),
        # (MORSE's Zone ignores the rotation: a 2 x 4 x 2 box, turned, is still 2 x 4 x 2)
        b2e.Obj("dock", gameflag=0, verts=v, polys=p, obmat=obmat((5, 0, 1), 0.7, (2, 4, 2)),
                props={"Zone_Tag": True, "Type": "Charging", "Rate": 2}),
    )
    box = objs["box"]
    assert box["shape"] == "box" and box["size"] == [1.0, 2.0, 3.0] and box["mass"] == 2.0
    assert box["rotate"] == pytest.approx([0, 0, 0.5]) and box["properties"] == {"Object": True}
    assert objs["pebble"]["shape"] == "sphere" and objs["pebble"]["radius"] == pytest.approx(0.6)
    assert objs["hull"]["shape"] == "box"
    assert objs["cart"]["shape"] == "box" and objs["cart"]["mass"] == 3.0
    # cart_a's box is centred on its origin (BGE's bounds), not on its mesh: z from -0.5 to 1.5
    assert objs["cart"]["size"] == [3.0, 1.0, 2.0] and objs["cart"]["translate"] == [11.0, 0.0, 0.5]
    assert "cart_a" not in objs and "cart_b" not in objs
    assert objs["crate"]["size"] == [2.0, 1.0, 1.0] and objs["crate"]["translate"] == [0.0, 9.0, 0.5]
    assert objs["crate"]["rotate"] == pytest.approx([0, 0, 0.3]) and objs["crate"]["mass"] == 4.0
    assert objs["crate"]["properties"] == {"Object": True} and "crate_bb" not in objs
    assert "mass" not in objs["ramp_bb"] and objs["ramp"]["shape"] == "none"
    assert zones == [{"name": "dock", "type": "Charging", "size": [2.0, 4.0, 2.0], "translate": [5.0, 0.0, 1.0],
                      "properties": {"Rate": 2}}]
    assert "dock" not in objs
    assert any("cart" in line and "compound" in line for line in report)


@pytest.mark.skipif(importlib.util.find_spec("scipy") is None, reason="convex hulls need scipy")
def test_rules_static_convex_hull():
    # an L-shaped prism: its hull fills the notch
    verts = [[x, y, z] for z in (0.5, 1.5) for x, y in ((0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2))]
    polys = [[0, 1, 2, 3, 4, 5], [6, 7, 8, 9, 10, 11]] + [[i, (i + 1) % 6, (i + 1) % 6 + 6, i + 6] for i in range(6)]
    objs, _, _ = convert(b2e.Obj("desk", gameflag=COLLIDES | b2e.OB_BOUNDS, bounds=b2e.BOUND_CONVEX_HULL,
                                 verts=verts, polys=polys))
    desk = objs["desk"]
    assert desk["shape"] == "mesh"
    pts = {tuple(p) for p in world_vertices(desk)}
    assert (1.0, 1.0, 0.5) not in pts and len(pts) == 10  # the notch's corner is inside the hull
    assert len(desk["triangles"]) // 3 == 16  # 10 points in convex position: 2 * 10 - 4 faces


def test_mirror():
    v, p = b2e.mirror([[1, 2, 3]], [[0, 0, 0]], [True, False, True])
    assert v == [[1, 2, 3], [-1, 2, 3], [1, 2, -3], [-1, 2, -3]]
    assert len(p) == 4
