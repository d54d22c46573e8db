#!/usr/bin/env python3
"""Writes the seed corpora under tests/fuzz/corpus/ from the examples of the
MORSE socket reference (§1.2-1.6 request lines and answers, §2.3 stream
lines, §7.2 pymorse's bytes), doc/scene-format.md and doc/fleet-streams.md
(fleet command lines, scenes with "fleets").

Run it again after changing it; it rewrites only the seed-*.bin files it
owns (crash reproducers saved next to them are kept).

Request and stream seeds start with the chunking header of fuzz_common.h:
byte 0 = (limit << 4) | (space << 3) | nsizes, then nsizes chunk-size
bytes (size - 1), then the payload.
"""
import json
import os

HERE = os.path.dirname(os.path.abspath(__file__))
CORPUS = os.path.join(HERE, "corpus")


def hdr(sizes=(), space=0, limit=15):
    return bytes([(limit << 4) | (space << 3) | len(sizes)] + [s - 1 for s in sizes])


def write(target, items):
    d = os.path.join(CORPUS, target)
    os.makedirs(d, exist_ok=True)
    for f in os.listdir(d):
        if f.startswith("seed-"):
            os.remove(os.path.join(d, f))
    for i, data in enumerate(items):
        with open(os.path.join(d, "seed-%03d.bin" % i), "wb") as f:
            f.write(data)


# The chunkings each payload is tried with: whole; one byte a read; odd
# sizes through space()/commit(); a 256-byte limit that long lines cross.
CHUNKINGS = [hdr(), hdr((1,)), hdr((3, 7, 2), space=1), hdr((16, 255), limit=0), hdr((64,), space=1, limit=2)]

REQUESTS = [
    # reference §1.6 and §1.2
    b"1 robot.motion get_status\n",
    b"2 robot.motion set_speed [1.0, 0.5]\n",
    b"7 robot.motion nosuch []\n",
    b"   id1 \t robi.wp \t get_status  \n",
    b"15 robi.wp setdest [1, 2, 0]\r\n",
    b"lonely\n",
    b"\n",
    b"a4 cancel\n",
    b"id cancel extra\n",
    b"9 robot.motion set_speed (1, 2)\n",
    b"10 robot.motion set_speed [1, 2] x\n",
    b"id simulation\n",
    b'11 robot.motion set_speed {"v":1,"w":2}\n',
    b'12 robot.motion set_speed "ab"\n',
    b"13 robot.motion set_speed 5\n",
    b"14 robot.motion set_speed true\n",
    b"15 robot.motion set_speed null\n",
    b"16 robot.motion set_speed []\n17 robot.motion set_speed [0, 0]\n",
    b"18 robi.wp setdest [1, 2]\n",
    b"19 robi.wp goto [1, 2, 3, 4, 5, 6]\n",
    # pymorse's connect and later requests (§7.2)
    b'0 simulation details []\n1 simulation get_stream_port ["robot.motion"]\n'
    b'2 simulation get_stream_port ["robot.pose"]\n',
    b"3 time now []\n4 time sleep [0.01]\n5 robi.wp goto [1.0, 2.0, 0.0]\n5 cancel\n",
    # async conflicts (§1.5)
    b"t1 time sleep [0.01]\nt2 time sleep [0.01]\nt1 cancel\n",
    b"a2 robi.wp goto [5, 0, 0]\na3 robi.wp goto [1, 0, 0]\na3 cancel\na3 cancel\n",
    # every simulation and time service, right and wrong arities
    b"1 simulation list_robots\n2 simulation list_streams []\n3 simulation get_all_stream_ports\n"
    b"4 simulation get_scene_objects\n5 simulation reset_objects\n6 simulation suspend_dynamics\n"
    b"7 simulation restore_dynamics\n",
    b'1 simulation activate ["robot.motion"]\n2 simulation deactivate ["robot.motion"]\n'
    b'3 simulation activate ["nope"]\n4 simulation activate\n5 simulation activate [1, 2]\n',
    b'1 simulation set_object_position ["robot", [1, 2, 0.1]]\n'
    b'2 simulation set_object_position ["robot", [1, 2, 0.1], [0, 0, 1.57]]\n'
    b'3 simulation set_object_position ["robot", [1e308, 1e308, 1e308]]\n',
    b'1 simulation set_object_dynamics ["robot", false]\n2 simulation set_object_visibility ["robot", true, false]\n'
    b'3 simulation set_log_level ["robot", "X"]\n4 simulation set_log_level ["robot", "debug"]\n',
    b"1 time mode\n2 time statistics\n3 time set_time_scale [2]\n4 time set_time_scale [0]\n5 time sleep\n",
    b'1 robot.pose get_local_data\n2 robot.motion get_properties\n3 robot.motion get_configurations\n'
    b'4 robot.motion set_property ["ControlType", "Position"]\n5 robot.motion set_property ["Nope", 1]\n'
    b"6 robi get_configurations\n7 robi.wp stop\n8 robi.wp resume\n",
    b"1 simulation quit\n2 time now\n",
    # hostile bytes (§8)
    b"x\xff simulation details\n",
    b"1 simulation \xc0\xaf\n",
    b"1\x00 simulation details\n",
    b"1 robot.motion set_speed [1e999, -1e999]\n",
    b"1 robot.motion set_speed " + b"[" * 2000 + b"]" * 2000 + b"\n",
    b"1 robot.motion set_speed [\"\\ud800\", \"\\u0000\"]\n",
    b"partial robot.motion set_speed [1,",
    b"big " + b"x" * 3000 + b"\n",
]

STREAM_LINES = [
    b'{"v": 1.0, "w": 0.5}\n',
    b'{"v": 3}\n',
    b'{"x": 1.0, "y": 2.0, "z": 0.0, "tolerance": 0.5, "speed": 1.0}\n',
    b'{"v": 1}\n{"v": 2}\n{"w": 0.1}\n',
    b'{"v": 1, "w"',
    b': 2}\n',
    b"[1, 2]\n",
    b"5\n",
    b"null\n",
    b'{"v": "fast", "w": null, "x": [1, 2, 3]}\n',
    b'{"v": 1e999, "w": -1e999}\n',
    b'{"x": 1e308, "y": -1e308, "speed": 1e308}\n',
    b'{"v": NaN}\n{"v": Infinity}\n',
    b"not json\n",
    b'{"v": 1.0}\r\n\r\n\n',
    b'{"v": 1}' + b" " * 600 + b"\n",
    b"{" * 2000 + b"}" * 2000 + b"\n",
    b'{"\xff": 1, "v": "\xc3\x28"}\n',
    b'{"v": 1, "v": 2, "v": "x"}\n',
    b'{"timestamp": 0.0, "x": 1.5, "y": 1e-07, "z": 0, "big": 123456789.0, "i": 100, "b": true, "n": null, "lst": [0.1, 2]}\n',
]

PARAM_TEXTS = [b"", b"[]", b"null", b"0", b'""', b"false", b"[1.0, 0.5]", b"[1, 2, 3]",
               b'["robot.motion"]', b'["robot", [1, 2, 3]]', b'["robot", [1, 2, 3], [0, 0, 1]]',
               b'["robot", true, false]', b'["robot", "debug"]', b'["ControlType", "Position"]',
               b"[1, 2, 3, 0.5, 1.0]", b"[1, 2, 3, 4, 5, 6]", b'{"v": 1, "w": 2}', b'"ab"', b"5",
               b"true", b"(1, 2)", b"[1, 2] x", b"[1e999]", b"[NaN]", b"[9007199254740993]",
               b"[[1, 2]]", b"[" * 300 + b"]" * 300, b'["\\u00e9", "\\ud83d\\ude00"]']

SCENE_DOC = {
    "morsim_scene": 1,
    "environment": {"name": "empty", "time_strategy": "realtime", "tick_rate": 60,
                    "time_scale": 1.0, "relative_time": False, "gravity": 9.81,
                    "time_sync": False, "sync_port": 6000,
                    "properties": {"longitude": 43.6, "latitude": 1.43, "altitude": 135.0}},
    "robots": [{
        "name": "robot", "type": "ATRV", "translate": [0.0, 0.0, 0.0], "rotate": [0.0, 0.0, 0.0],
        "properties": {"mass": 20.0}, "services": False,
        "components": [{"name": "robot.pose", "type": "Pose", "pose": [0.0] * 6,
                        "frequency": 60, "level": None, "properties": {},
                        "stream": {"port": 0}, "services": True}]}],
}
SCENE_DEFAULT = {
    "morsim_scene": 1,
    "robots": [{"name": "robot", "type": "ATRV", "components": [
        {"name": "robot.pose", "type": "Pose", "stream": {"port": 0}, "services": True},
        {"name": "robot.motion", "type": "MotionVW", "stream": {"port": 0}, "services": True,
         "properties": {"ControlType": "Position"}}]},
        {"name": "robi", "type": "ATRV", "pose": [3, 4, 0.1, 0, 0, 1.5], "services": True,
         "properties": {"friction": 0.2},
         "components": [{"name": "robi.wp", "type": "Waypoint", "frequency": 10,
                         "properties": {"Speed": 2.0, "FreeZ": True}, "services": True}]}],
    "environment": {"time_strategy": "fast", "tick_rate": 100, "relative_time": True},
}


SCENE_PASSIVE = {
    "morsim_scene": 1,
    "robots": [{"name": "robot", "type": "ATRV", "components": [
        {"name": "robot.motion", "type": "MotionVW", "services": True}]}],
    "objects": [
        {"name": "crate", "shape": "box", "size": [0.6, 0.6, 0.6], "mass": 2.0, "friction": 0.4,
         "translate": [1.5, 0, 0.3], "properties": {"Object": True, "Label": "crate"}},
        {"name": "ball", "shape": "sphere", "radius": 0.2, "mass": 0.1, "translate": [3, 0, 1]},
        {"name": "pillar", "shape": "cylinder", "radius": 0.3, "length": 2.0, "mass": 1e6,
         "pose": [0, 3, 1, 1.5, 0, 0]},
        {"name": "wall", "shape": "plane", "pose": [0, -5, 0, 1.5707963, 0, 0]},
        {"name": "Plane.001", "shape": "none", "translate": [9, 9, 9]}],
    "zones": [{"name": "dock", "type": "Charging", "size": [2, 2, 2], "translate": [5, 5, 1]}],
}


# Fleet command lines (doc/fleet-streams.md, "The command stream"), for the
# world of fuzz_fleet.c: fleet "swarm" = r0, r1, r2 (MotionVW: v, w), fleet
# "wps" = w0, w1 (Waypoint: x, y, z, tolerance, speed). Each seed goes to
# both fleets.
FLEET_LINES = [
    b'{"r0": {"v": 1.0, "w": 0.5}, "r1": {"v": 0.5, "w": -0.2}, "r2": {"v": 0}}\n',
    b'{"w0": {"x": 3, "y": 1, "z": 0, "tolerance": 0.5, "speed": 1}, "w1": {"x": -2, "y": 0}}\n',
    b'{}\n',
    b'  { "r0" : { "v" : 2 } }  \r\n',
    b'{"r0": {"v": 1}}\n{"r0": {"v": 2}}\n{"r1": {"w": 0.3}}\n',
    b'{"r99": {"v": 1}, "nobody": {}, "r0": {"v": 1}}\n',
    b'{"r0": 5, "r1": [1, 2], "r2": "fast", "w0": null, "w1": true}\n',
    b'{"r0": {"v": NaN, "w": Infinity}, "w0": {"x": 1e999, "speed": -1e999}}\n',
    b'{"r0": {"v": "fast", "w": null}, "r1": {"v": [1], "w": {"x": 1}}}\n',
    b'{"r0": {"v": 1}, "r1"',
    b': {"v": 2}}\n',
    b'{"r0": {"v": 1}} trailing\n',
    b'{"r0": {"v": 1},}\n',
    b'{"r0" {"v": 1}}\n',
    b'[{"r0": {"v": 1}}]\n',
    b'"r0"\n', b'5\n', b'null\n', b'not json\n', b'{\n', b'}\n', b'\n\n\r\n',
    b'{"r0": {"v": 1, "w": 2, "v": 3}, "r0": {"w": 9}}\n',
    b'{"r\\u0030": {"v": 1}, "r\\/0": {"v": 1}, "\\"": {}, "r0\\n": {}}\n',
    b'{"r0\x00": {"v": 1}}\n',
    b'{"\xff\xfe": {"v": 1}, "r0": {"v": "\xc3\x28"}}\n',
    b'{"r0": ' + b'{"a": ' * 3000 + b'1' + b'}' * 3000 + b'}\n',
    b'{"r0": ' + b'[' * 5000 + b']' * 5000 + b'}\n',
    b'{"r0": {"v": "}}}]]]\\"{{{"}, "r1": {"v": 1}}\n',
    b'{"r0": {"v": 1]}\n',
    b'{"r0": {"v": 1}, "r1": xyz}\n{"r0": 01}\n{"r0": -0.5e+3, "r1": true, "r2": NaN, "w0": -Infinity}\n',
    b'{"r0": {]}\n',
    b'{"' + b'r' * 300 + b'": {"v": 1}}\n',
    b'{' + b', '.join(b'"r%d": {"v": %d}' % (i % 3, i) for i in range(200)) + b'}\n',
    b'{"r0": {"v": 1}}' + b' ' * 600 + b'\n',
    b'{"r0": {"v": "' + b'x' * 700 + b'"}}\n',
]


def scenes():
    out = [json.dumps(SCENE_DOC, indent=2).encode(), json.dumps(SCENE_DEFAULT).encode()]
    bad = [
        b"", b"{}", b"[]", b'{"morsim_scene": 2}', b'{"morsim_scene": 1, "robts": []}',
        b'{"morsim_scene": 1, "robots": [{"name": "a.b", "type": "ATRV"}]}',
        b'{"morsim_scene": 1, "robots": [{"name": "r", "type": "Pose"}]}',
        b'{"morsim_scene": 1, "robots": [{"name": "r", "type": "ATRV", "components": '
        b'[{"name": "q.x", "type": "Pose"}]}]}',
        b'{"morsim_scene": 1, "robots": [{"name": "r", "type": "ATRV"}, {"name": "r", "type": "ATRV"}]}',
        b'{"morsim_scene": 1, "environment": {"tick_rate": 0}}',
        b'{"morsim_scene": 1, "environment": {"tick_rate": 1e999}}',
        b'{"morsim_scene": 1, "environment": {"time_strategy": "slow"}}',
        b'{"morsim_scene": 1, "robots": [{"name": "r", "type": "ATRV", "pose": [1, 2, 3], "translate": [1, 2, 3]}]}',
        b'{"morsim_scene": 1, "robots": [{"name": "r", "type": "ATRV", "properties": {"mass": -1}}]}',
        b'{"morsim_scene": 1, "robots": [{"name": "r", "type": "ATRV", "components": '
        b'[{"name": "r.m", "type": "MotionVW", "level": "raw", "frequency": -5}]}]}',
        b'{"morsim_scene": 1, "robots": [{"name": "r", "type": "ATRV", "components": '
        b'[{"name": "r.m", "type": "MotionVW", "stream": {"port": 1.5}}]}]}',
        b'{"morsim_scene": 1, "robots": [{"name": "r", "type": "ATRV", "components": '
        b'[{"name": "r.m", "type": "MotionVW", "stream": {"port": 70000}}]}]}',
        b'{"morsim_scene": 1, "robots": [{"name": "r", "type": "ATRV", "components": '
        b'[{"name": "r.m", "type": "MotionVW", "properties": {"ControlType": "VeryLongControlTypeName"}}]}]}',
        b'{"morsim_scene": 1, "environment": {"sync_port": 1.5}}',
        b'{"morsim_scene": 1, "robots": ' + b"[" * 1100 + b"]" * 1100 + b"}",
        b'{"morsim_scene": 1, "robots": [{"name": "\\u00e9t\\u00e9", "type": "ATRV"}]}',
        # passive objects and zones, and environments as data
        json.dumps(SCENE_PASSIVE).encode(),
        b'{"morsim_scene": 1, "environment": {"name": "indoors-1/boxes"}, "robots": '
        b'[{"name": "robot", "type": "ATRV", "translate": [-3.5, -1.5, 0]}]}',
        b'{"morsim_scene": 1, "objects": [{"name": "a", "shape": "box", "size": [1e-300, 1, 1], '
        b'"mass": 1e6}]}',
        b'{"morsim_scene": 1, "environment": {"name": "indoors-1/boxes"}, "zones": '
        b'[{"name": "RedBox", "type": "T"}]}',
        b'{"morsim_scene": 1, "environment": {"name": "nowhere"}}',
        # MORSE's CameraFP
        b'{"morsim_scene": 1, "environment": {"camera": {"location": [1, 2, 3], "rotation": '
        b'[0.1, 0.2, 0.3], "clip_start": 0.5, "clip_end": 250.0, "focal_length": 35}}}',
        b'{"morsim_scene": 1, "environment": {"camera": {"clip_start": 5, "clip_end": 1}}}',
        b'{"morsim_scene": 1, "environment": {"camera": {"location": [1e999, 0, 0]}}}',
        # inline meshes (what the shipped environments hold), and one of those environments
        b'{"morsim_scene": 1, "objects": [{"name": "t", "shape": "mesh", "translate": [0, 0, 1], '
        b'"vertices": [0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1], "triangles": [0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3]}]}',
        b'{"morsim_scene": 1, "objects": [{"name": "t", "shape": "mesh", '
        b'"vertices": [0, 0, 0, 1, 0, 0, 0, 1, 0], "triangles": [0, 1, 3]}]}',
        b'{"morsim_scene": 1, "environment": {"name": "indoors-1/indoor-1"}, "robots": '
        b'[{"name": "robot", "type": "ATRV", "components": [{"name": "robot.pose", "type": "Pose"}]}]}',
    ]
    return out + bad + fleet_scenes()


def fleet_robots(n, parts=(("pose", "Pose"), ("motion", "MotionVW"))):
    return [{"name": "r%d" % i, "type": "ATRV",
             "components": [{"name": "r%d.%s" % (i, short), "type": t} for short, t in parts]}
            for i in range(n)]


def fleet_scene(fleets, n=3, **kw):
    return json.dumps({"morsim_scene": 1, "robots": fleet_robots(n, **kw), "fleets": fleets}).encode()


def fleet_scenes():
    """Scenes with "fleets" (doc/fleet-streams.md): globs, lists,
    duplicates, unknown robots and parts, bad names and ports, huge lists."""
    swarm = {"name": "swarm", "robots": "r*", "sensor": "pose", "actuator": "motion"}
    return [
        fleet_scene([swarm]),
        fleet_scene([swarm, {"name": "pair", "robots": ["r0", "r2"], "sensor": "pose"},
                     {"name": "drive", "robots": "r[01]", "actuator": "motion"}]),
        fleet_scene([dict(swarm, sensor_port=0, actuator_port=0)]),
        fleet_scene([{"name": "s", "robots": "*", "sensor": "pose"},
                     {"name": "t", "robots": "?1", "actuator": "motion"}]),
        fleet_scene([{"name": "dup", "robots": ["r0", "r1", "r0"], "sensor": "pose"}]),
        fleet_scene([{"name": "ghost", "robots": ["r0", "r9"], "sensor": "pose"}]),
        fleet_scene([{"name": "none", "robots": "x*", "sensor": "pose"}]),
        fleet_scene([{"name": "empty", "robots": [], "sensor": "pose"}]),
        fleet_scene([{"name": "nopart", "robots": "r*", "sensor": "camera"}]),
        fleet_scene([{"name": "wrongkind", "robots": "r*", "sensor": "motion", "actuator": "pose"}]),
        fleet_scene([{"name": "neither", "robots": "r*"}]),
        fleet_scene([swarm, swarm]),
        fleet_scene([dict(swarm, name="r0")]),
        fleet_scene([dict(swarm, name="r0.pose")]),
        fleet_scene([dict(swarm, name="simulation")]),
        fleet_scene([dict(swarm, name="a b")]),
        fleet_scene([dict(swarm, name="")]),
        fleet_scene([dict(swarm, name="sw\"arm")]),
        fleet_scene([dict(swarm, sensor="r0.pose")]),
        fleet_scene([dict(swarm, sensor_port=70000)]),
        fleet_scene([dict(swarm, actuator_port=-1)]),
        fleet_scene([dict(swarm, sensor_port=1.5)]),
        fleet_scene([dict(swarm, robots=5)]),
        fleet_scene([dict(swarm, robots=[1, 2])]),
        fleet_scene([dict(swarm, robots=None)]),
        fleet_scene([dict(swarm, extra=1)]),
        fleet_scene(["swarm"]),
        fleet_scene({"name": "swarm"}),
        fleet_scene([dict(swarm, robots="[")]),
        fleet_scene([dict(swarm, robots="r[!0-1]")]),
        fleet_scene([dict(swarm, robots="\\*")]),
        fleet_scene([dict(swarm, robots=["r%d" % (i % 3) for i in range(3000)])]),
        fleet_scene([dict(swarm, robots=["r0", "r1", "r2"] + ["n%d" % i for i in range(2000)])]),
        fleet_scene([{"name": "f%d" % i, "robots": "r*", "sensor": "pose"} for i in range(60)]),
        fleet_scene([swarm], n=40),
        # a fleet before its robots would be, in the file: fleets load after robots
        b'{"fleets": [{"name": "swarm", "robots": "r*", "sensor": "pose"}], "morsim_scene": 1, '
        b'"robots": [{"name": "r0", "type": "ATRV", "components": [{"name": "r0.pose", "type": "Pose"}]}]}',
    ]


# fuzz_cluster (its header comment has the grammar): object indexes in the
# order fuzz_cluster.c builds them (a0 0, a0.pose 1, a0.motion 2, a0.wp 3,
# a1 4, ..., b0 8, b0.pose 9, b0.motion 10, b0.wp 11, b1 12, ...) and the
# selectors of its SPECIAL table.
D_ZERO, D_ONE, D_HALF, D_LIMIT, D_BEYOND, D_INF, D_NAN, D_TWO, D_TEN = 0, 2, 4, 6, 8, 12, 14, 18, 19
A0, A0_POSE, A0_MOTION, A0_WP, B0, B0_POSE, B0_MOTION, B0_WP, B1 = 0, 1, 2, 3, 8, 9, 10, 11, 12
MSG_REQUEST, MSG_ANSWER, MSG_CLOSED, MSG_WANT, MSG_COMMAND = 1, 2, 3, 4, 5


def cl_state(records, tick=0, cut=0):
    """A NodeState of b: records are (object, level, doubles, floats)."""
    out = bytes([0, tick, D_ZERO, (len(records) - 1) << 1])
    for obj, level, ds, fs in records:
        out += bytes([obj | (0x80 if level else 0)] + list(ds) + list(fs))
    return out + bytes([0x80 | cut if cut else 0])


def cl_level(obj, x, y, z, cos=D_ONE, sin=D_ZERO):
    """mirror.c's level form: position, the yaw's cos and sin."""
    return (obj, True, (x, y, z, cos, sin), (D_ZERO, D_ZERO, D_ZERO))


def cl_full(obj, p, R):
    return (obj, False, tuple(p) + tuple(R), (D_ZERO,) * 6)


def cl_kin(obj, x, y, z, yaw=D_ZERO, cos=D_ONE, sin=D_ZERO, v=(D_ZERO, D_ZERO, D_ZERO)):
    """mirror.c's kinematic form (selector 0xa0 | index < 32): position, yaw
    and its cos and sin, the body-frame velocity and yaw rate, doubles."""
    return (obj | 0x20, True, (x, y, z, yaw, cos, sin) + tuple(v), ())


IDENT = (D_ONE, D_ZERO, D_ZERO, D_ZERO, D_ONE, D_ZERO, D_ZERO, D_ZERO, D_ONE)


def cl_raw_text(data):
    return bytes([1, len(data) & 0xff, len(data) >> 8]) + data


def cl_msg(kind, conn, name, text):
    """conn: a pick_conn selector (1-3 local clients, 4 a remote connection
    of b's, 6 a view's); name: an object index."""
    return bytes([1, kind, conn, name]) + cl_raw_text(text)


def cl_request(conn, line):
    return bytes([3, conn - 1]) + cl_raw_text(line)


def cl_line(name, data):
    return bytes([2, name]) + b"\0" * 8 + cl_raw_text(data)


CL_TICK = bytes([6, 3])
CL_GONE = bytes([5])


def cluster_seeds():
    return [
        cl_state([cl_level(B0, D_TWO, D_TEN, D_ZERO, D_ZERO, D_ONE)]) + CL_TICK,
        cl_state([cl_kin(B0, D_TWO, D_TEN, D_ZERO, v=(D_ONE, D_ZERO, D_HALF))]) + CL_TICK + CL_TICK,
        cl_state([cl_kin(B0, D_ONE, D_ONE, D_ZERO, v=(D_TEN, D_ZERO, D_ZERO))], tick=1)
        + cl_state([cl_kin(B1, D_ONE, D_TWO, D_ZERO, D_NAN, D_NAN, D_INF)]) + CL_TICK + CL_GONE + CL_TICK,
        cl_state([cl_kin(B0, D_LIMIT, D_LIMIT, D_ZERO, v=(D_TEN, D_TEN, D_TEN)),
                  cl_kin(A0, D_TEN, D_TEN, D_ZERO, v=(D_ONE, D_ONE, D_ONE))], tick=7) + CL_TICK,
        cl_state([cl_full(B1, (D_ONE, D_TWO, D_HALF), IDENT), cl_level(B0, D_ONE, D_ONE, D_ZERO)]) + CL_TICK,
        cl_state([cl_level(B0, D_ONE, D_ONE, D_ZERO, D_NAN, D_NAN)]) + CL_TICK,
        cl_state([cl_level(B0, D_ONE, D_ONE, D_ZERO, D_INF, D_ZERO)]) + CL_TICK,
        cl_state([cl_level(B0, D_ONE, D_ONE, D_ZERO, D_ZERO, D_ZERO),
                  cl_level(B1, D_TWO, D_ONE, D_ZERO, D_TEN, D_TEN)]) + CL_TICK,
        cl_state([cl_full(B1, (D_ONE, D_TWO, D_HALF), (D_NAN,) + IDENT[1:])]) + CL_TICK,
        cl_state([cl_full(B1, (D_ONE, D_TWO, D_HALF), (D_TEN,) * 9)]) + CL_TICK,
        cl_state([cl_level(B0, D_LIMIT, D_LIMIT, D_ZERO), cl_level(B1, D_BEYOND, D_ZERO, D_ZERO)]),
        cl_state([cl_level(A0, D_TEN, D_TEN, D_ZERO), cl_level(A0_POSE, D_TEN, D_ONE, D_ZERO)]) + CL_TICK,
        cl_state([cl_level(B0, D_TWO, D_TWO, D_ZERO), cl_full(B1, (D_ONE,) * 3, IDENT)], cut=7),
        cl_state([cl_level(B0, D_TWO, D_TWO, D_ZERO)], tick=3) + cl_state([cl_level(B0, D_ONE, D_TWO, D_ZERO)], tick=5),
        bytes([0, 5, D_ZERO, 1, 12, 0]) + bytes([8 | 0x80, 0, 0, 0]) + b"\0" * 8,
        cl_request(1, b"1 b0.wp goto [5, 5, 0]\n") + cl_msg(MSG_ANSWER, 1, B0_WP, b"1 SUCCESS\n") + CL_GONE,
        cl_request(1, b"1 b0.wp goto [5, 5, 0]\n2 b0.motion set_speed [1, 0]\n") + cl_request(2, b"1 b0.pose get_status\n") + CL_GONE,
        cl_request(1, b"1 b0.wp goto [5, 5, 0]\n1 cancel\n") + CL_TICK + cl_request(1, b"1 b0.wp goto [1, 1, 0]\n")
        + bytes([4, 0]) + CL_TICK,
        cl_msg(MSG_REQUEST, 4, A0, b"1 a0.motion set_speed [1.0, 0.5]\n") + CL_TICK + cl_msg(MSG_CLOSED, 4, A0, b""),
        cl_msg(MSG_REQUEST, 4, A0, b"1 a0.wp goto [3, 0, 0]\n") + CL_TICK
        + cl_msg(MSG_REQUEST, 4, A0, b"2 a0.wp goto [0, 3, 0]\n") + CL_TICK + cl_msg(MSG_REQUEST, 4, A0, b"2 cancel\n")
        + CL_TICK + CL_GONE,
        cl_msg(MSG_REQUEST, 4, A0, b"1 time sleep [0.05]\n") + cl_msg(MSG_REQUEST, 5, A0, b"7 simulation list_robots\n")
        + CL_TICK + CL_TICK,
        cl_msg(MSG_REQUEST, 4, A0, b"1 b0.motion set_speed [1, 1]\n"),
        cl_msg(MSG_REQUEST, 4, A0, b"1 simulation set_object_position [\"b0\", [1, 2, 0.1]]\n"),
        cl_msg(MSG_WANT, 1, A0_POSE, b"") + CL_TICK + cl_msg(MSG_WANT, 0, A0_POSE, b"") + CL_TICK,
        cl_msg(MSG_COMMAND, 0, A0_MOTION, b'{"v": 1, "w": 0.5}\n') + CL_TICK,
        cl_msg(MSG_COMMAND, 0, A0_MOTION, b'{"v": 1e999, "w": NaN}') + CL_TICK
        + cl_msg(MSG_COMMAND, 0, B0_MOTION, b'{"v": 1}') + cl_msg(MSG_COMMAND, 0, A0_POSE, b'{"x": 1}') + CL_TICK,
        cl_line(B0_POSE, b'{"x": 1.0, "y": 2.0}\n') + cl_line(A0_POSE, b'{"x": 1.0}\n') + cl_line(B0_POSE, b"no newline"),
        cl_msg(MSG_ANSWER, 1, A0, b"9 SUCCESS\n") + cl_msg(MSG_ANSWER, 6, A0, b"9 SUCCESS\n"),
        cl_msg(MSG_REQUEST, 4, A0, b"1 a0.wp goto [3, 0, 0]\n") + cl_msg(MSG_ANSWER, 4, A0, b"1 SUCCESS\n"),
        bytes([1, MSG_REQUEST, 4, A0, 3, 1100 & 0xff, 1100 >> 8]) + b"x",  # 70,400 bytes of x
        bytes([1, MSG_COMMAND, 0, A0_MOTION, 3, 1100 & 0xff, 1100 >> 8]) + b"{" + CL_TICK,
        cl_msg(7, 1, A0, b"junk") + cl_msg(0, 9, A0, b"") + CL_GONE + CL_GONE + cl_request(1, b"1 b0.wp get_status\n"),
        cl_request(3, b"1 b0.wp goto [5, 5, 0]\n") + CL_GONE + cl_msg(MSG_ANSWER, 3, B0_WP, b"1 SUCCESS\n"),
    ] + cluster_fleet_seeds()


# Fleets in fuzz_cluster: "crew" (a0, a1, b0, b1: pose, motion) and "bees"
# (b0, b1: pose, wp). pick_name's fleet streams, fleet_json's keys and
# values, and item_fleet_records' selectors (node b with crew 0, with bees
# 5; raw records: crew 150, bees 130).
CREW_POSE, CREW_MOTION, BEES_POSE, BEES_WP = 0xc6, 0xc7, 0xc8, 0xc9
K_A0, K_A1, K_B0, K_B1, K_UNKNOWN, K_EMPTY, K_ESCAPED = 0, 1, 2, 3, 4, 5, 6
V_MOTION, V_POSE, V_WP, V_SCALAR, V_ARRAY, V_NULL, V_NESTED, V_HUGE, V_BROKEN = 0, 2, 3, 4, 5, 6, 7, 8, 9
FR_CREW, FR_BEES, FR_CREW_RAW, FR_BEES_RAW, FR_SELF, FR_UNKNOWN_NODE = 0, 5, 150, 130, 2, 3


def fj(records, cut=0, trailer=0, mode=0):
    """fleet_json's selectors: records are (key, value, doubles...)."""
    out = bytes([len(records) | mode])
    for key, val, *ds in records:
        out += bytes([key, val] + ds)
    return out + bytes([0x80 | cut if cut else 0, trailer])


def cl_frec(sel, tick, records):
    """A FleetRecords sample: records are fj() bytes, or raw ones with a
    *_RAW selector."""
    if sel & 0x80:
        return bytes([7, sel, tick, len(records) & 0xff, len(records) >> 8]) + records
    return bytes([7, sel, tick]) + records


def cl_fcmd(fleet, text):
    """A local fleet command line: raw text."""
    return bytes([8, fleet]) + cl_raw_text(text)


def cl_fcmd_built(fleet, records, newline=True):
    return bytes([8, fleet, 0x20 | (0x40 if newline else 0)]) + records


READ_BOTH, READ_NONE = bytes([9, 3]), bytes([9, 0])
ONE_TICK = bytes([6, 0])
POSES = fj([(K_B0, V_POSE, D_ONE), (K_B1, V_POSE, D_TWO)])


def cluster_fleet_seeds():
    return [
        # read here: WANT to b, b's records of this tick, the lines with b's members
        READ_BOTH + ONE_TICK + cl_frec(FR_CREW, 0, POSES) + cl_frec(FR_BEES, 0, POSES) + ONE_TICK
        + cl_frec(FR_CREW, 0, POSES) + CL_TICK + READ_NONE + ONE_TICK + cl_frec(FR_CREW, 0, POSES) + ONE_TICK,
        # out of order, older than both kept, unknown fleet, node, this node, a's members from b
        READ_BOTH + ONE_TICK + cl_frec(FR_CREW, 2, POSES) + cl_frec(FR_CREW, 6, POSES) + cl_frec(FR_CREW, 11, POSES)
        + cl_frec(FR_CREW + 10, 0, POSES) + cl_frec(FR_UNKNOWN_NODE, 0, POSES) + cl_frec(FR_SELF, 0, POSES)
        + cl_frec(FR_CREW, 0, fj([(K_A0, V_POSE, D_ONE), (K_A1, V_POSE, D_NAN), (K_UNKNOWN, V_POSE, D_ONE)]))
        + ONE_TICK + cl_frec(FR_CREW, 3, POSES) + ONE_TICK,
        # garbage records: not JSON, not an object, values that are not objects, cut short, trailers
        READ_BOTH + ONE_TICK
        + cl_frec(FR_CREW_RAW, 0, b'{"b0": {"x": 1}, "b1": nan}') + cl_frec(FR_CREW_RAW, 0, b'[1, 2]')
        + cl_frec(FR_BEES_RAW, 0, b'{"b0": {"x": 1}} {"b1": {}}') + cl_frec(FR_BEES_RAW, 0, b'{"b0": {"x": "\xff\x00"}}')
        + cl_frec(FR_CREW, 0, fj([(K_B0, V_SCALAR, D_INF), (K_B1, V_ARRAY), (K_EMPTY, V_NULL)]))
        + cl_frec(FR_CREW, 0, fj([(K_B0, V_POSE, D_ONE), (K_B1, V_BROKEN)]))
        + cl_frec(FR_CREW, 0, fj([(K_B0, V_POSE, D_ONE), (K_B1, V_POSE, D_TWO)], cut=5))
        + cl_frec(FR_CREW, 0, fj([(K_B0, V_POSE, D_ONE)], trailer=2))
        + cl_frec(FR_CREW, 0, fj([(K_ESCAPED, V_POSE, D_ONE), (K_B1, V_POSE | 0x10, D_NAN)], trailer=1))
        + ONE_TICK + ONE_TICK,
        # huge and deep records, a long key
        READ_BOTH + ONE_TICK + cl_frec(FR_CREW, 0, fj([(K_B0, V_HUGE | 0xf0), (K_B1, V_POSE, D_ONE)])) + ONE_TICK
        + cl_frec(FR_BEES, 0, fj([(K_B0, V_NESTED | 0xf0), (0xff, V_POSE, D_ONE), (K_B1, V_POSE, D_ONE)])) + ONE_TICK,
        # b reads crew here (our records go out), then stops; for bees (no member of ours)
        cl_msg(MSG_WANT, 1, CREW_POSE, b"") + CL_TICK + cl_msg(MSG_WANT, 1, BEES_POSE, b"") + ONE_TICK
        + cl_msg(MSG_WANT, 0, CREW_POSE, b"") + ONE_TICK + cl_msg(MSG_WANT, 1, CREW_MOTION, b"") + ONE_TICK,
        # b's fleet command lines for our members: taken, merged on our tick
        cl_msg(MSG_COMMAND, 0, CREW_MOTION, b'{"a0": {"v": 1, "w": 0.5}, "b0": {"v": 2}, "zz": {}}\n') + CL_TICK
        + cl_msg(MSG_COMMAND, 0, CREW_MOTION, b'{"a1": {"v": NaN}, "a0": 1}') + cl_msg(MSG_COMMAND, 0, BEES_WP, b'{"b0": {"x": 1}}')
        + cl_msg(MSG_COMMAND, 0, CREW_POSE, b'{"a0": {"v": 1}}') + cl_msg(MSG_COMMAND, 0, CREW_MOTION, b"{") + CL_TICK,
        # a local client's fleet command lines: b's members' records go to b after the tick
        cl_fcmd(0, b'{"a0": {"v": 1, "w": 0}, "b0": {"v": 1, "w": 0.2}, "b1": {"v": -1}}\n') + ONE_TICK
        + cl_fcmd(1, b'{"b0": {"x": 5, "y": 5, "z": 0, "tolerance": 0.5, "speed": 2}}') + ONE_TICK
        + cl_fcmd_built(0, fj([(K_B0, V_MOTION, D_ONE, D_HALF), (K_A1, V_MOTION, D_NAN, D_INF)])) + ONE_TICK,
        # b goes with commands pending and lines read, and comes back
        READ_BOTH + ONE_TICK + cl_frec(FR_CREW, 0, POSES) + cl_fcmd(0, b'{"b0": {"v": 1}}') + CL_GONE + ONE_TICK
        + cl_frec(FR_CREW, 0, POSES) + cl_fcmd(0, b'{"b0": {"v": 1}}') + ONE_TICK + CL_GONE + ONE_TICK
        + cl_frec(FR_CREW, 0, POSES) + ONE_TICK + cl_frec(FR_CREW, 0, POSES) + ONE_TICK,
        # a huge local fleet command line
        cl_fcmd_built(0, fj([(K_B0, V_HUGE | 0x60), (K_B1, V_MOTION, D_ONE, D_ONE)])) + ONE_TICK
        + cl_fcmd_built(0, fj([(K_B0, V_HUGE | 0xf0), (K_B1, V_MOTION, D_ONE, D_ONE)])) + ONE_TICK,
    ]


def main():
    write("request", [h + r for r in REQUESTS for h in (CHUNKINGS if len(r) < 200 else CHUNKINGS[:2])])
    write("stream", [h + b"".join(STREAM_LINES[i:i + 3]) for i in range(len(STREAM_LINES))
                     for h in CHUNKINGS[:3]] + [hdr((1,)) + b"".join(STREAM_LINES)])
    write("params", [bytes([i]) + PARAM_TEXTS[(i * 7 + k) % len(PARAM_TEXTS)]
                     for i in range(40) for k in range(3)])
    write("scene", scenes())
    write("fleet", [h + b"".join(FLEET_LINES[i:i + 3]) for i in range(len(FLEET_LINES))
                    for h in CHUNKINGS[:3]] + [hdr((1,)) + b"".join(FLEET_LINES),
                                               hdr((64,), space=1, limit=2) + b"".join(FLEET_LINES)])
    write("cluster", cluster_seeds())


if __name__ == "__main__":
    main()
