#!/usr/bin/env python3
"""blend2env: MORSE's environments (Blender .blend files) to morsim's environment data.

MORSE shipped its worlds as Blender files (``data/environments/*.blend`` in MORSE's
repository, BSD licence). This tool reads them without Blender and writes, for each one, the
scene fragment that libmorsim embeds (``lib/api/environments/<name>.json``: ``morsim_scene``,
``objects`` and ``zones``, doc/scene-format.md): the static collision geometry and the passive
objects of the Game Engine scene, as the Blender Game Engine (BGE) that MORSE ran on would
have built its physics from it.

It is run by hand when the data is regenerated, never at build time::

    python3 -m venv /tmp/b2e && /tmp/b2e/bin/pip install blender-asset-tracer==1.23 scipy
    /tmp/b2e/bin/python tools/blend2env.py --morse /path/to/morse lib/api/environments

``--morse`` is a clone of MORSE's repository (a bare one works: the files are read with
``git cat-file``) or a folder holding ``data/environments``. Names not given: every environment
whose file reads (MORSE's repository has some that do not: they are reported and skipped).

Written against blender-asset-tracer 1.23 (the last release for Python < 3.13; 2.x reads the
same DNA) and scipy 1.17 (Qhull, for convex-hull collision bounds). The files are Blender
2.60 to 2.74 ones; the DNA (field names and layout) is read from each file, so other versions
read too as long as the fields below exist.

What is extracted, object by object of the scene (its ``base`` list, objects on the scene's
visible layers; BGE leaves the others out), with the object's world matrix (``obmat``, which
Blender stores: parents, parent-inverse, location, rotation, scale; checked against those,
a difference is reported):

* Physics comes from ``Object.gameflag`` (what BGE reads; ``body_type`` is the UI's cache of
  it): no ``OB_COLLISION`` is no collision (a visual: skipped); ``OB_GHOST``/``OB_SENSOR``
  collide with nothing (kept as shape ``none``, so their names and properties stay); with
  ``OB_DYNAMIC`` an object is a body (``mass``), else static geometry.
* The collision shape is BGE's: with ``OB_BOUNDS`` the bound type (``collision_boundtype``,
  ``boundtype`` before 2.61) gives a box, sphere, cylinder (cone and capsule: a cylinder),
  convex hull or triangle mesh; without it a static object is its triangle mesh and a dynamic
  one a sphere. As in BGE (its 2.6 manual: "All Collision Bounds are centered on this
  origin"), a primitive is centred on the object's origin: a box with the half-extents of the
  mesh's bounding box, a cylinder with the larger x/y one as radius, a sphere with the
  object's Radius (``inertia``) times its scale. A static triangle mesh that is a cuboid is
  written as a box. Dynamic shapes morsim cannot have (convex hulls, meshes) become the box
  of their vertices.
* Compound bodies (``OB_CHILD`` on a dynamic root and its children): one body, the root's
  name and mass, with its one child's shape, or the box round its children's shapes. A
  dynamic object parented to a non-compound parent is static (BGE suspends a parented body's
  dynamics).
* Meshes: ``mpoly``/``mloop`` (Blender >= 2.63) or ``mface``, polygons split in fans; the
  Mirror modifier is applied (BGE's physics used the modified mesh); other modifiers
  (Subsurf, Bevel) are not, the base mesh stands for them (reported).
* Geometry at or below the ground (every vertex at z <= 1 mm) is left out: morsim's ground is
  the infinite plane z = 0, which stands for MORSE's ground objects (an object left with no
  geometry and no game property is not written at all, e.g. ``Ground``).
* Game properties (``Object.prop``: bool, int, float, string, timer) as ``properties``.
* Zones: objects with the game property ``Zone_Tag`` (MORSE's ZoneManager), as the axis-aligned
  box MORSE's Zone computed: its vertices times the object's scale plus its position (the
  rotation ignored); ``type`` their ``Type``.
* Lamps, cameras, empties without properties: nothing (no physics in BGE).

The output keeps positions to 1e-6 m and mesh vertices to 1e-4 m; meshes are written inline
(``vertices``, ``triangles``), welded and without degenerate triangles.
"""
from __future__ import annotations

import argparse
import json
import math
import pathlib
import struct
import subprocess
import sys
import tempfile

# Object.gameflag bits (DNA_object_types.h, Blender 2.6x/2.7x)
OB_DYNAMIC = 1
OB_CHILD = 2
OB_GHOST = 512
OB_RIGID_BODY = 1024
OB_BOUNDS = 2048
OB_COLLISION = 65536
OB_SOFT_BODY = 0x20000
OB_SENSOR = 0x80000
# collision bound types
BOUND_BOX, BOUND_SPHERE, BOUND_CYLINDER, BOUND_CONE, BOUND_TRIANGLE_MESH, BOUND_CONVEX_HULL = 0, 1, 2, 3, 4, 5
BOUND_CAPSULE = 7
OB_MESH, OB_EMPTY = 1, 0
# ModifierData.mode / MirrorModifierData.flag
MODE_REALTIME = 1
MOD_MIR_AXIS = (1 << 3, 1 << 4, 1 << 5)
# bProperty.type
GPROP_BOOL, GPROP_INT, GPROP_FLOAT, GPROP_STRING, GPROP_TIME = 0, 1, 2, 3, 4

GROUND_Z = 1e-3  # geometry entirely at or below this is the ground's
VERTEX_DECIMALS = 4
POSE_DECIMALS = 6

# MORSE 1.4's data/environments, without .blend (lib/api/environments.c's list).
MORSE_ENVIRONMENTS = [
    "apartment", "empty", "human_tut/tutorial_scene", "indoors-1/boxes", "indoors-1/indoor-1",
    "laas/grande_salle", "land-1/buildings_1", "land-1/buildings_2", "land-1/rosace_1",
    "land-1/trees", "outdoors", "sandbox", "tum_kitchen/tum_kitchen", "water-1/deep_water",
    "water-1/water_scene",
]


# What MORSE's builder adds to every scene and get_scene_objects leaves out (supervision_services).
MORSE_OWN = {"Scene_Script_Holder", "CameraFP", "__default__cam__", "MORSE.Properties",
             "__morse_dt_analyser"}


def warn(msg):
    print("blend2env: " + msg, file=sys.stderr)


# ---------------------------------------------------------------------------------------------
# small linear algebra (3x3 row-major lists, 4x4 from Blender's column-major obmat)

def mat_from_obmat(obmat):
    """Blender's obmat[col][row] (BAT gives it flat, 16 floats) -> (3x3 rows, translation)."""
    if len(obmat) == 16:
        obmat = [obmat[4 * c:4 * c + 4] for c in range(4)]
    m3 = [[obmat[c][r] for c in range(3)] for r in range(3)]
    return m3, [obmat[3][0], obmat[3][1], obmat[3][2]]


def mul3(a, v):
    return [a[0][0] * v[0] + a[0][1] * v[1] + a[0][2] * v[2],
            a[1][0] * v[0] + a[1][1] * v[1] + a[1][2] * v[2],
            a[2][0] * v[0] + a[2][1] * v[1] + a[2][2] * v[2]]


def transpose(a):
    return [[a[c][r] for c in range(3)] for r in range(3)]


def matmul(a, b):
    return [[sum(a[r][k] * b[k][c] for k in range(3)) for c in range(3)] for r in range(3)]


def rotation_of(m3):
    """The rotation of a matrix that may scale (and shear): its columns, Gram-Schmidt in x, y
    order (what Blender's mat3_to_rot_size does for an unsheared matrix), right-handed."""
    cols = [[m3[r][c] for r in range(3)] for c in range(3)]

    def norm(v):
        n = math.sqrt(sum(x * x for x in v))
        return [x / n for x in v] if n > 1e-12 else None

    def sub(a, b, k):
        return [a[i] - k * b[i] for i in range(3)]

    def dot(a, b):
        return sum(a[i] * b[i] for i in range(3))

    x = norm(cols[0]) or [1.0, 0.0, 0.0]
    y = norm(sub(cols[1], x, dot(cols[1], x))) or ([0.0, 1.0, 0.0] if abs(x[1]) < 0.9 else [0.0, 0.0, 1.0])
    y = norm(sub(y, x, dot(y, x)))
    z = [x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2], x[0] * y[1] - x[1] * y[0]]
    return [[x[r], y[r], z[r]] for r in range(3)]


def euler_xyz(R):
    """Blender's Euler XYZ (R = Rz Ry Rx) of a rotation matrix: (x, y, z) radians."""
    cy = math.hypot(R[0][0], R[1][0])
    if cy > 1e-9:
        return (math.atan2(R[2][1], R[2][2]), math.atan2(-R[2][0], cy), math.atan2(R[1][0], R[0][0]))
    return (math.atan2(-R[1][2], R[1][1]), math.atan2(-R[2][0], cy), 0.0)


# ---------------------------------------------------------------------------------------------
# reading the .blend through blender-asset-tracer

def listbase(block, path):
    item = block.get_pointer(path)
    while item:
        yield item
        item = item.get_pointer(b"next")


def has_field(block, name):
    return any(f.name.name_only == name for f in block.dna_type.fields)


def field_offset(bf, struct_name, name):
    st = bf.struct(struct_name)
    _, off = st.field_from_path(bf.header.pointer_size, name)
    return off


def array_records(block, struct_name):
    """The raw bytes of each element of an array block."""
    bf = block.bfile
    size = bf.struct(struct_name).size
    data = block.raw_data()
    n = len(data) // size
    return [data[i * size:(i + 1) * size] for i in range(n)]


def game_properties(ob):
    endian = ob.bfile.header.endian_str.decode()
    props = {}
    for pr in listbase(ob, (b"prop", b"first")):
        name = pr.get(b"name", as_str=True)
        kind = pr.get(b"type")
        data = pr.get(b"data")
        if kind == GPROP_STRING:
            s = pr.get_pointer(b"poin")
            value = bytes(s.raw_data()).split(b"\0")[0].decode("utf-8", "replace") if s else ""
        elif kind in (GPROP_FLOAT, GPROP_TIME):
            value = struct.unpack(endian + "f", struct.pack(endian + "i", data))[0]
            value = float(f"{value:.7g}")
        elif kind == GPROP_BOOL:
            value = bool(data)
        else:
            value = int(data)
        props[name] = value
    return props


def mesh_faces(me):
    """(vertices [[x, y, z]], polygons [[i, ...]]) of a Mesh block, in its local frame."""
    bf = me.bfile
    endian = bf.header.endian_str.decode()
    verts = []
    mvert = me.get_pointer(b"mvert")
    if mvert:
        co = field_offset(bf, b"MVert", b"co")
        for rec in array_records(mvert, b"MVert"):
            verts.append(list(struct.unpack_from(endian + "3f", rec, co)))
    polys = []
    totpoly = me.get(b"totpoly") if has_field(me, b"totpoly") else 0
    if totpoly:
        loops = []
        lo = field_offset(bf, b"MLoop", b"v")
        for rec in array_records(me.get_pointer(b"mloop"), b"MLoop"):
            loops.append(struct.unpack_from(endian + "I", rec, lo)[0])
        ls = field_offset(bf, b"MPoly", b"loopstart")
        tl = field_offset(bf, b"MPoly", b"totloop")
        for rec in array_records(me.get_pointer(b"mpoly"), b"MPoly"):
            start = struct.unpack_from(endian + "i", rec, ls)[0]
            count = struct.unpack_from(endian + "i", rec, tl)[0]
            polys.append(loops[start:start + count])
    else:
        mface = me.get_pointer(b"mface")
        if mface:
            offs = [field_offset(bf, b"MFace", n) for n in (b"v1", b"v2", b"v3", b"v4")]
            for rec in array_records(mface, b"MFace"):
                v = [struct.unpack_from(endian + "I", rec, o)[0] for o in offs]
                polys.append(v if v[3] != 0 else v[:3])  # v4 == 0: a triangle (Blender's rule)
    n = len(verts)
    polys = [p for p in polys if len(p) >= 3 and all(0 <= i < n for i in p)]
    return verts, polys


def modifiers(ob):
    md = ob.get_pointer((b"modifiers", b"first"))
    while md:
        yield md
        md = md.get_pointer((b"modifier", b"next"))


def mirror(verts, polys, axes):
    """Blender's Mirror modifier (no merge, no clipping): a mirrored copy per axis, in x, y, z
    order, each mirroring what the previous ones made."""
    for axis in range(3):
        if axes[axis]:
            n = len(verts)
            verts = verts + [[-c if k == axis else c for k, c in enumerate(v)] for v in verts]
            polys = polys + [[i + n for i in reversed(p)] for p in polys]
    return verts, polys


def apply_modifiers(ob, verts, polys, report):
    for md in modifiers(ob):
        kind = md.dna_type_name
        if not md.get((b"modifier", b"mode")) & MODE_REALTIME:
            continue
        if kind == "MirrorModifierData":
            if md.get_pointer(b"mirror_ob"):
                report.append(f"{obname(ob)}: Mirror about another object not applied")
                continue
            flag = md.get(b"flag")
            verts, polys = mirror(verts, polys, [bool(flag & MOD_MIR_AXIS[a]) for a in range(3)])
        else:
            report.append(f"{obname(ob)}: {kind.replace('ModifierData', '')} not applied (base mesh used)")
    return verts, polys


def obname(ob):
    return ob.id_name[2:].decode("utf-8", "replace")


def bound_type(ob):
    if has_field(ob, b"collision_boundtype"):
        return ob.get(b"collision_boundtype")
    return ob.get(b"boundtype")


def material_friction(me):
    """The friction of the mesh's first material (BGE used each material's), or None."""
    if not me or not me.get(b"totcol"):
        return None
    mats = list(me.iter_array_of_pointers(b"mat", 1))
    ma = mats[0] if mats else None
    if ma is None or not has_field(ma, b"friction"):
        return None
    return float(f"{ma.get(b'friction'):.6g}")


# ---------------------------------------------------------------------------------------------
# geometry

def rnd(x, d):
    v = round(x, d)
    return 0.0 if v == 0 else v


def bbox(points):
    lo = [min(p[i] for p in points) for i in range(3)]
    hi = [max(p[i] for p in points) for i in range(3)]
    return lo, hi


def triangles_of(polys):
    out = []
    for p in polys:
        for k in range(1, len(p) - 1):
            out.append((p[0], p[k], p[k + 1]))
    return out


def convex_hull(points):
    from scipy.spatial import ConvexHull  # imported here: only convex-hull bounds need it
    import numpy as np

    hull = ConvexHull(np.array(points))
    return [list(map(float, v)) for v in hull.points], [tuple(int(i) for i in s) for s in hull.simplices]


def weld(verts, tris):
    """Rounds vertices to VERTEX_DECIMALS, merges equal ones, drops degenerate triangles."""
    index = {}
    out_v = []
    remap = []
    for v in verts:
        key = tuple(rnd(c, VERTEX_DECIMALS) for c in v)
        if key not in index:
            index[key] = len(out_v)
            out_v.append(key)
        remap.append(index[key])
    out_t = []
    seen = set()
    for t in tris:
        a, b, c = (remap[i] for i in t)
        if a == b or b == c or a == c:
            continue
        pa, pb, pc = out_v[a], out_v[b], out_v[c]
        u = [pb[i] - pa[i] for i in range(3)]
        w = [pc[i] - pa[i] for i in range(3)]
        cross = [u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]]
        if math.sqrt(sum(x * x for x in cross)) < 1e-9:
            continue
        key = tuple(sorted((a, b, c)))
        if key in seen:  # the same triangle twice (two-sided faces, mirrored seams)
            continue
        seen.add(key)
        out_t.append((a, b, c))
    used = sorted({i for t in out_t for i in t})
    new = {old: k for k, old in enumerate(used)}
    return [list(out_v[i]) for i in used], [[new[i] for i in t] for t in out_t]


def is_cuboid(points, lo, hi):
    """8 distinct points, each a corner of the box [lo, hi]."""
    uniq = {tuple(rnd(c, VERTEX_DECIMALS) for c in p) for p in points}
    if len(uniq) != 8:
        return False
    tol = 1e-4 + 1e-6 * max(abs(c) for c in lo + hi)
    corners = set()
    for p in uniq:
        key = []
        for i in range(3):
            if abs(p[i] - lo[i]) <= tol:
                key.append(0)
            elif abs(p[i] - hi[i]) <= tol:
                key.append(1)
            else:
                return False
        corners.add(tuple(key))
    return len(corners) == 8


class Placed:
    """An object's geometry in its pose frame: pose (position, rotation) and local points."""

    def __init__(self, obmat):
        self.m3, self.t = mat_from_obmat(obmat)
        self.R = rotation_of(self.m3)
        self.RtM = matmul(transpose(self.R), self.m3)  # mesh local -> pose frame (scale, shear)

    def to_frame(self, v):
        return mul3(self.RtM, v)

    def to_world(self, p):
        w = mul3(self.R, p)
        return [w[i] + self.t[i] for i in range(3)]


# ---------------------------------------------------------------------------------------------
# conversion

def pose_entry(entry, R, t):
    entry["translate"] = [rnd(c, POSE_DECIMALS) for c in t]
    e = euler_xyz(R)
    if any(abs(a) > 1e-9 for a in e):
        entry["rotate"] = [rnd(a, POSE_DECIMALS) for a in e]


def primitive(entry, kind, lo, hi, frame, R, centre=None):
    """A box/sphere/cylinder of half-extents (hi - lo) / 2 in `frame`'s coordinates, centred on
    `centre` of that frame (default: the middle of [lo, hi]). A sphere's radius is the largest
    half-extent, a cylinder's the larger of x and y; its length is along z."""
    half = [(hi[i] - lo[i]) / 2 for i in range(3)]
    centre = frame.to_world(centre if centre is not None else [(hi[i] + lo[i]) / 2 for i in range(3)])
    mn = 0.0005  # the format's smallest size is 1 mm: a flat box gets that thickness
    if kind == "box":
        entry["shape"] = "box"
        entry["size"] = [rnd(max(2 * h, 2 * mn), POSE_DECIMALS) for h in half]
    elif kind == "sphere":
        entry["shape"] = "sphere"
        entry["radius"] = rnd(max(max(half), mn), POSE_DECIMALS)
    else:
        entry["shape"] = "cylinder"
        entry["radius"] = rnd(max(max(half[0], half[1]), mn), POSE_DECIMALS)
        entry["length"] = rnd(max(2 * half[2], 2 * mn), POSE_DECIMALS)
    pose_entry(entry, R, centre)


def bound_primitive(o, placed, pts, bounds):
    """BGE's primitive bounds of an object (the 2.6 manual: "All Collision Bounds are centered
    on [the object's] origin"): (kind, lo, hi) in its pose frame, centred on 0. A box has the
    half-extents of its mesh's bounding box, a cylinder (cone, capsule) the larger of the x and
    y ones as radius and the z one as half its length, a sphere (and a body with no bounds) the
    object's Radius times its scale. None for hulls and meshes."""
    if bounds in (BOUND_BOX, BOUND_CYLINDER, BOUND_CONE, BOUND_CAPSULE):
        lo, hi = bbox(pts)
        half = [(hi[i] - lo[i]) / 2 for i in range(3)]
        if bounds != BOUND_BOX:
            half[0] = half[1] = max(half[0], half[1])
        return ("box" if bounds == BOUND_BOX else "cylinder"), [-h for h in half], half
    if bounds == BOUND_SPHERE or bounds is None:
        scale = max(math.sqrt(sum(placed.m3[r][c] ** 2 for r in range(3))) for c in range(3))
        r = o.inertia * scale
        return "sphere", [-r] * 3, [r] * 3
    return None


def above_ground(points_world):
    return any(p[2] > GROUND_Z for p in points_world)


class Obj:
    """What the conversion needs of one Blender object (read_scene makes them from the file;
    tests make them by hand)."""

    def __init__(self, name, kind=OB_MESH, gameflag=0, bounds=BOUND_BOX, obmat=None, mass=1.0,
                 inertia=1.0, props=None, verts=None, polys=None, parent=None, friction=None):
        self.name = name
        self.kind = kind              # OB_MESH, OB_EMPTY, ...
        self.gameflag = gameflag
        self.bounds = bounds          # the collision bound type (used with OB_BOUNDS)
        self.obmat = obmat or [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]
        self.mass = mass
        self.inertia = inertia        # BGE's "Radius"
        self.props = props or {}
        self.verts = verts or []      # the mesh in the object's frame, modifiers applied
        self.polys = polys or []
        self.parent = parent          # the parent's name (an object of the list) or None
        self.friction = friction      # its first material's, or None


def euler_matrix(rot):
    """R = Rz Ry Rx of Blender's Euler XYZ."""
    cx, sx, cy, sy, cz, sz = (math.cos(rot[0]), math.sin(rot[0]), math.cos(rot[1]), math.sin(rot[1]),
                              math.cos(rot[2]), math.sin(rot[2]))
    return [[cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx],
            [sz * cy, sz * sy * sx + cz * cx, sz * sy * cx - cz * sx],
            [-sy, cy * sx, cy * cx]]


def check_obmat(o, report):
    """Blender saves each object's world matrix (obmat); this checks it against what its
    parent's, its parent-inverse and its own location, rotation (Euler XYZ only) and scale
    give, so that a stale one would be reported."""
    if not has_field(o, b"rotmode") or o.get(b"rotmode") != 1:
        return

    def m4(flat):  # column-major, flat -> rows
        return [[flat[4 * c + r] for c in range(4)] for r in range(4)]

    def mul4(a, b):
        return [[sum(a[r][k] * b[k][c] for k in range(4)) for c in range(4)] for r in range(4)]

    R = euler_matrix(o.get(b"rot"))
    size, loc, dloc = o.get(b"size"), o.get(b"loc"), o.get(b"dloc")
    local = [[R[r][c] * size[c] for c in range(3)] + [loc[r] + dloc[r]] for r in range(3)] + [[0, 0, 0, 1]]
    par = o.get_pointer(b"parent")
    world = mul4(mul4(m4(par.get(b"obmat")), m4(o.get(b"parentinv"))), local) if par else local
    saved = m4(o.get(b"obmat"))
    if max(abs(world[r][c] - saved[r][c]) for r in range(4) for c in range(4)) > 1e-3:
        report.append(f"{obname(o)}: its saved world matrix differs from its transforms' (used as saved)")


def read_scene(bf, report):
    """The Obj of every object of the file's (first) scene on its visible layers."""
    scenes = bf.find_blocks_from_code(b"SC")
    if not scenes:
        raise ValueError("no scene")
    sc = scenes[0]
    lay = sc.get(b"lay")
    obs = [b.get_pointer(b"object") for b in listbase(sc, (b"base", b"first"))]
    obs = [o for o in obs if o and o.get(b"lay") & lay]
    names = {o.id_name for o in obs}
    out = []
    for o in obs:
        me = o.get_pointer(b"data") if o.get(b"type") == OB_MESH else None
        verts, polys = mesh_faces(me) if me else ([], [])
        if me:
            verts, polys = apply_modifiers(o, verts, polys, report)
        check_obmat(o, report)
        par = o.get_pointer(b"parent")
        out.append(Obj(obname(o), kind=o.get(b"type"), gameflag=o.get(b"gameflag"),
                       bounds=bound_type(o), obmat=o.get(b"obmat"), mass=o.get(b"mass"),
                       inertia=o.get(b"inertia"), props=game_properties(o), verts=verts,
                       polys=polys, parent=obname(par) if par and par.id_name in names else None,
                       friction=material_friction(me) if me else None))
    return out


def convert(bf, name):
    report = []
    doc = convert_objects(read_scene(bf, report), report)
    return doc, report


def convert_objects(objs, report):
    """The scene fragment of a list of Obj (BGE's rules: the module's docstring)."""
    by_name = {o.name: o for o in objs}
    children = {}
    for o in objs:
        if o.parent:
            children.setdefault(o.parent, []).append(o)

    def root_of(o):
        while o.parent:
            o = by_name[o.parent]
        return o

    def compound_root(o):
        """The compound body `o`'s shape belongs to (BGE's rule), or None."""
        if not o.parent:
            return None
        root = root_of(o)
        if o.parent != root.name:
            return None
        f = root.gameflag
        if (f & (OB_DYNAMIC | OB_COLLISION)) and (f & OB_CHILD) and (o.gameflag & OB_CHILD):
            return root
        return None

    def geometry(o, frame):
        """(points of o's mesh in `frame`'s pose frame, triangles)."""
        own = Placed(o.obmat)
        pts = []
        for v in o.verts:
            w = mul3(own.m3, v)
            w = [w[i] + own.t[i] - frame.t[i] for i in range(3)]
            pts.append(mul3(transpose(frame.R), w))
        return pts, triangles_of(o.polys)

    def marker(entry, placed, props):
        entry["shape"] = "none"
        pose_entry(entry, placed.R, placed.t)
        if props:
            entry["properties"] = props
        return entry

    objects, zones = [], []
    for o in objs:
        if o.name in MORSE_OWN:
            report.append(f"{o.name}: MORSE's own object, left out (morsim makes its own)")
            continue
        f, props, placed = o.gameflag, o.props, Placed(o.obmat)
        entry = {"name": o.name}
        if "Zone_Tag" in props:
            # MORSE's Zone: its vertices times the object's scale plus its position, the
            # rotation ignored ("we assume there is no rotation"), an axis-aligned box
            if not o.verts:
                report.append(f"{o.name}: a zone without a mesh, left out")
                continue
            scale = [math.sqrt(sum(placed.m3[r][c] ** 2 for r in range(3))) for c in range(3)]
            world = [[placed.t[i] + v[i] * scale[i] for i in range(3)] for v in o.verts]
            lo, hi = bbox(world)
            z = {"name": o.name, "type": str(props.get("Type", ""))}
            z["size"] = [rnd(max(hi[i] - lo[i], 0.001), POSE_DECIMALS) for i in range(3)]
            z["translate"] = [rnd((hi[i] + lo[i]) / 2, POSE_DECIMALS) for i in range(3)]
            rest = {k: v for k, v in props.items() if k not in ("Zone_Tag", "Type")}
            if rest:
                z["properties"] = rest
            zones.append(z)
            continue
        if compound_root(o) is not None:
            continue  # part of its root's body
        if not f & OB_COLLISION:  # no physics: a name and properties only, if it has any
            if props:
                objects.append(marker(entry, placed, props))
            continue
        if f & (OB_GHOST | OB_SENSOR):  # BGE's rays saw it, nothing collided with it
            objects.append(marker(entry, placed, props))
            report.append(f"{o.name}: ghost/sensor, written without geometry")
            continue
        dynamic = bool(f & OB_DYNAMIC) and not f & OB_SOFT_BODY
        if dynamic and o.parent:
            dynamic = False
            report.append(f"{o.name}: a body parented to {o.parent} (not a compound): static, as BGE made it")
        compound = dynamic and bool(f & OB_CHILD)
        pts, tris = geometry(o, placed)
        bounds = o.bounds if f & OB_BOUNDS else None
        parts = [c for c in children.get(o.name, []) if compound_root(c) is not None and c.gameflag & OB_COLLISION]
        if compound and not pts and len(parts) == 1 and parts[0].verts:
            # a compound of one shape (apartment's IKEAShelf): that shape, with the root's mass
            c = parts[0]
            cpl = Placed(c.obmat)
            prim = bound_primitive(c, cpl, [cpl.to_frame(v) for v in c.verts],
                                   c.bounds if c.gameflag & OB_BOUNDS else None)
            if prim:
                primitive(entry, prim[0], prim[1], prim[2], cpl, cpl.R, centre=[0, 0, 0])
                entry["mass"] = rnd(o.mass, POSE_DECIMALS)
                if props:
                    entry["properties"] = props
                objects.append(entry)
                report.append(f"{o.name}: a compound of one shape, {c.name}'s")
                continue
        if compound:  # the root's own mesh and every child's shape, in the root's frame
            for c in parts:
                cp, _ = geometry(c, Placed(c.obmat))
                prim = bound_primitive(c, Placed(c.obmat), cp, c.bounds if c.gameflag & OB_BOUNDS else None) if cp else None
                if prim:  # its primitive's corners, through the world into the root's frame
                    lo, hi = prim[1], prim[2]
                    cp = [[(lo, hi)[i >> k & 1][k] for k in range(3)] for i in range(8)]
                    cpl = Placed(c.obmat)
                    cp = [mul3(transpose(placed.R), [w - t for w, t in zip(cpl.to_world(q), placed.t)]) for q in cp]
                else:
                    cp = geometry(c, placed)[0]
                pts = pts + cp
        if not pts:
            if props:
                objects.append(marker(entry, placed, props))
            continue
        if not dynamic and not above_ground([placed.to_world(p) for p in pts]):
            if props:
                objects.append(marker(entry, placed, props))
            continue  # the ground's
        lo, hi = bbox(pts)
        if dynamic:
            prim = None if compound else bound_primitive(o, placed, pts, bounds)
            if prim:
                primitive(entry, prim[0], prim[1], prim[2], placed, placed.R, centre=[0, 0, 0])
            else:  # morsim's bodies are primitives: the box round it
                report.append(f"{o.name}: a dynamic {'compound' if compound else 'hull/mesh'} as the box of its bounds")
                primitive(entry, "box", lo, hi, placed, placed.R)
            entry["mass"] = rnd(o.mass, POSE_DECIMALS)
        elif bounds in (BOUND_BOX, BOUND_SPHERE, BOUND_CYLINDER, BOUND_CONE, BOUND_CAPSULE):
            prim = bound_primitive(o, placed, pts, bounds)
            primitive(entry, prim[0], prim[1], prim[2], placed, placed.R, centre=[0, 0, 0])
        else:
            if bounds == BOUND_CONVEX_HULL:
                pts, tris = convex_hull(pts)
            if is_cuboid(pts, lo, hi):
                primitive(entry, "box", lo, hi, placed, placed.R)
            else:
                # triangles at or below the ground are the ground's
                keep = [t for t in tris if any(placed.to_world(pts[i])[2] > GROUND_Z for i in t)]
                v, t = weld(pts, keep)
                if not t:
                    continue
                entry["shape"] = "mesh"
                pose_entry(entry, placed.R, placed.t)
                entry["vertices"] = [c for p in v for c in p]
                entry["triangles"] = [i for tri in t for i in tri]
        if o.friction is not None and abs(o.friction - 0.5) > 1e-6:
            entry["friction"] = o.friction
        if props:
            entry["properties"] = props
        objects.append(entry)
    objects.sort(key=lambda e: e["name"])  # Blender's outliner order, stable across saves
    zones.sort(key=lambda e: e["name"])
    return {"morsim_scene": 1, "objects": objects, "zones": zones}


# ---------------------------------------------------------------------------------------------
# output

def number(x):
    if isinstance(x, bool):
        return "true" if x else "false"
    if isinstance(x, int):
        return str(x)
    text = repr(float(x))
    if text.endswith(".0") and "e" not in text:
        return text
    return text


def dump(doc):
    """One object per line; long vertex/index lists wrapped."""
    def value(v):
        if isinstance(v, (list, tuple)) and len(v) > 24:
            parts = [number(x) for x in v]
            lines, line = [], []
            width = 0
            for p in parts:
                if width + len(p) > 96 and line:
                    lines.append(", ".join(line))
                    line, width = [], 0
                line.append(p)
                width += len(p) + 2
            lines.append(", ".join(line))
            return "[\n      " + ",\n      ".join(lines) + "]"
        if isinstance(v, (list, tuple)):
            return "[" + ", ".join(value(x) for x in v) + "]"
        if isinstance(v, dict):
            return "{" + ", ".join(json.dumps(k) + ": " + value(x) for k, x in v.items()) + "}"
        if isinstance(v, str):
            return json.dumps(v, ensure_ascii=False)
        return number(v)

    out = ['{\n  "morsim_scene": 1,\n']
    for key in ("objects", "zones"):
        items = doc[key]
        if not items:
            out.append(f'  "{key}": []' + (",\n" if key == "objects" else "\n"))
            continue
        out.append(f'  "{key}": [\n')
        out.append(",\n".join("    " + value(e) for e in items))
        out.append("\n  ]" + (",\n" if key == "objects" else "\n"))
    out.append("}\n")
    text = "".join(out)
    json.loads(text)  # it must read back
    return text


def blend_paths(morse, names, tmp):
    """name -> path of a readable local copy (None when absent/unreadable)."""
    morse = pathlib.Path(morse)
    found = {}
    for n in names:
        rel = f"data/environments/{n}.blend"
        if (morse / rel).is_file():
            found[n] = morse / rel
            continue
        git = ["git", "-C", str(morse)]
        try:
            data = subprocess.run(git + ["cat-file", "blob", f"HEAD:{rel}"], capture_output=True,
                                  check=True, timeout=120).stdout
        except (subprocess.CalledProcessError, OSError, subprocess.TimeoutExpired):
            found[n] = None
            continue
        out = pathlib.Path(tmp) / (n.replace("/", "__") + ".blend")
        out.write_bytes(data)
        found[n] = out
    return found


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--morse", required=True, help="MORSE's repository (a clone, bare or not) or a folder with data/environments")
    ap.add_argument("out", help="the folder to write <name>.json into (lib/api/environments)")
    ap.add_argument("names", nargs="*", help="environments (default: every one of MORSE's that reads)")
    args = ap.parse_args(argv)
    from blender_asset_tracer import blendfile

    names = args.names or MORSE_ENVIRONMENTS
    status = 0
    with tempfile.TemporaryDirectory() as tmp:
        paths = blend_paths(args.morse, names, tmp)
        for n in names:
            p = paths.get(n)
            if p is None:
                warn(f"{n}: no file in {args.morse}")
                continue
            try:
                bf = blendfile.BlendFile(pathlib.Path(p))
            except Exception as exc:  # BAT's errors for a file that is not a .blend
                warn(f"{n}: does not read ({exc.__class__.__name__}: {exc}), skipped")
                continue
            try:
                doc, report = convert(bf, n)
            finally:
                bf.close()
            text = dump(doc)
            dest = pathlib.Path(args.out) / f"{n}.json"
            dest.parent.mkdir(parents=True, exist_ok=True)
            dest.write_text(text)
            tris = sum(len(o.get("triangles", [])) // 3 for o in doc["objects"])
            print(f"{n}: {len(doc['objects'])} objects, {len(doc['zones'])} zones, {tris} triangles, "
                  f"{len(text)} bytes -> {dest}")
            for line in report:
                print(f"  {line}")
    return status


if __name__ == "__main__":
    sys.exit(main())
