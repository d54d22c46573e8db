"""pymorse 1.4 against ``examples/scene_ground_catalogue.py`` (every ground
type of MORSE's catalogue), run by test_catalogue_pymorse.py with pymorse's
interpreter:

    python catalogue_scenario.py --port N --types types.json

``types.json`` is ``morsim components --json`` (the library's description
of every type). The script checks, through pymorse's own objects:

* every robot of the scene is in ``simu.robots`` and every type of the
  ground catalogue is in the scene (``simulation details``);
* every component answers get_properties, get_configurations and
  get_local_data, and its record has the fields its type describes, in
  that order (at its default level);
* every streamed sensor sends such a record (Collision only while it
  touches something: none here); every actuator takes a line on its stream;
* a few behaviours of each kind: MotionVW, MotionVWDiff and MotionXYW move
  their robots, Teleport's translate moves its target, the PTU turns and
  its PTUPosture reads it, the arm's joint turns and ArmaturePose reads it,
  the battery drains, the Sick has 181 rays.

It prints one line per step and ``CATALOGUE OK`` at the end; any failure
exits non-zero.
"""

import argparse
import json
import sys
import time
import warnings

warnings.simplefilter("ignore", DeprecationWarning)
from pymorse import Morse  # noqa: E402

ROBOTS = ["atrv", "b21", "pioneer", "segway", "morsy", "patrolbot", "jido", "pinned",
          "victim", "fake"]
# The ground catalogue (issue 11; reference 4.1, 4.2, 4.4).
GROUND = [
    "ATRV", "Pioneer3DX", "B21", "SegwayRMP400", "Morsy", "Jido", "PatrolBot", "Victim",
    "FakeRobot",
    "Pose", "Odometry", "Velocity", "Gyroscope", "Accelerometer", "Battery", "Clock",
    "LaserScanner", "Sick", "Hokuyo", "SickLDMRS", "Infrared", "Proximity", "Collision",
    "RadarAltimeter", "SearchAndRescue", "PTUPosture", "ArmaturePose",
    "MotionVW", "MotionVWDiff", "MotionXYW", "Waypoint", "Destination", "Teleport",
    "Orientation", "ForceTorque", "ExternalForce", "Drag", "PTU", "KukaLWR", "Gripper",
]
# Sensors that publish only on an event (nothing touches the Collision).
SILENT = {"Collision"}


def log(*a):
    print(*a, flush=True)


def expected_fields(desc, level):
    return [f["name"] for f in desc["fields"]
            if not f["levels"] or level is None or level in f["levels"]]


def component(simu, fqn):
    obj = simu  # a mounted component is reached through its parent: jido.arm.arm_pose
    for part in fqn.split("."):
        obj = getattr(obj, part)
    return obj


def result(future, what):
    value = future.result(timeout=20)
    log(what, json.dumps(value)[:160])
    return value


def wait_for(pred, what, seconds=20.0):
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        got = pred()
        if got:
            return got
        time.sleep(0.1)
    raise AssertionError("timed out: " + what)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--host", default="127.0.0.1")
    ap.add_argument("--port", type=int, required=True)
    ap.add_argument("--types", required=True)
    a = ap.parse_args()
    with open(a.types) as f:
        types = {t["name"]: t for t in json.load(f)["types"]}
    by_class = {}  # what details reports -> the type's description
    for t in types.values():
        by_class.setdefault(t.get("morse_class", t["name"]), t)
        for cls in t.get("level_classes", {}).values():
            by_class.setdefault(cls, t)

    simu = Morse(a.host, a.port)
    try:
        assert set(ROBOTS) <= set(simu.robots), simu.robots
        details = simu.rpc("simulation", "details")
        seen = set()
        comps = {}
        for r in details["robots"]:
            seen.add(r["type"])
            for fqn, c in r["components"].items():
                comps[fqn] = c
        log("components", len(comps))

        # every component: its three introspection services, its record
        for fqn, c in sorted(comps.items()):
            comp = component(simu, fqn)
            props = result(comp.get_properties(), fqn + " get_properties")
            assert isinstance(props, dict) and "properties" in props, props
            confs = result(comp.get_configurations(), fqn + " get_configurations")
            assert isinstance(confs, dict), confs
            # MORSE's sensors have get_local_data; its actuators do not
            data = None
            if "get_local_data" in c.get("services", []):
                data = result(comp.get_local_data(), fqn + " get_local_data")
            # the type whose name or MORSE class details reported
            fits = []
            for t in types.values():
                if c["type"] in (t["name"], t.get("morse_class")) or \
                        c["type"] in t.get("level_classes", {}).values():
                    level = next((lv for lv, cls in t.get("level_classes", {}).items()
                                  if cls == c["type"]), t["default_level"])
                    if data is None or list(data) == expected_fields(t, level):
                        fits.append(t)
            # presets of one class (Sick, Hokuyo...) differ by their defaults
            conf = confs["configurations"]
            # (a Sick is a LaserScanner with MORSE's defaults: both fit)
            same = [t for t in fits if all(conf.get(pr["name"]) == pr["default"]
                                           for pr in t["properties"] if pr["name"] in conf)]
            if not same and len(fits) == 1:
                same = fits
            assert same, (fqn, c["type"], data and list(data), [t["name"] for t in fits])
            desc = same[0]
            seen.update(t["name"] for t in same)
            if data is None:
                data = {f["name"]: f["default"] for f in desc["fields"]}
            c["desc"] = desc
            c["fields"] = list(data)

        # every type of the ground catalogue is in the scene
        wanted = set(GROUND)
        missing = wanted - seen
        assert not missing, "types not in the scene: %s" % sorted(missing)
        log("types", len(seen))

        # every streamed sensor publishes its record; every actuator takes a line
        objects = simu.rpc("simulation", "get_scene_objects")  # {robot: [children, xyz, quat]}
        for fqn, c in sorted(comps.items()):
            if not c.get("stream_interfaces"):
                continue
            comp = component(simu, fqn)
            direction = c["stream_interfaces"][0][1]
            if direction == "OUT":
                if c["desc"]["name"] in SILENT:
                    assert comp.get(timeout=0.5) is None, fqn
                    continue
                rec = comp.get(timeout=20)
                assert rec is not None, fqn + ": no record within 20 s"
                assert list(rec) == c["fields"], (fqn, list(rec), c["fields"])
            else:
                # the defaults, but a goal (Waypoint, Destination, Teleport)
                # where the robot is: MORSE starts them at the actuator
                line = {f["name"]: f["default"] for f in c["desc"]["fields"]}
                if {"x", "y", "z"} <= set(line):
                    at = objects[fqn.split(".")[0]][1]
                    line.update(x=at[0], y=at[1], z=at[2])
                comp.publish(line)
        log("streams ok")

        # -- behaviours
        p0 = simu.atrv.pose.get(timeout=10)
        simu.atrv.motion.publish({"v": 0.5, "w": 0.0})
        d0 = simu.pioneer.pose.get(timeout=10)
        simu.pioneer.motion.publish({"v": 0.5, "w": 0.0})
        m0 = simu.morsy.pose.get(timeout=10)
        simu.morsy.motion.publish({"x": 0.0, "y": 0.5, "w": 0.0})
        pin0 = simu.pinned.pose.get(timeout=10)
        result(simu.pinned.teleport.translate(1.0, 0.0, 0.0), "translate")
        ptu = simu.jido.ptu.set_pan_tilt(0.5, 0.2)
        result(simu.jido.arm.set_rotation("kuka_2", 0.5), "set_rotation")
        simu.sleep(2.0)
        simu.atrv.motion.publish({"v": 0.0, "w": 0.0})
        simu.pioneer.motion.publish({"v": 0.0, "w": 0.0})
        simu.morsy.motion.publish({"x": 0.0, "y": 0.0, "w": 0.0})

        p1 = simu.atrv.pose.get(timeout=10)  # faces -x
        assert p0["x"] - p1["x"] > 0.4, (p0, p1)
        d1 = simu.pioneer.pose.get(timeout=10)
        assert d1["x"] - d0["x"] > 0.4, (d0, d1)
        m1 = simu.morsy.pose.get(timeout=10)
        assert m1["y"] - m0["y"] > 0.4, (m0, m1)
        pin1 = simu.pinned.pose.get(timeout=10)
        assert abs(pin1["x"] - pin0["x"] - 1.0) < 1e-6, (pin0, pin1)
        log("moved", p1["x"] - p0["x"], d1["x"] - d0["x"], m1["y"] - m0["y"])

        ptu.result(timeout=20)
        pan = wait_for(lambda: (lambda r: r if abs(r["pan"] - 0.5) < 0.02 else None)(
            simu.jido.ptu.posture.get(timeout=10)), "PTUPosture reads pan 0.5")
        assert abs(pan["tilt"] - 0.2) < 0.02, pan
        joints = wait_for(lambda: (lambda r: r if abs(r["kuka_2"] - 0.5) < 0.02 else None)(
            simu.jido.arm.arm_pose.get(timeout=10)), "ArmaturePose reads kuka_2 = 0.5")
        log("joints", pan, joints["kuka_2"])

        battery = simu.atrv.battery.get(timeout=10)
        assert battery["charge"] < 100.0 and battery["status"] == "Discharging", battery
        scan = simu.atrv.sick.get(timeout=10)
        assert len(scan["range_list"]) == 181 and len(scan["point_list"]) == 181
        log("battery", battery, "sick rays", len(scan["range_list"]))
    except BaseException:
        simu.close(cancel_async_services=True, wait_publishers=False)
        raise

    # pymorse's quit() calls close(), which raises on Python >= 3.8 and then
    # hangs (scenario.py says why): quit by hand.
    simu.rpc("simulation", "quit")
    simu.close(wait_publishers=False)
    log("CATALOGUE OK")


if __name__ == "__main__":
    main()
