"""MORSE builder scripts with the ground robots (issue 11): a script written
as MORSE's are (``from morsim.builder import *``; ``robot = Pioneer3DX()``;
...) exports the scene MORSE's builder would describe, and the library runs
it. Needs libmorsim (MORSIM_LIBRARY, or the newest build-*)."""

import json
import os
import subprocess
import sys

import pytest

from morsim_testlib import BINDINGS, library_path

SCRIPT = """
from morsim.builder import *

robot = Pioneer3DX()
robot.translate(x=1.0)
pose = Pose()
robot.append(pose)
motion = MotionVWDiff()
robot.append(motion)
motion.add_service('socket')

segway = SegwayRMP400()
segway.translate(y=3.0)
segway_pose = Pose()
segway.append(segway_pose)

heavy = ATRV()
heavy.translate(y=-3.0)
heavy.set_friction(5)
heavy.set_mass(40)

for i, cls in enumerate([B21, Morsy, Jido, PatrolBot]):
    r = cls('r%d' % i)
    r.translate(x=-3.0 - 2.0 * i)

fake = FakeRobot()
fake.translate(x=5, y=5, z=2)
mocap = Pose()
fake.append(mocap)

assert isinstance(robot, WheeledRobot) and isinstance(robot, GroundRobot)
assert isinstance(PatrolBot, type) and issubclass(PatrolBot, WheeledRobot)
assert issubclass(Morsy, GroundRobot) and not issubclass(Morsy, WheeledRobot)
assert not issubclass(FakeRobot, GroundRobot)

env = Environment('empty', fastmode=True)
"""


@pytest.fixture
def lib():
    path = library_path()
    if not path:
        pytest.skip("libmorsim not built")
    return path


def export(tmp_path, lib):
    script = tmp_path / "robots.py"
    script.write_text(SCRIPT)
    out = tmp_path / "scene.json"
    env = dict(os.environ, PYTHONPATH=BINDINGS, MORSIM_LIBRARY=lib)
    r = subprocess.run([sys.executable, "-m", "morsim", "export", str(script), "-o", str(out)],
                       env=env, capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, (r.stdout, r.stderr)
    return json.loads(out.read_text())


def robots(scene):
    return {r["name"]: r for r in scene["robots"]}


def test_a_morse_script_with_the_ground_robots_exports(tmp_path, lib):
    scene = robots(export(tmp_path, lib))
    assert {n: r["type"] for n, r in scene.items()} == {
        "robot": "Pioneer3DX", "segway": "SegwayRMP400", "heavy": "ATRV", "r0": "B21",
        "r1": "Morsy", "r2": "Jido", "r3": "PatrolBot", "fake": "FakeRobot"}
    assert [c["name"] for c in scene["robot"]["components"]] == ["robot.pose", "robot.motion"]
    assert scene["heavy"]["properties"]["friction"] == 5.0
    assert scene["heavy"]["properties"]["mass"] == 40.0


def test_the_library_runs_it(tmp_path, lib, monkeypatch):
    monkeypatch.setenv("MORSIM_LIBRARY", lib)
    from morsim.world import World

    scene = export(tmp_path, lib)
    with World() as w:
        w.set_service_port(0)
        w.set_log_level(0)
        w.load_scene(scene)
        w.start()
        w.step(60)
        p = w.get_pose("robot")  # where the script put it, at its rest height
        assert abs(p.z - 0.10) < 0.005 and abs(p.x - 1.0) < 0.01, (p.x, p.z)
        assert w.request("1 robot.motion set_speed [0.5, 0.0]").startswith("1 SUCCESS")
        w.step(120)
        p = w.get_pose("robot")
        assert abs(p.x - 2.0) < 0.05, p.x
        assert abs(w.get_pose("segway").z - 0.20) < 0.005
        f = w.get_pose("fake")  # no body: exactly its builder pose
        assert (f.x, f.y, f.z) == (5.0, 5.0, 2.0)
