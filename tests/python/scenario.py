"""The end-to-end client scenario, run as a subprocess by the tests with any
Python interpreter, against ``examples/scene_atrv.py`` (or the fake server):

    python scenario.py --client morsim|pymorse --port N

``robot`` (ATRV) has ``pose`` (Pose) and ``motion`` (MotionVW); ``robot2``
has ``pose`` and ``waypoint`` (Waypoint). The script reads the Pose stream,
drives with MotionVW, sends a Waypoint destination on its stream, calls
``goto`` and cancels it (expects MorseServicePreempted), lets a short
``goto`` arrive, uses ``sleep`` and ``time``, and quits. It prints one line
per step and ``SCENARIO OK`` at the end; any failure exits non-zero.
"""

import argparse
import math
import sys
import time


def log(*a):
    print(*a, flush=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--client", choices=["morsim", "pymorse"], required=True)
    ap.add_argument("--host", default="127.0.0.1")
    ap.add_argument("--port", type=int, required=True)
    ap.add_argument("--physics", action="store_true", help="real physics: looser checks")
    a = ap.parse_args()

    if a.client == "pymorse":
        import warnings

        warnings.simplefilter("ignore", DeprecationWarning)
        import pymorse as mod
        from pymorse import Morse, MorseServicePreempted
    else:
        import morsim.client as mod
        from morsim.client import Morse, MorseServicePreempted
    log("client", mod.__name__, "python", sys.version.split()[0])

    simu = Morse(a.host, a.port)
    try:
        assert {"robot", "robot2"} <= set(simu.robots), simu.robots

        # -- Pose stream
        p0 = simu.robot.pose.get(timeout=10)
        assert p0 is not None, "no Pose record within 10 s"
        for k in ("timestamp", "x", "y", "z", "yaw", "pitch", "roll"):
            assert k in p0, (k, p0)
        assert 0.0 < p0["z"] < 0.3, p0
        log("pose", p0)

        # -- time and sleep (simulated seconds)
        t0 = simu.time()
        simu.sleep(0.5)
        t1 = simu.time()
        assert t1 - t0 >= 0.5 - 1e-6, (t0, t1)
        log("slept", t1 - t0)

        # -- MotionVW on its stream
        simu.robot.motion.publish({"v": 1.0, "w": 0.0})
        simu.sleep(1.5)
        p1 = simu.robot.pose.get(timeout=10)
        simu.robot.motion.publish({"v": 0.0, "w": 0.0})
        dx = p1["x"] - p0["x"]
        assert (0.7 if a.physics else 1.4) < dx < 1.7, (p0, p1)
        log("moved", dx)

        # -- Waypoint: destination on the stream
        assert simu.robot2.waypoint.get_status() == "Arrived"
        q0 = simu.robot2.pose.get(timeout=10)
        simu.robot2.waypoint.publish({"x": q0["x"] + 2.0, "y": q0["y"], "z": 0.0,
                                      "tolerance": 0.3, "speed": 1.0})
        simu.sleep(0.5)
        status = simu.robot2.waypoint.get_status().result(timeout=10)
        assert status == "Transit", status
        log("waypoint status", status)

        # -- goto, then cancel: PREEMPTED
        far = simu.robot2.waypoint.goto(q0["x"] + 50.0, q0["y"], 0.0)
        simu.sleep(0.3)
        assert not far.done(), "a 50 m goto finished in 0.3 s"
        far.cancel()
        try:
            far.result(timeout=10)
        except MorseServicePreempted:
            log("goto preempted")
        else:
            raise AssertionError("a cancelled goto did not answer PREEMPTED")

        # -- a short goto arrives
        q1 = simu.robot2.pose.get(timeout=10)
        near = simu.robot2.waypoint.goto(q1["x"] + 1.0, q1["y"], 0.0, 0.3, 1.0)
        deadline = time.monotonic() + 30
        while not near.done() and time.monotonic() < deadline:
            simu.sleep(0.25)
        assert near.result(timeout=1) == "Arrived"
        q2 = simu.robot2.pose.get(timeout=10)
        assert math.hypot(q2["x"] - (q1["x"] + 1.0), q2["y"] - q1["y"]) < 0.6, (q1, q2)
        log("goto arrived", q2)
    except BaseException:
        if a.client == "pymorse":
            simu.close(cancel_async_services=True, wait_publishers=False)
        else:
            simu.close(cancel_async_services=True, timeout=2)
        raise

    # -- quit
    if a.client == "pymorse":
        # pymorse.quit() calls close(), which raises on Python >= 3.8 (its
        # lazy_init bug) and then hangs: quit by hand, close without the
        # publisher wait.
        simu.rpc("simulation", "quit")
        simu.close(wait_publishers=False)
    else:
        simu.quit()
    log("SCENARIO OK")


if __name__ == "__main__":
    main()
