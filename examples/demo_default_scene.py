#!/usr/bin/env python3
"""The main job: start morsim-server on its default scene and drive it.

The default scene is MORSE's classic test robot: `robot` (an ATRV) with a
`robot.pose` Pose sensor and a `robot.motion` MotionVW actuator. This client
speaks the plain MORSE socket protocol (standard library only): it drives
the robot forward, then in an arc, printing the pose answers, reads a few
lines of the pose stream, and asks the simulator to quit.

    python3 examples/demo_default_scene.py --server build/tools/morsim-server
"""
import argparse
import json
import re
import socket
import subprocess
import sys
import time


def start_server(path, extra):
    proc = subprocess.Popen([path, "--port", "0", *extra], stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 10
    for line in proc.stderr:
        sys.stderr.write(line)
        m = re.search(r"listening on port (\d+)", line)
        if m:
            return proc, int(m.group(1))
        if time.monotonic() > deadline:
            break
    proc.kill()
    sys.exit("morsim-server did not start")


class Client:
    def __init__(self, port):
        self.sock = socket.create_connection(("127.0.0.1", port), timeout=10)
        self.reader = self.sock.makefile("rb")
        self.next_id = 0

    def call(self, component, service, *args):
        rid = self.next_id
        self.next_id += 1
        line = f"{rid} {component} {service} {json.dumps(list(args))}\n"
        self.sock.sendall(line.encode())
        answer = self.reader.readline().decode().rstrip("\n")
        print(f">>> {line.rstrip()}\n<<< {answer}")
        parts = answer.split(" ", 2)
        if parts[1] != "SUCCESS":
            raise RuntimeError(answer)
        return json.loads(parts[2]) if len(parts) == 3 else None


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--server", default="morsim-server", help="path of morsim-server")
    ap.add_argument("--fast", action="store_true", help="run the server in fast mode")
    args = ap.parse_args()
    proc, port = start_server(args.server, ["--fast"] if args.fast else [])
    try:
        c = Client(port)
        c.call("simulation", "list_robots")
        c.call("robot.pose", "get_local_data")
        c.call("robot.motion", "set_speed", 1.0, 0.0)
        c.call("time", "sleep", 1.0)
        pose = c.call("robot.pose", "get_local_data")
        print(f"after 1 s at 1 m/s: x = {pose['x']:.3f} m")
        c.call("robot.motion", "set_speed", 1.0, 0.5)
        c.call("time", "sleep", 1.0)
        pose = c.call("robot.pose", "get_local_data")
        print(f"after an arc: x = {pose['x']:.3f} m, y = {pose['y']:.3f} m, yaw = {pose['yaw']:.3f} rad")
        c.call("robot.motion", "stop")
        stream_port = c.call("simulation", "get_stream_port", "robot.pose")
        with socket.create_connection(("127.0.0.1", stream_port), timeout=10) as s:
            lines = s.makefile("rb")
            for _ in range(3):
                print("stream:", lines.readline().decode().rstrip())
        c.call("simulation", "quit")
        proc.wait(timeout=10)
        print(f"morsim-server exited with status {proc.returncode}")
        return proc.returncode
    finally:
        if proc.poll() is None:
            proc.kill()


if __name__ == "__main__":
    sys.exit(main())
