"""The live view against the client library Lichtblick's Foxglove
WebSocket player is built on (@foxglove/ws-protocol's FoxgloveClient, over
`ws`): what the app does when a user opens ws://127.0.0.1:8765. The script
(tests/tools/foxglove_ws_client.mjs) lists channels and services, subscribes
to a Pose and to /tf, calls simulation/list_robots and publishes MotionVW
commands; the robot must move. Skips without Node.js or the packages."""

import pytest

import foxglove_js
from test_view import view_built, view_port, view_scene  # noqa: F401 (view_built: autouse)


@pytest.fixture(scope="module")
def node_path():
    return foxglove_js.node_modules()


def test_lichtblick_client_lists_subscribes_calls_and_drives(start_server, node_path):
    srv = start_server(view_scene(), args=["--view=0"])
    got = foxglove_js.run("foxglove_ws_client.mjs", "ws://127.0.0.1:%d" % view_port(srv),
                          "robot.pose", "robot.motion")
    assert not got["errors"], got["errors"]
    assert got["serverInfo"]["op"] == "serverInfo"
    assert {"clientPublish", "services"} <= set(got["serverInfo"]["capabilities"])
    assert {"robot.pose", "robot.motion", "robot.sick", "/tf", "/scene", "/log"} <= set(got["channels"])
    assert {"simulation/list_robots", "robot.motion/set_speed"} <= set(got["services"])
    assert got["listRobots"] == {"status": "SUCCESS", "result": ["robot"]}
    assert got["tf"] > 0 and {"robot", "robot.pose"} <= set(got["tfFrames"])
    # 1 s of v = 1 m/s published through the client channel: the Pose it
    # subscribed to shows the robot moving (more than 0.5 m with start-up slack)
    assert got["poses"] > 10
    assert got["lastX"] - got["firstX"] > 0.5, got
    assert not [s for s in got["statuses"] if s.get("level", 0) >= 2], got["statuses"]
    assert srv.proc.poll() is None
