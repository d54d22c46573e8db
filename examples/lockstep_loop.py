"""A lockstep control loop on examples/scene_atrv.py: the simulation advances
only when this client says so (morsim's extension of MORSE's time-sync port),
so the controller sees every state it acts on, however slow it is.

    morsim run examples/scene_atrv.py &
    python3 examples/lockstep_loop.py --steps 600 --quit

Every control period (``--period`` ticks) it reads the pose with the
``get_local_data`` service (services answer while the world waits), computes
(v, w) towards a target with a proportional law, applies it with
``set_speed``, and then releases the next ticks with ``simu.step(n)``.
"""

import argparse
import math

from morsim.client import Morse


def clamp(v, lo, hi):
    return max(lo, min(hi, v))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--host", default="localhost")
    ap.add_argument("--port", type=int, default=4000)
    ap.add_argument("--sync-port", type=int, default=6000)
    ap.add_argument("--steps", type=int, default=600, help="ticks to run in total")
    ap.add_argument("--period", type=int, default=6, help="ticks per control period")
    ap.add_argument("--target", type=float, nargs=2, default=[2.0, 1.0], metavar=("X", "Y"))
    ap.add_argument("--quit", action="store_true")
    args = ap.parse_args()

    with Morse(args.host, args.port, sync_port=args.sync_port) as simu:
        tick = simu.step(1)  # connects, switches the sync port to lockstep
        print("lockstep from tick %d (t=%.3f s)" % (tick, tick.time))
        first = None
        tx, ty = args.target
        for _ in range(args.steps // args.period):
            p = simu.robot.pose.get_local_data().result(timeout=10)
            dist = math.hypot(tx - p["x"], ty - p["y"])
            if first is None:
                first = dist
            err = math.atan2(ty - p["y"], tx - p["x"]) - p["yaw"]
            err = math.atan2(math.sin(err), math.cos(err))
            w = clamp(2.0 * err, -1.0, 1.0)
            v = clamp(0.8 * dist, 0.0, 1.0) if abs(err) < 0.6 else 0.0
            if dist < 0.1:
                v = w = 0.0
            simu.robot.motion.set_speed(v, w).result(timeout=10)
            tick = simu.step(args.period)
        p = simu.robot.pose.get_local_data().result(timeout=10)
        dist = math.hypot(tx - p["x"], ty - p["y"])
        print("tick %d (t=%.3f s): at (%.2f, %.2f), %.2f m from the target (was %.2f m)"
              % (tick, tick.time, p["x"], p["y"], dist, first))
        simu.robot.motion.set_speed(0.0, 0.0).result(timeout=10)
        if dist < first / 2:
            print("LOCKSTEP OK")
        simu.lockstep_release()
        if args.quit:
            simu.quit()


if __name__ == "__main__":
    main()
