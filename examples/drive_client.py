"""Drive examples/scene_atrv.py with morsim.client (or pymorse 1.4: the
same code runs with ``--pymorse``, since the two share their API).

    morsim run examples/scene_atrv.py &
    python3 examples/drive_client.py            # add --quit to stop the simulator

It reads the Pose stream, drives ``robot`` forward and round a curve with
MotionVW, and sends ``robot2`` to a point with the Waypoint's async ``goto``
service, waiting in *simulated* time with ``sleep``.
"""

import argparse
import math


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--host", default="localhost")
    ap.add_argument("--port", type=int, default=4000)
    ap.add_argument("--pymorse", action="store_true", help="use pymorse instead of morsim.client")
    ap.add_argument("--quit", action="store_true", help="stop the simulator at the end")
    args = ap.parse_args()

    if args.pymorse:
        from pymorse import Morse
    else:
        from morsim.client import Morse

    simu = Morse(args.host, args.port)
    print("robots:", simu.robots)

    start = simu.robot.pose.get()
    print("robot starts at x=%.2f y=%.2f yaw=%.2f" % (start["x"], start["y"], start["yaw"]))

    simu.robot.motion.publish({"v": 1.0, "w": 0.0})       # straight on for 2 s
    simu.sleep(2.0)
    simu.robot.motion.publish({"v": 1.0, "w": math.pi / 4})  # a quarter turn in 2 s
    simu.sleep(2.0)
    simu.robot.motion.publish({"v": 0.0, "w": 0.0})
    simu.sleep(0.5)
    p = simu.robot.pose.get()
    print("robot is at x=%.2f y=%.2f yaw=%.2f (sim time %.2f)"
          % (p["x"], p["y"], p["yaw"], simu.time()))

    q = simu.robot2.pose.get()
    goal = (q["x"] + 2.0, q["y"] + 1.0)
    print("robot2 goes from (%.2f, %.2f) to (%.2f, %.2f)" % (q["x"], q["y"], goal[0], goal[1]))
    action = simu.robot2.waypoint.goto(goal[0], goal[1], 0.0, 0.3, 1.0)
    while not action.done():
        simu.sleep(0.5)
        print("  robot2:", simu.robot2.waypoint.get_status().result())
    print("robot2 %s" % action.result().lower())  # "arrived"

    if args.quit:
        if args.pymorse:
            simu.rpc("simulation", "quit")
            simu.close(wait_publishers=False)  # pymorse's close() bug on Python >= 3.8
        else:
            simu.quit()
    elif args.pymorse:
        simu.close(wait_publishers=False)
    else:
        simu.close()


if __name__ == "__main__":
    main()
