"""The conformance corpus: request lines of every shape, in run order.

A case is {"id", "steps", "mask"}: steps are ("send", bytes), ("await",
request id), ("pause", seconds) and ("write", (stream name, bytes)) (to a
component's input stream), run on a fresh connection (harness.py).
`mask="numbers"` replaces every number in the answers' payloads by `#`:
only for answers whose values depend on timing or physics, which the
oracle does not model (the stubs in fake_blender.py); the shape, keys,
order and every other byte are still compared. `mask="round"` rounds them
to two decimals instead, for poses of robots at rest; `mask="data"` masks a
record's `timestamp` and rounds the other numbers (a sensor at rest). Stream port numbers are
always replaced by the stream's name (the two servers listen on different
ports).

Case ids are stable: ledger.py names them.
"""

import json

CASES = []
_ids = set()


def case(cid, *lines, wait=(), mask=None, raw=None, steps=None):
    """A case from request lines (sent in one write), raw bytes, or steps."""
    assert cid not in _ids, cid
    _ids.add(cid)
    if steps is None:
        data = raw if raw is not None else "".join(l + "\n" for l in lines).encode("utf-8")
        steps = [("send", data)] + [("await", w) for w in wait]
    CASES.append({"id": cid, "steps": steps, "mask": mask})


def stream(cid, name):
    assert cid not in _ids, cid
    _ids.add(cid)
    CASES.append({"id": cid, "steps": [], "mask": "all-numbers", "stream": name})


def p(x):
    return json.dumps(x)


# --- grammar: framing, tokens, whitespace, ids (reference §1.2) -------------
case("grammar/basic", "1 simulation list_robots")
case("grammar/empty-line", "")
case("grammar/spaces-only", "   ")
case("grammar/lonely-token", "lonely")
case("grammar/id-and-component", "2 simulation")
case("grammar/id-and-component-trailing-space", "2b simulation ")
case("grammar/leading-trailing-ws", "   g3 \t simulation \t list_robots  ")
case("grammar/crlf", "g4 simulation list_robots\r")
case("grammar/tabs", "g5\tsimulation\tlist_robots")
case("grammar/two-in-one-read", "g6 simulation list_robots", "g7 time mode")
case("grammar/three-in-one-read", "g8 time mode", "g9 simulation list_robots", "g10 time mode")
case("grammar/split-across-reads", steps=[("send", b"g11 simulation li"), ("pause", 0.1),
                                          ("send", b"st_robots\n")])
case("grammar/no-newline-then-newline", steps=[("send", b"g12 time mode"), ("pause", 0.1),
                                               ("send", b"\n")])
case("grammar/blank-line-between", "g13 time mode", "", "g14 time mode")
case("grammar/id-long", ("x" * 79) + " time mode")
case("grammar/id-punctuation", "a.b-c_d/e:f time mode")
case("grammar/id-unicode", "\u00e9t\u00e9 time mode")
case("grammar/id-numeric-zero", "0 time mode")
case("grammar/id-negative", "-1 time mode")
case("grammar/id-json-like", "[1] time mode")
case("grammar/id-quote", "\"q\" time mode")
case("grammar/unknown-service", "u1 simulation nosuch")
case("grammar/unknown-component", "u2 nosuch list_robots")
case("grammar/unknown-both", "u3 nosuch nosuch")
case("grammar/unknown-with-params", "u4 robot.motion nosuch []")
case("grammar/case-sensitive-component", "u5 Simulation list_robots")
case("grammar/case-sensitive-service", "u6 simulation List_robots")
case("grammar/robot-without-services", "u7 robot get_properties")
case("grammar/service-of-other-component", "u8 robot.pose set_speed [1, 2]")
case("grammar/non-utf8", raw=b"nu1 simulation list_robots \xff\n")
case("grammar/utf8-in-params", "nu2 robot.motion set_property [\"ControlType\", \"V\u00e9locit\u00e9\"]")
case("grammar/utf8-service-name", "nu3 simulation l\u00efst_robots")

# --- cancel (reference §1.5) -------------------------------------------------
case("cancel/unknown-id", "c1 cancel")
case("cancel/ws", "c2   cancel  ")
case("cancel/with-extra", "c3 cancel extra")
case("cancel/with-extra-params", "c4 cancel extra []")
case("cancel/uppercase", "c5 CANCEL")
case("cancel/twice", "c6 cancel", "c6 cancel")

# --- parameters: JSON grammar (reference §1.2 item 7) ------------------------
SP = "robot.motion set_speed "
for pid, text in [
        ("empty-list", "[]"), ("null", "null"), ("list", "[0, 0]"), ("list-floats", "[0.0, 0.0]"),
        ("list-spaces", "[ 0 ,  0 ]"), ("list-no-spaces", "[0,0]"), ("list-tabs", "[0,\t0]"),
        ("trailing-ws", "[0, 0]   "), ("exponent", "[0e0, 0E+0]"), ("negative-zero", "[-0, -0.0]"),
        ("tuple", "(0, 0)"), ("python-list", "[0, 0,]"), ("single-quotes", "['a', 'b']"),
        ("python-true", "[True, False]"), ("python-none", "[None, None]"),
        ("extra-data", "[0, 0] [1]"), ("extra-data-word", "[0, 0] x"), ("two-lists", "[0][0]"),
        ("unclosed", "[0, 0"), ("unclosed-string", "[\"abc, 0]"), ("missing-comma", "[0 0]"),
        ("missing-value", "[0, ]"), ("lone-comma", "[,]"), ("bare-word", "hello"),
        ("dict", "{\"v\": 0, \"w\": 0}"), ("dict-empty", "{}"), ("dict-unclosed", "{\"v\": 0"),
        ("dict-bad-key", "{v: 0}"), ("dict-missing-colon", "{\"v\" 0}"),
        ("string", "\"ab\""), ("string-empty", "\"\""), ("number", "5"), ("number-zero", "0"),
        ("true", "true"), ("false", "false"), ("nan", "[NaN, 0]"), ("infinity", "[Infinity, 0]"),
        ("neg-infinity", "[-Infinity, 0]"), ("huge", "[1e999, 0]"), ("leading-zero", "[01, 0]"),
        ("trailing-dot", "[1., 0]"), ("dot-exponent", "[1.e5, 0]"), ("leading-dot", "[.5, 0]"),
        ("plus-sign", "[+1, 0]"), ("hex", "[0x10, 0]"), ("bool-args", "[true, false]"),
        ("numeric-strings", "[\"1\", \"2\"]"), ("nested-list", "[[0], [0]]"),
        ("control-char", "[\"a\tb\", 0]"), ("escape-bad", "[\"\\x41\", 0]"),
        ("escape-unicode", "[\"\\u00e9\", 0]"), ("lone-surrogate", "[\"\\ud800\", 0]"),
        ("surrogate-pair", "[\"\\ud83d\\ude00\", 0]"), ("comment", "[0, 0] // c"),
        ("deep-nesting", "[" * 50 + "]" * 50), ("whitespace-inside-number", "[1 0, 0]"),
        ("bom", "\ufeff[0, 0]"), ("trailing-garbage-comma", "[0, 0],"),
]:
    case("params/" + pid, "p-" + pid + " " + SP + text)
case("params/lone-surrogate-kept", "p-ls1 robot.motion set_property [\"ControlType\", \"\\ud800\"]",
     "p-ls2 robot.motion get_properties",
     "p-ls3 robot.motion set_property [\"ControlType\", \"Velocity\"]")
case("params/lone-surrogates-mixed", "p-ls4 robot.motion set_property [\"ControlType\", \"a\\udc00b\\ud800\\u0041\\uDBFF\\uDBFF\"]",
     "p-ls5 robot.motion get_properties",
     "p-ls6 robot.motion set_property [\"ControlType\", \"Velocity\"]")
case("params/lone-surrogate-in-error", "p-ls7 simulation get_stream_port [\"x\\ud800\"]")
case("params/stop-after", "p-stop robot.motion stop")

# --- arity and types on every signature shape (reference §1.3) ---------------
def mask_of(svc):
    return "numbers" if svc == "get_local_data" else None



for comp, svc, good in [("robot.motion", "set_speed", [0, 0]),
                        ("robot.motion", "stop", None),
                        ("robot.pose", "get_local_data", None),
                        ("robot.pose", "get_properties", None),
                        ("robot.motion", "set_property", ["ControlType", "Velocity"]),
                        ("robi.wp", "setdest", [0, 5, 0.1]),
                        ("robi.wp", "get_status", None),
                        ("simulation", "activate", ["robot.pose"]),
                        ("simulation", "set_object_visibility", ["robot", True, False]),
                        ("simulation", "set_object_position", ["robi", [0, 5, 0.1]]),
                        ("simulation", "get_stream_port", ["robot.pose"]),
                        ("simulation", "set_camarafp_far_clip", [100]),
                        ("simulation", "list_robots", None),
                        ("time", "mode", None),
                        ("time", "set_time_scale", [1.0])]:
    base = f"{comp}/{svc}"
    n = len(good) if good else 0
    case(f"arity/{base}/none", f"a1 {comp} {svc}", mask=mask_of(svc))
    case(f"arity/{base}/empty", f"a2 {comp} {svc} []", mask=mask_of(svc))
    case(f"arity/{base}/one-more", f"a3 {comp} {svc} {p((good or []) + [1])}")
    case(f"arity/{base}/two-more", f"a4 {comp} {svc} {p((good or []) + [1, 2])}")
    if n >= 1:
        case(f"arity/{base}/one-less", f"a5 {comp} {svc} {p(good[:-1])}")
        case(f"arity/{base}/good", f"a6 {comp} {svc} {p(good)}", mask="numbers" if svc == "get_stream_port" else None)
        case(f"arity/{base}/all-strings", f"a7 {comp} {svc} {p(['x'] * n)}")
        case(f"arity/{base}/all-null", f"a8 {comp} {svc} {p([None] * n)}")
        case(f"arity/{base}/all-lists", f"a9 {comp} {svc} {p([[]] * n)}")
        case(f"arity/{base}/all-dicts", f"a10 {comp} {svc} {p([{}] * n)}")
        case(f"arity/{base}/all-bools", f"a11 {comp} {svc} {p([True] * n)}")
        case(f"arity/{base}/all-numbers", f"a12 {comp} {svc} {p([1] * n)}")
    else:
        case(f"arity/{base}/null", f"a13 {comp} {svc} null", mask=mask_of(svc))
    if comp == "robi.wp":  # put robi back where it was, its goal on itself
        case(f"arity/{base}/restore",
             "ra simulation set_object_position [\"robi\", [0, 5, 0.1], [0, 0, 0]]",
             "rb robi.wp setdest [0, 5, 0.1, 1000]")
# undo what the arity cases may have changed
case("arity/restore", "r1 robot.motion stop", "r2 simulation activate [\"robot.pose\"]",
     "r3 simulation set_object_visibility [\"robot\", true, false]",
     "r4 robot.motion set_property [\"ControlType\", \"Velocity\"]",
     "r5 robi.wp setdest [0, 5, 0.1, 1000]", "r6 time set_time_scale [1.0]",
     "r7 simulation set_camarafp_far_clip [100]")

# --- simulation services (reference §3.1, §3.2, §2.7) -------------------------
case("sim/list_robots", "s1 simulation list_robots")
case("sim/details", "s2 simulation details")
case("sim/details-params", "s3 simulation details [1]")
case("sim/list_streams", "s4 simulation list_streams")
case("sim/get_all_stream_ports", "s5 simulation get_all_stream_ports")
for name in ["robot.pose", "robot.motion", "robi.wp"]:
    case(f"sim/get_stream_port/{name}", f"s6 simulation get_stream_port {p([name])}")
case("sim/get_stream_port/robot", "s7 simulation get_stream_port [\"robot\"]")
case("sim/get_stream_port/unknown", "s8 simulation get_stream_port [\"nope\"]")
case("sim/get_stream_port/number", "s9 simulation get_stream_port [5]")
case("sim/get_scene_objects", "s10 simulation get_scene_objects", mask="numbers")
case("sim/activate/robot.pose", "s11 simulation deactivate [\"robot.pose\"]",
     "s12 simulation activate [\"robot.pose\"]")
case("sim/activate/unknown", "s13 simulation activate [\"nope\"]")
case("sim/deactivate/unknown", "s14 simulation deactivate [\"nope\"]")
case("sim/activate/robot", "s15 simulation activate [\"robot\"]")
case("sim/activate/simulation", "s16 simulation activate [\"simulation\"]")
case("sim/activate/number", "s17 simulation activate [5]")
case("sim/suspend_dynamics", "s18 simulation suspend_dynamics")
case("sim/restore_dynamics", "s19 simulation restore_dynamics")
case("sim/set_log_level/string", "s20 simulation set_log_level [\"robot.pose\", \"DEBUG\"]",
     "s20b simulation set_log_level [\"robot.pose\", \"WARNING\"]")
case("sim/set_log_level/int", "s21 simulation set_log_level [\"robot.pose\", 30]")
case("sim/set_log_level/bad", "s22 simulation set_log_level [\"robot.pose\", \"LOUD\"]")
case("sim/set_log_level/lowercase", "s23 simulation set_log_level [\"robot.pose\", \"debug\"]")
case("sim/set_log_level/null", "s24 simulation set_log_level [\"robot.pose\", null]")
case("sim/set_log_level/float", "s25 simulation set_log_level [\"robot.pose\", 1.5]")
case("sim/set_log_level/integral-float", "s25b simulation set_log_level [\"robot.pose\", 30.0]")
case("sim/set_log_level/unknown-logger", "s26 simulation set_log_level [\"nope\", \"INFO\"]")
for vis, label in [("true", "true"), ("false", "false"), ("1", "one"), ("0", "zero"),
                   ("\"yes\"", "string"), ("null", "null"), ("2.5", "float")]:
    case(f"sim/set_object_visibility/{label}",
         f"s27 simulation set_object_visibility [\"robot\", {vis}, true]")
case("sim/set_object_visibility/restore", "s28 simulation set_object_visibility [\"robot\", true, true]")
case("sim/set_object_visibility/unknown", "s29 simulation set_object_visibility [\"nope\", true, true]")
case("sim/set_object_visibility/component", "s30 simulation set_object_visibility [\"robot.pose\", true, false]")
for st, label in [("true", "true"), ("false", "false"), ("1", "one"), ("0", "zero")]:
    case(f"sim/set_object_dynamics/{label}", f"s31 simulation set_object_dynamics [\"robot\", {st}]")
case("sim/set_object_dynamics/restore", "s32 simulation set_object_dynamics [\"robot\", true]")
case("sim/set_object_dynamics/unknown", "s33 simulation set_object_dynamics [\"nope\", true]")
case("sim/set_object_position/robot", "s34 simulation set_object_position [\"robot\", [1, 2, 0.1]]")
case("sim/set_object_position/orientation", "s35 simulation set_object_position [\"robot\", [0, 0, 0.1], [0, 0, 0]]")
case("sim/set_object_position/unknown", "s36 simulation set_object_position [\"nope\", [0, 0, 0]]")
case("sim/set_object_position/short", "s37 simulation set_object_position [\"robot\", [0, 0]]")
case("sim/set_object_position/component", "s38 simulation set_object_position [\"robot.pose\", [0, 0, 0]]")
case("sim/set_object_position/strings", "s39 simulation set_object_position [\"robot\", [\"a\", 0, 0]]")
case("sim/set_object_position/back", "s40 simulation set_object_position [\"robot\", [0, 0, 0.1], [0, 0, 0]]")
case("sim/get_scene_objects/after", "s41 simulation get_scene_objects", mask="numbers")
# a component mounted on another (b21.posture on b21.ptu: the scene's "parent")
# moved: it stays listed under its mount (BGE kept the parent); then put back
# where scene.json has it, the robot's rest height aside
case("sim/get_scene_objects/mounted-moved", mask="numbers", steps=[
    ("send", b"s41b simulation set_object_position [\"b21.posture\", [10.5, -10, 1.5]]\n"),
    ("await", "s41b"),
    ("send", b"s41c simulation get_scene_objects\n"), ("await", "s41c"),
    ("send", b"s41d simulation set_object_position [\"b21.posture\", [10, -10, 1.3]]\n"),
    ("await", "s41d")])
case("sim/reset_objects", "s42 simulation reset_objects")
for svc in ["get_camarafp_position", "get_camarafp_transform", "get_camarafp_projection_matrix"]:
    case(f"sim/{svc}", f"s43 simulation {svc}")
case("sim/set_camarafp_far_clip", "s44 simulation set_camarafp_far_clip [100]")
case("sim/set_camarafp_far_clip/zero", "s45 simulation set_camarafp_far_clip [0]")
case("sim/set_camarafp_position", "s46 simulation set_camarafp_position [[1, 2, 3]]")
case("sim/get_camarafp_position/moved", "s46a simulation get_camarafp_position",
     "s46b simulation get_camarafp_transform")
case("sim/set_camarafp_transform",
     "s46c simulation set_camarafp_transform [[[1, 0, 0, 0.5], [0, 0, -1, 2], [0, 1, 0, 3.25], [0, 0, 0, 1]]]",
     "s46d simulation get_camarafp_transform", "s46e simulation get_camarafp_position")
case("sim/set_camarafp_transform/2x2", "s46f simulation set_camarafp_transform [[[1, 0], [0, 1]]]")
case("sim/set_camarafp_transform/4x3",
     "s46g simulation set_camarafp_transform [[[1, 0, 0], [0, 1, 0], [0, 0, 1], [0, 0, 0]]]")
case("sim/set_camarafp_projection_matrix",
     "s46h simulation set_camarafp_projection_matrix [[[2, 0, 0, 0], [0, 2.5, 0, 0], [0, 0, -1, -0.5], [0, 0, -1, 0]]]",
     "s46i simulation get_camarafp_projection_matrix",
     "s46j simulation set_camarafp_far_clip [250.5]", "s46k simulation get_camarafp_projection_matrix",
     "s46l simulation set_camarafp_far_clip [100]", "s46m simulation get_camarafp_projection_matrix")
case("sim/set_camarafp_projection_matrix/1x4",
     "s46n simulation set_camarafp_projection_matrix [[[1, 2, 3, 4]]]")
case("sim/set_camarafp_far_clip/negative", "s46o simulation set_camarafp_far_clip [-1]",
     "s46p simulation get_camarafp_projection_matrix")
# arguments echoed as given: a float stays a float
case("sim/set_camarafp_far_clip/float", "s46y simulation set_camarafp_far_clip [100.0]",
     "s46z simulation set_camarafp_far_clip [1e2]")
case("sim/set_camarafp_position/floats", "s47a simulation set_camarafp_position [[5.0, -5, 5e0]]")
case("sim/set_object_dynamics/float", "s47b simulation set_object_dynamics [\"robot\", 1.0]")
case("sim/set_object_visibility/one-point-zero",
     "s47c simulation set_object_visibility [\"robot\", 1.0, true]",
     "s47d simulation set_object_visibility [\"robot\", true, 0.0]")
# the CameraFP is a scene object for the other services too
case("sim/set_object_position/camerafp",
     "s46s simulation set_object_position [\"CameraFP\", [1, 2.5, 3], [0.1, 0.2, 0.3]]",
     "s46t simulation get_camarafp_transform")
case("sim/set_object_visibility/camerafp",
     "s46u simulation set_object_visibility [\"CameraFP\", false, false]",
     "s46v simulation set_object_visibility [\"CameraFP\", true, false]")
case("sim/set_object_dynamics/camerafp", "s46w simulation set_object_dynamics [\"CameraFP\", false]",
     "s46x simulation set_object_dynamics [\"CameraFP\", true]")
# the CameraFP is one of the objects reset_objects puts back
case("sim/camarafp/reset", "s46q simulation reset_objects", "s46r simulation get_camarafp_transform")
case("sim/terminate-params", "s47 simulation terminate [1]")
case("sim/quit-params", "s48 simulation quit [1]")
# communication (reference §3.3): the distance depends on where physics put
# the robots, the visibility (nothing stands between them) does not
case("sim/communication", "s49 communication distance_and_view [\"robot\", \"robi\"]",
     mask="numbers")
case("sim/communication/reverse", "s49b communication distance_and_view [\"robi\", \"robot\"]",
     mask="numbers")
case("sim/communication/unknown", "s49c communication distance_and_view [\"robot\", \"nobody\"]",
     "s49d communication distance_and_view [\"nobody\", \"robot\"]")
case("sim/communication/component", "s49e communication distance_and_view [\"robot\", \"robot.pose\"]")
case("sim/communication/no-params", "s49f communication distance_and_view")
case("sim/communication/one-param", "s49g communication distance_and_view [\"robot\"]")
case("sim/communication/unknown-service", "s49h communication get_distance [\"robot\", \"robi\"]")

# --- time services (reference §3.4) ------------------------------------------
case("time/mode", "t1 time mode")
case("time/now", "t2 time now", mask="numbers")
case("time/statistics", "t3 time statistics", mask="numbers")
case("time/set_time_scale/2", "t4 time set_time_scale [2.0]", "t4b time set_time_scale [1.0]")
case("time/set_time_scale/int", "t5 time set_time_scale [1]")
case("time/set_time_scale/string", "t6 time set_time_scale [\"2\"]")
case("time/set_time_scale/zero", "t7 time set_time_scale [0]")
case("time/set_time_scale/negative", "t8 time set_time_scale [-1]")
case("time/set_time_scale/restore", "t9 time set_time_scale [1.0]")
case("time/sleep", "t10 time sleep [0.05]", wait=["t10"])
case("time/sleep/zero", "t11 time sleep [0]", wait=["t11"])
case("time/sleep/int", "t12 time sleep [0]", wait=["t12"])
case("time/sleep/none", "t13 time sleep")
case("time/sleep/empty", "t14 time sleep []")
case("time/sleep/two-args", "t15 time sleep [1, 2]")
case("time/sleep/string", "t16 time sleep [\"0.05\"]", wait=["t16"])
case("time/sleep/bad-string", "t17 time sleep [\"soon\"]")
case("time/sleep/null", "t18 time sleep [null]")
case("time/sleep/twice", "t19 time sleep [0.2]", "t20 time sleep [0.2]", wait=["t20", "t19"])
case("time/sleep/cancel", steps=[("send", b"t21 time sleep [0.3]\n"), ("pause", 0.05),
                                 ("send", b"t21 cancel\n"), ("await", "t21")])
case("time/sleep/negative", "t22 time sleep [-1]", wait=["t22"])
case("time/now-params", "t23 time now [1]")

# --- component services (reference §3.5, §4) ----------------------------------
for comp in ["robot.pose", "robot.motion", "robi.wp", "robi"]:
    case(f"comp/{comp}/get_properties", f"k1 {comp} get_properties")
    case(f"comp/{comp}/get_configurations", f"k2 {comp} get_configurations")
    case(f"comp/{comp}/set_property/unknown", f"k3 {comp} set_property [\"Nope\", 1]")
    case(f"comp/{comp}/get_local_data", f"k4 {comp} get_local_data",
         mask="numbers" if comp == "robot.pose" else None)
case("comp/robot.motion/set_property/ControlType",
     "k5 robot.motion set_property [\"ControlType\", \"Position\"]",
     "k6 robot.motion get_properties",
     "k7 robot.motion set_property [\"ControlType\", \"Velocity\"]")
case("comp/robot.motion/set_property/wrong-type",
     "k8 robot.motion set_property [\"ControlType\", 5]", "k9 robot.motion get_properties",
     "k10 robot.motion set_property [\"ControlType\", \"Velocity\"]")
case("comp/robot.motion/set_property/python-name", "k11 robot.motion set_property [\"_type\", \"Velocity\"]")
case("comp/robi/set_property/NoGravity", "k12 robi set_property [\"NoGravity\", false]")
case("comp/robot.motion/set_speed", "k13 robot.motion set_speed [0.5, 0.1]", "k14 robot.motion stop")
case("comp/robot.motion/set_speed/ints", "k15 robot.motion set_speed [0, 0]")
case("comp/robot.motion/stop", "k16 robot.motion stop")
case("comp/robot.pose/get_local_data/keys", "k17 robot.pose get_local_data", mask="numbers")
def reset_robi(cid):
    """robi back on its start, its goal there (a tolerance no motion can leave)."""
    case(cid, "rr1 simulation set_object_position [\"robi\", [0, 5, 0.1], [0, 0, 0]]",
         "rr2 robi.wp setdest [0, 5, 0.1, 1000]")


reset_robi("comp/robi.wp/reset")
case("comp/robi.wp/get_status", "k18 robi.wp get_status")
case("comp/robi.wp/setdest/here", "k19 robi.wp setdest [0, 5, 0.1]")
case("comp/robi.wp/setdest/far-speed0", "k20 robi.wp setdest [9, 5, 0.1, 0.5, 0.0]",
     "k21 robi.wp get_status", "k22 robi.wp setdest [0, 5, 0.1]")
case("comp/robi.wp/setdest/tolerance", "k23 robi.wp setdest [0, 5, 0.1, 1.0]")
case("comp/robi.wp/setdest/six", "k24 robi.wp setdest [0, 5, 0.1, 1.0, 1.0, 1.0]")
case("comp/robi.wp/stop-resume", "k25 robi.wp stop", "k26 robi.wp get_status",
     "k27 robi.wp resume", "k28 robi.wp setdest [0, 5, 0.1]")
reset_robi("comp/robi.wp/goto/here/reset")
case("comp/robi.wp/goto/here", "w1 robi.wp goto [0, 5, 0.1]", wait=["w1"])
reset_robi("comp/robi.wp/goto/cancel/reset")
case("comp/robi.wp/goto/cancel", steps=[("send", b"w2 robi.wp goto [0, 50, 0.1]\n"), ("pause", 0.05),
                                        ("send", b"w2 cancel\n"), ("await", "w2")])
reset_robi("comp/robi.wp/goto/preempt/reset")
case("comp/robi.wp/goto/preempt", "w3 robi.wp goto [0, 50, 0.1]", "w4 robi.wp goto [0, 5, 0.1, 1.0]",
     wait=["w3", "w4"])
reset_robi("comp/robi.wp/goto/arity/reset")
case("comp/robi.wp/goto/arity", "w5 robi.wp goto [0, 5]")
reset_robi("comp/robi.wp/goto/none/reset")
case("comp/robi.wp/goto/none", "w6 robi.wp goto")
reset_robi("comp/robi.wp/goto/seven/reset")
case("comp/robi.wp/goto/seven", "w7 robi.wp goto [0, 5, 0.1, 1, 1, 1]")
reset_robi("comp/robi.wp/goto/strings/reset")
case("comp/robi.wp/goto/strings", "w8 robi.wp goto [\"a\", \"b\", \"c\"]")
reset_robi("comp/robi.wp/goto/setdest-while-running/reset")
case("comp/robi.wp/goto/setdest-while-running",
     steps=[("send", b"w9 robi.wp goto [0, 50, 0.1]\n"), ("pause", 0.05),
            ("send", b"w10 robi.wp setdest [0, 5, 0.1]\n"), ("await", "w10"),
            ("send", b"w9 cancel\n"), ("await", "w9")])
reset_robi("comp/robi.wp/goto/then-get_status/reset")
case("comp/robi.wp/goto/then-get_status", "w12 robi.wp goto [0, 5, 0.1]", "w13 robi.wp get_status",
     wait=["w12"])
reset_robi("comp/robi.wp/goto/stop-resume-cancel/reset")
case("comp/robi.wp/goto/stop-resume-cancel",
     steps=[("send", b"w14 robi.wp goto [0, 50, 0.1]\n"), ("pause", 0.05),
            ("send", b"w15 robi.wp stop\n"), ("await", "w15"),
            ("send", b"w16 robi.wp get_status\n"), ("await", "w16"),
            ("send", b"w17 robi.wp resume\n"), ("await", "w17"),
            ("send", b"w14 cancel\n"), ("await", "w14")])
reset_robi("comp/robi.wp/goto/sleep-beside/reset")
case("comp/robi.wp/goto/sleep-beside", "w18 robi.wp goto [0, 5, 0.1]", "w19 time sleep [0.05]",
     "w20 time mode", wait=["w18", "w19"])
case("comp/robi.wp/restore", "w11 robi.wp setdest [0, 5, 0.1]")

# --- the catalogue's types (issue 11): their component services ---------------
# Per type: get_properties, get_configurations, get_local_data (sensors; numbers
# masked where they follow motion or time), set_property of each property with
# a good value and a bad one (then get_properties, then the default back), and
# the type's simple services with good and bad arguments.
def component(comp, sensor=True, data_mask="data"):
    case(f"comp/{comp}/get_properties", f"t1 {comp} get_properties")
    case(f"comp/{comp}/get_configurations", f"t2 {comp} get_configurations", mask="round")
    if sensor:
        case(f"comp/{comp}/get_local_data", f"t3 {comp} get_local_data", mask=data_mask)


def prop(comp, name, good, bad, default):
    """set_property with a good and a bad value, each shown and undone."""
    for label, value in (("good", good), ("bad", bad)):
        case(f"comp/{comp}/set_property/{name}/{label}",
             f"t4 {comp} set_property {p([name, value])}", f"t5 {comp} get_properties",
             f"t6 {comp} set_property {p([name, default])}")


def robot(name):
    case(f"comp/{name}/get_properties", f"t7 {name} get_properties")
    case(f"comp/{name}/get_configurations", f"t8 {name} get_configurations")


# Teleport (actuators/teleport.py): translate/rotate move the target; the
# Pose on the same robot shows where the robot is pinned, a tick later.
component("tele.tp", sensor=False)
case("comp/tele.tp/set_property/unknown", "t9 tele.tp set_property [\"Nope\", 1]")
case("comp/tele.pose/get_local_data/pinned", "t10 tele.pose get_local_data", mask="data")
for label, steps, undo in [
        ("translate/one", ["translate [1.5]"], ["translate [-1.5]"]),
        ("translate/three", ["translate [1, -2, 0.5]"], ["translate [-1, 2, -0.5]"]),
        # lifted first: a roll would put the body into the ground (physics)
        ("rotate/one", ["translate [0, 0, 1]", "rotate [0.25]"],
         ["rotate [-0.25]", "translate [0, 0, -1]"]),
        ("rotate/three", ["rotate [0, 0, 1.5]"], ["rotate [0, 0, -1.5]"])]:
    seq = []
    for i, call in enumerate(steps + ["get"] + undo + ["get"]):
        rid = f"t1{i}"
        if call == "get":  # 0.1 s of simulated time on each server, then the pose
            seq += [("send", f"{rid}s time sleep [0.1]\n".encode()), ("await", f"{rid}s"),
                    ("send", f"{rid} tele.pose get_local_data\n".encode())]
        else:
            seq += [("send", f"{rid} tele.tp {call}\n".encode())]
        seq.append(("await", rid))
    case(f"comp/tele.tp/{label}", mask="data", steps=seq)
# the target through Teleport's input stream (the actuator's frame goes there)
case("comp/tele.tp/stream", mask="data", steps=[
    ("write", ("tele.tp", b'{"x": 11.5, "y": -1.0, "z": 0.8, "yaw": 0.5, "pitch": 0.0, "roll": 0.0}\n')),
    ("send", b"t84 time sleep [0.1]\n"), ("await", "t84"),
    ("send", b"t85 tele.pose get_local_data\n"), ("await", "t85"),
    ("write", ("tele.tp", b'{"x": 10.5, "y": 0.0, "z": 0.3, "yaw": 0.0, "pitch": 0.0, "roll": 0.0}\n')),
    ("send", b"t86 time sleep [0.1]\n"), ("await", "t86"),
    ("send", b"t87 tele.pose get_local_data\n"), ("await", "t87")])
for svc in ["translate", "rotate"]:
    case(f"comp/tele.tp/{svc}/none", f"t15 tele.tp {svc}")
    case(f"comp/tele.tp/{svc}/four", f"t16 tele.tp {svc} [0, 0, 0, 0]")
    case(f"comp/tele.tp/{svc}/bad-type", f"t17 tele.tp {svc} [\"x\"]")
    case(f"comp/tele.tp/{svc}/null", f"t18 tele.tp {svc} [null]")

# MotionXYW, Destination, Orientation, ForceTorque, ExternalForce, Drag (at rest)
component("mover.xyw", sensor=False)
prop("mover.xyw", "ControlType", "Position", 5, "Velocity")
component("mover.dest", sensor=False)
prop("mover.dest", "Tolerance", 0.25, "x", 0.5)
prop("mover.dest", "Speed", 2.5, "x", 5.0)
prop("mover.dest", "ControlType", "Position", 5, "Velocity")
prop("mover.dest", "RemainAtDestination", True, "yes", False)
case("comp/mover.dest/get_status", "t31 mover.dest get_status")
component("mover.orient", sensor=False)
prop("mover.orient", "tolerance", 0.05, "x", 0.02)
prop("mover.orient", "ControlType", "Position", 5, "Velocity")
prop("mover.orient", "speed", 1.5, "x", float("inf"))  # last: its default is Infinity
# Orientation's fields through its input stream (infinite speed: at once), seen by a Pose
case("comp/mover.orient/stream-yaw", mask="data", steps=[
    ("write", ("mover.orient", b'{"yaw": 1.25, "pitch": 0.0, "roll": 0.0}\n')),
    ("send", b"t80 time sleep [0.1]\n"), ("await", "t80"),
    ("send", b"t81 mover.pose get_local_data\n"), ("await", "t81"),
    ("write", ("mover.orient", b'{"yaw": 0.0, "pitch": 0.0, "roll": 0.0}\n')),
    ("send", b"t82 time sleep [0.1]\n"), ("await", "t82"),
    ("send", b"t83 mover.pose get_local_data\n"), ("await", "t83")])
component("mover.ft", sensor=False)
prop("mover.ft", "RobotFrame", True, "yes", False)
component("mover.ef", sensor=False)
case("comp/mover.ef/set_property/unknown", "t19 mover.ef set_property [\"Nope\", 1]")
component("mover.drag", sensor=False)
prop("mover.drag", "DragCoeffX", 0.5, "x", 0.09)
prop("mover.drag", "DragCoeffZ", 1.0, [], 0.5)

# SearchAndRescue, Collision (no victim in reach, nothing touching)
component("rescuer.sar")
case("comp/rescuer.sar/get_robot_abilities", "t20 rescuer.sar get_robot_abilities")
case("comp/rescuer.sar/get_robot_abilities/extra", "t21 rescuer.sar get_robot_abilities [1]")
case("comp/rescuer.sar/get_victim_requirements", "t22 rescuer.sar get_victim_requirements")
case("comp/rescuer.sar/get_victim_severity", "t23 rescuer.sar get_victim_severity")
case("comp/rescuer.sar/heal", "t24 rescuer.sar heal", wait=["t24"])
case("comp/rescuer.sar/heal/extra", "t25 rescuer.sar heal [1]")
prop("rescuer.sar", "Heal_range", 3.5, "x", 2.0)
prop("rescuer.sar", "Abilities", "1,2,3", 5, "1,2")
prop("rescuer.sar", "Angle", 45.0, "x", 60.0)
prop("rescuer.sar", "Freq", 2.0, None, 3.0)
component("rescuer.col")
prop("rescuer.col", "only_objects_with_property", "Object", 5, "")

# Victim (a pseudo-robot): heal lowers its Severity
robot("victim")
case("comp/victim/set_property/NoGravity", "t26 victim set_property [\"NoGravity\", true]",
     "t27 victim get_properties", "t28 victim set_property [\"NoGravity\", false]")
case("comp/victim/heal", "t29 victim heal")
case("comp/victim/heal/extra", "t30 victim heal [1]")

# Pioneer3DX: MotionVWDiff and the motion sensors, at rest
def sleep_then(cid, calls, mask="data"):
    """Each call, then 0.25 s of simulated time (every sensor of the scene
    ticks at least twice), then the next: awaited one by one."""
    seq = []
    for i, call in enumerate(calls):
        if call == "sleep":
            seq += [("send", f"ts{i} time sleep [0.25]\n".encode()), ("await", f"ts{i}")]
        else:
            seq += [("send", f"tc{i} {call}\n".encode()), ("await", f"tc{i}")]
    case(cid, mask=mask, steps=seq)


robot("p3dx")
prop("p3dx", "FixTurningSpeed", 0.6, "x", 0.52)
prop("p3dx", "HasSuspension", True, "yes", False)
component("p3dx.motion", sensor=False)
case("comp/p3dx.motion/set_speed", "t40 p3dx.motion set_speed [0, 0]",
     "t41 p3dx.motion set_speed [0.0, 0.0]")
case("comp/p3dx.motion/set_speed/one", "t42 p3dx.motion set_speed [0]")
case("comp/p3dx.motion/set_speed/none", "t43 p3dx.motion set_speed")
case("comp/p3dx.motion/stop", "t44 p3dx.motion stop")
case("comp/p3dx.motion/stop/extra", "t45 p3dx.motion stop [1]")
case("comp/p3dx.motion/set_speed/bad-type", "t46 p3dx.motion set_speed [\"x\", 0]")
for comp in ["p3dx.odo", "p3dx.odoraw", "p3dx.ododiff", "p3dx.gyro", "p3dx.clock"]:
    component(comp)
component("p3dx.vel")
prop("p3dx.vel", "ComputationMode", "Position", 5, "Velocity")
component("p3dx.acc")
prop("p3dx.acc", "ComputationMode", "Velocity", 5, "Velocity")
case("comp/p3dx.acc/set_property/ComputationMode/position",
     "t47 p3dx.acc set_property [\"ComputationMode\", \"Position\"]",
     "t48 p3dx.acc get_properties")
case("comp/p3dx.acc/set_property/ComputationMode/restore",
     "t49 p3dx.acc set_property [\"ComputationMode\", \"Velocity\"]")
component("p3dx.bat", data_mask="numbers")
prop("p3dx.bat", "DischargingRate", 0.5, "x", 0.05)
# Proximity: the robots within its range, by name
component("p3dx.prox")
prop("p3dx.prox", "Range", 10.5, "x", 30.0)
prop("p3dx.prox", "Track", "Victim_Tag", 5, "Robot_Tag")
sleep_then("comp/p3dx.prox/set_range", ["p3dx.prox set_range [12.5]", "sleep",
                                        "p3dx.prox get_local_data", "p3dx.prox set_range [30]",
                                        "sleep", "p3dx.prox get_local_data"])
case("comp/p3dx.prox/set_range/string", "t50 p3dx.prox set_range [\"30\"]",
     "t51 p3dx.prox get_properties", "t52 p3dx.prox set_range [30.0]")
case("comp/p3dx.prox/set_range/bad-type", "t53 p3dx.prox set_range [\"x\"]")
case("comp/p3dx.prox/set_range/none", "t54 p3dx.prox set_range")
sleep_then("comp/p3dx.prox/set_tracked_tag", [
    "p3dx.prox set_tracked_tag [\"Victim_Tag\"]", "sleep", "p3dx.prox get_local_data",
    "p3dx.prox set_tracked_tag [\"Robot_Tag\"]", "sleep", "p3dx.prox get_local_data"])
case("comp/p3dx.prox/set_tracked_tag/number", "t55 p3dx.prox set_tracked_tag [5]",
     "t56 p3dx.prox get_properties", "t57 p3dx.prox set_tracked_tag [\"Robot_Tag\"]")
case("comp/p3dx.prox/set_tracked_tag/none", "t58 p3dx.prox set_tracked_tag")

# a Battery inside the Charging zone: full, so "Charged"
component("morsy.bat")
sleep_then("comp/morsy.bat/set_property/DischargingRate", [
    "morsy.bat set_property [\"DischargingRate\", 0.5]", "sleep", "morsy.bat get_local_data",
    "morsy.bat set_property [\"DischargingRate\", 0.05]"])

# the other robots
for name in ["b21", "morsy", "jido", "segway", "patrol", "fake"]:
    robot(name)
prop("segway", "FixTurningSpeed", 1.5, "x", 1.16)
prop("patrol", "FixTurningSpeed", 0.5, "x", 0.0)

# the laser family on the FakeRobot, 40 m up (nothing in reach), and the altimeter
for comp in ["fake.sick", "fake.hokuyo", "fake.ldmrs", "fake.ir", "fake.laser"]:
    component(comp)
prop("fake.sick", "laser_range", 20.5, "x", 30.0)
prop("fake.sick", "resolution", 2.0, "x", 1.0)
prop("fake.sick", "Visible_arc", True, "yes", False)
prop("fake.ldmrs", "layers", 2, "x", 4)
prop("fake.ldmrs", "layer_offset", 0.25, [], 0.125)
prop("fake.ir", "laser_range", 1.5, None, 2.0)
component("fake.radar")
prop("fake.radar", "MaxRange", 10.5, "x", 30.0)
# the air sensors on the FakeRobot (issue 12): no fire in the scene, no motion
component("fake.baro")
prop("fake.baro", "ReferencePressure", 100000.5, "x", 101325)
component("fake.temp")
prop("fake.temp", "FireTag", "Lava", 5, "Fire")
prop("fake.temp", "DefaultTemperature", 20.5, "x", 15.0)
prop("fake.temp", "Alpha", 0.5, [], 0.2)
component("fake.air")
prop("fake.air", "ComputationMode", "Position", 5, "Automatic")

# PTU and Gripper on the B21 (a PTU turns its bases kinematically in the
# oracle: where it stops within its tolerance is not compared)
component("b21.ptu", sensor=False)
prop("b21.ptu", "Manual", True, "yes", False)
case("comp/b21.ptu/get_pan_tilt", "t60 b21.ptu get_pan_tilt", mask="round")
case("comp/b21.ptu/set_pan_tilt/here", "t61 b21.ptu set_pan_tilt [0, 0]", wait=["t61"])
case("comp/b21.ptu/set_pan_tilt", "t62 b21.ptu set_pan_tilt [0.2, -0.1]", "t63 b21.ptu get_pan_tilt",
     wait=["t62"], mask="numbers")
case("comp/b21.ptu/set_pan_tilt/back", "t64 b21.ptu set_pan_tilt [0, 0]", wait=["t64"])
case("comp/b21.ptu/set_pan_tilt/one", "t65 b21.ptu set_pan_tilt [0]")
case("comp/b21.ptu/set_pan_tilt/none", "t66 b21.ptu set_pan_tilt")
case("comp/b21.ptu/look_at_point", "t67 b21.ptu look_at_point [12, -10, 1.3]", wait=["t67"])
case("comp/b21.ptu/look_at_object", "t68 b21.ptu look_at_object [\"jido\"]", wait=["t68"],
     mask="numbers")
case("comp/b21.ptu/look_at_object/back", "t69 b21.ptu set_pan_tilt [0, 0]", wait=["t69"])
case("comp/b21.ptu/look_at_object/unknown", "t70 b21.ptu look_at_object [\"nope\"]", wait=["t70"])
case("comp/b21.ptu/look_at_point/two", "t71 b21.ptu look_at_point [1, 2]")
prop("b21.ptu", "Speed", 2.0, "x", 1.0)
prop("b21.ptu", "Tolerance", 0.05, "x", 0.01)
component("b21.posture")
case("comp/b21.posture/after-set_pan_tilt", mask="numbers", steps=[
    ("send", b"t75 b21.ptu set_pan_tilt [0.2, -0.1]\n"), ("await", "t75"),
    ("send", b"t76 b21.posture get_local_data\n"), ("await", "t76"),
    ("send", b"t77 b21.ptu set_pan_tilt [0, 0]\n"), ("await", "t77"),
    ("send", b"t78 time sleep [0.1]\n"), ("await", "t78"),
    ("send", b"t79 b21.posture get_local_data\n"), ("await", "t79")])
component("b21.gripper", sensor=False)
case("comp/b21.gripper/grab", "t72 b21.gripper grab")
case("comp/b21.gripper/release", "t73 b21.gripper release")
case("comp/b21.gripper/grab/extra", "t74 b21.gripper grab [1]")
prop("b21.gripper", "Distance", 1.0, "x", 0.5)
prop("b21.gripper", "Angle", 30.0, [], 60.0)

# --- stream line formats (reference §2.3, §2.4) --------------------------------
stream("stream/robot.pose/line", "robot.pose")
for name in ["p3dx.odo", "p3dx.vel", "p3dx.bat", "p3dx.prox", "p3dx.clock", "fake.sick", "fake.ir"]:
    stream(f"stream/{name}/line", name)

# --- a component moved on its robot (last: it leaves rounding noise in the
# component's offset, which get_configurations would show) -------------------
# (the second request a tick later: MORSE's components refresh their pose
# in their own action(), so an answer in the same read shows the old one)
case("sim/set_object_position/component-moves-it", mask="round", steps=[
    ("send", b's38b simulation set_object_position ["robot.pose", [0, 0, 1.1]]\n'), ("await", "s38b"),
    ("pause", 0.1), ("send", b"s38c robot.pose get_configurations\n"), ("await", "s38c")])
case("sim/set_object_position/component-back", mask="round", steps=[
    ("send", b's38d simulation set_object_position ["robot.pose", [0, 0, 0.1]]\n'), ("await", "s38d"),
    ("pause", 0.1), ("send", b"s38e robot.pose get_configurations\n"), ("await", "s38e")])

# --- the end: quit answers, then the server exits -----------------------------
case("sim/quit", "q1 simulation quit")
CASES[-1]["quits"] = True  # the server exits (with status 0, nothing alarming)
