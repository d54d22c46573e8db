"""Modifiers over real sockets (issue 10): a Pose with MORSE's Noise
modifier (the scene file's `modifiers` key), and morsim-server's --seed.

The same scene and seed give byte-identical stream lines, tick for tick;
another seed gives other lines. Ticks are released one at a time through
the lockstep extension of the time-sync port, and lines are compared by
their timestamp (relative time: ticks / rate), since the world runs freely
for a few ticks before the lockstep client holds it.
"""

import json
import os
import statistics
import subprocess

from conftest import component, free_ports, scene

RATE = 10
STEPS = 40
NOISE = [{"name": "Noise", "properties": {"pos_std": 0.1, "rot_std": 0.05}}]


def noisy_scene(port, modifiers=NOISE):
    return scene([component("robot.pose", "Pose", port, modifiers=modifiers)])


def pose_lines(start_server, seed, modifiers=NOISE):
    """{timestamp: stream line (bytes)} over STEPS lockstep ticks."""
    (port,) = free_ports(1)
    srv = start_server(noisy_scene(port, modifiers), sync=True,
                       args=["--seed", str(seed), "--relative-time", "--tick-rate", str(RATE)])
    stream = srv.stream("robot.pose")
    sync = srv.lockstep()
    data = stream.read_for(0.3)  # whatever the free-running ticks sent
    for _ in range(STEPS):
        sync.step()
        data += stream.readline_bytes()
    data += stream.read_for(0.3)
    lines = {}
    for line in data.splitlines(keepends=True):
        lines[json.loads(line)["timestamp"]] = line
    return lines


def common(a, b):
    ts = sorted(set(a) & set(b))
    assert len(ts) >= STEPS // 2, f"only {len(ts)} ticks in common: {sorted(a)} / {sorted(b)}"
    return ts


def test_same_seed_gives_byte_identical_noisy_streams(start_server):
    a = pose_lines(start_server, 1234)
    b = pose_lines(start_server, 1234)
    ts = common(a, b)
    for t in ts:
        assert a[t] == b[t], f"tick at {t}: {a[t]!r} != {b[t]!r}"
    # the noise is there: a robot at rest, yet x moves by about pos_std
    xs = [json.loads(a[t])["x"] for t in ts]
    yaws = [json.loads(a[t])["yaw"] for t in ts]
    assert 0.05 < statistics.pstdev(xs) < 0.2, xs
    assert 0.02 < statistics.pstdev(yaws) < 0.1, yaws


def test_another_seed_gives_other_noise(start_server):
    a = pose_lines(start_server, 1234)
    c = pose_lines(start_server, 4321)
    ts = common(a, c)
    # every line differs, and by noise-sized amounts, not by physics' round-off
    far = 0
    for t in ts:
        assert a[t] != c[t]
        far += abs(json.loads(a[t])["x"] - json.loads(c[t])["x"]) > 1e-3
    assert far >= len(ts) * 0.9, f"only {far} of {len(ts)} ticks differ by more than 1 mm"


def test_without_the_modifier_the_pose_is_clean(start_server):
    lines = pose_lines(start_server, 1234, modifiers=[])
    xs = [json.loads(v)["x"] for v in lines.values()]
    assert statistics.pstdev(xs) < 1e-3, xs


def test_an_unknown_modifier_in_the_scene_is_an_error_naming_it(server_binary, tmp_path):
    (port,) = free_ports(1)
    path = os.path.join(tmp_path, "bad.json")
    with open(path, "w") as f:
        json.dump(noisy_scene(port, [{"name": "Nois"}]), f)
    proc = subprocess.run([server_binary, "--scene", path, "--port", str(free_ports(1)[0])],
                          stdin=subprocess.DEVNULL, capture_output=True, timeout=30)
    assert proc.returncode == 1
    err = proc.stderr.decode()
    assert "robot.pose" in err and "unknown modifier 'Nois'" in err, err


def test_a_bad_seed_is_refused(server_binary):
    for bad in ["-1", "x", "", "18446744073709551616"]:
        proc = subprocess.run([server_binary, "--seed", bad], stdin=subprocess.DEVNULL,
                              capture_output=True, timeout=30)
        assert proc.returncode == 1 and b"--seed" in proc.stderr, (bad, proc.stderr)
