"""End to end: ``morsim run`` of the MORSE-style example scene, driven by
pymorse 1.4 (from PyPI) and by morsim.client on every Python available.
Needs libmorsim (MORSIM_LIBRARY); everything stays on 127.0.0.1 with ports
from a free block, and every wait is bounded."""

import json
import math
import os
import signal
import socket
import subprocess
import sys
import time

import pytest

from morsim_testlib import (BINDINGS, EXAMPLES, HERE, REQUIRED_VERSIONS, pymorse_python,
                      pyenv_pythons, server_path)

SCENE = os.path.join(EXAMPLES, "scene_atrv.py")


def scene_env(base):
    return {"MORSIM_STREAM_PORT_BASE": str(base), "MORSIM_SYNC_PORT": str(base + 10)}


def start_scene(morsim_run, ports, python=None, extra=(), scene=SCENE):
    p = morsim_run(scene, ["--port", str(ports)] + list(extra), env=scene_env(ports),
                   python=python)
    got = p.started(timeout=60)
    return p, got


def rpc(port, line, timeout=10.0):
    with socket.create_connection(("127.0.0.1", port), timeout=timeout) as s:
        s.sendall(line.encode() + b"\n")
        buf = b""
        while not buf.endswith(b"\n"):
            data = s.recv(65536)
            if not data:
                break
            buf += data
        return buf.decode()


def assert_clean_exit(p, timeout=30):
    rc = p.wait(timeout)
    out, err = p.output()
    assert rc == 0, (out, err[-20:])
    pid = [l for l in out if l.startswith("PID: ")]
    assert pid == ["PID: %d" % p.proc.pid], out
    order = [l for l in out if l in ("SCENE INITIALIZED", "EXITING SIMULATION")
             or l.startswith("PID: ")]
    assert order == [pid[0], "SCENE INITIALIZED", "EXITING SIMULATION"], out
    assert not any("[ERROR][MORSE]" in l for l in out + err), (out, err)
    return out, err


# ------------------------------------------------------------------ run

def test_run_prints_harness_lines_and_quits(morsim_run, ports):
    p, got = start_scene(morsim_run, ports)
    assert got["service"] == ports and got["sync"] == ports + 10
    answer = rpc(ports, "1 simulation get_all_stream_ports")
    assert answer.startswith("1 SUCCESS ")
    assert json.loads(answer.split(" ", 2)[2]) == {
        "robot.pose": ports + 1, "robot.motion": ports + 2,
        "robot2.pose": ports + 3, "robot2.waypoint": ports + 4}
    assert rpc(ports, "id1 simulation quit") == "id1 SUCCESS\n"
    assert_clean_exit(p)


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_signal_stops_cleanly(morsim_run, ports, sig):
    p, _ = start_scene(morsim_run, ports)
    p.proc.send_signal(sig)
    assert_clean_exit(p)


def test_options_fast_time_scale_log_level_seed(morsim_run, ports):
    p, _ = start_scene(morsim_run, ports, extra=["--fast", "--log-level", "warning",
                                                 "--seed", "3", "--bind", "127.0.0.1"])
    assert rpc(ports, "1 time mode") == '1 SUCCESS "Fixed Simulation Step"\n'
    assert rpc(ports, "2 simulation quit") == "2 SUCCESS\n"
    out, err = assert_clean_exit(p)
    assert not any("[INFO]" in l for l in err), err


def time_now(port):
    return json.loads(rpc(port, "1 time now").split(" ", 2)[2])


def sim_seconds_per_wall_second(port, wall):
    w0, t0 = time.monotonic(), time_now(port)
    time.sleep(wall)
    t1, w1 = time_now(port), time.monotonic()
    return (t1 - t0) / (w1 - w0)


def test_unthrottled_runs_faster_than_wall_time(morsim_run, ports):
    """--unthrottled: 2 s of simulated time pass in well under 2 s."""
    p, _ = start_scene(morsim_run, ports, extra=["--unthrottled"])
    assert rpc(ports, "1 time mode") == '1 SUCCESS "Fixed Simulation Step"\n'
    t0, w0 = time_now(ports), time.monotonic()
    while time_now(ports) < t0 + 2.0 and time.monotonic() - w0 < 5.0:
        time.sleep(0.02)
    assert time.monotonic() - w0 < 1.0, "2 s of simulated time took %.2f s" % (
        time.monotonic() - w0)
    rpc(ports, "2 simulation quit")
    assert_clean_exit(p)


def test_fast_is_paced_to_wall_time(morsim_run, ports):
    """--fast is MORSE's Fixed Simulation Step: paced, about 1x over 2 s."""
    p, _ = start_scene(morsim_run, ports, extra=["--fast"])
    rate = sim_seconds_per_wall_second(ports, 2.0)
    assert 0.5 < rate < 1.5, rate
    rpc(ports, "2 simulation quit")
    assert_clean_exit(p)


def test_world_time_strategy_names(libmorsim):
    from morsim.world import TIME_UNTHROTTLED, World

    with World() as w:
        w.set_service_port(0)
        w.start()
        w.set_time_strategy("unthrottled")
        assert w.request("1 time mode") == '1 SUCCESS "Fixed Simulation Step"\n'
        w.set_time_strategy("realtime")
        assert w.request("2 time mode") == '2 SUCCESS "Best Effort"\n'
        w.set_time_strategy(TIME_UNTHROTTLED)
        with pytest.raises(ValueError, match="unknown time strategy 'turbo'"):
            w.set_time_strategy("turbo")


def test_time_scale_option(morsim_run, ports):
    p, _ = start_scene(morsim_run, ports, extra=["--time-scale", "4"])
    t0 = json.loads(rpc(ports, "1 time now").split(" ", 2)[2])
    time.sleep(0.5)
    t1 = json.loads(rpc(ports, "2 time now").split(" ", 2)[2])
    assert 1.2 < t1 - t0 < 3.5, (t0, t1)  # about 2 s simulated in 0.5 s
    rpc(ports, "3 simulation quit")
    assert_clean_exit(p)


def test_json_scene_file_runs(morsim_run, ports, tmp_path):
    out = tmp_path / "scene.json"
    env = dict(os.environ, PYTHONPATH=BINDINGS, **scene_env(ports))
    r = subprocess.run([sys.executable, "-m", "morsim", "export", SCENE, "-o", str(out)],
                       env=env, capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    p = morsim_run(str(out), ["--port", str(ports)])
    p.started(timeout=60)
    assert rpc(ports, "1 simulation get_stream_port [\"robot.pose\"]") == "1 SUCCESS %d\n" % (
        ports + 1)
    rpc(ports, "2 simulation quit")
    assert_clean_exit(p)


def test_exported_scene_runs_in_morsim_server(ports, tmp_path, libmorsim):
    server = server_path()
    if not server:
        pytest.skip("morsim-server not found: set MORSIM_SERVER (ctest does)")
    out = tmp_path / "scene.json"
    env = dict(os.environ, PYTHONPATH=BINDINGS, **scene_env(ports))
    r = subprocess.run([sys.executable, "-m", "morsim", "export", SCENE, "-o", str(out)],
                       env=env, capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    proc = subprocess.Popen([server, "--scene", str(out), "--port", str(ports)],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        deadline = time.monotonic() + 30
        while True:
            try:
                answer = rpc(ports, "1 simulation list_robots", timeout=2)
                break
            except OSError:
                if time.monotonic() > deadline or proc.poll() is not None:
                    raise
                time.sleep(0.1)
        assert set(json.loads(answer.split(" ", 2)[2])) == {"robot", "robot2"}
        rpc(ports, "2 simulation quit")
        assert proc.wait(30) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(10)


# --------------------------------------------------------- fatal errors

def write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return str(p)


def assert_fatal(p, needle, timeout=60):
    rc = p.wait(timeout)
    out, err = p.output()
    assert rc != 0, out
    errors = [l for l in out if "[ERROR][MORSE]" in l]
    assert errors and needle in errors[0], (out, err[-20:])
    assert "SCENE INITIALIZED" not in out
    assert out[0] == "PID: %d" % p.proc.pid


def test_builder_exception_is_fatal(morsim_run, ports, tmp_path):
    s = write(tmp_path, "bad.py", "from morsim.builder import *\nrobot = ATRV()\n"
                                  "raise ValueError('broken scene')\n")
    assert_fatal(morsim_run(s, ["--port", str(ports)]), "broken scene")


def test_bad_name_is_fatal(morsim_run, ports, tmp_path):
    s = write(tmp_path, "dots.py", "from morsim.builder import *\nrobot = ATRV('my.robot')\n"
                                   "env = Environment('empty')\n")
    assert_fatal(morsim_run(s, ["--port", str(ports)]), "Dots are not allowed")


def test_unsupported_class_is_fatal_and_named(morsim_run, ports, tmp_path):
    s = write(tmp_path, "camera.py", "from morsim.builder import *\nrobot = ATRV()\n"
                                  "cam = VideoCamera()\nrobot.append(cam)\nenv = Environment('empty')\n")
    assert_fatal(morsim_run(s, ["--port", str(ports)]), "VideoCamera is not supported yet")


def test_missing_environment_is_fatal(morsim_run, ports, tmp_path):
    s = write(tmp_path, "noenv.py", "from morsim.builder import *\nrobot = ATRV()\n")
    assert_fatal(morsim_run(s, ["--port", str(ports)]), "created no Environment")


def test_busy_ports_are_fatal(morsim_run, ports, tmp_path):
    held = []
    try:
        for port in range(ports, ports + 11):
            s = socket.socket()
            s.bind(("127.0.0.1", port))
            s.listen(1)
            held.append(s)
        p = morsim_run(SCENE, ["--port", str(ports)], env=scene_env(ports + 100))
        assert_fatal(p, "PortError")
    finally:
        for s in held:
            s.close()


# ------------------------------------------------------------ lockstep

def test_lockstep_with_morsim_client(morsim_run, ports):
    from morsim.client import Morse

    p, got = start_scene(morsim_run, ports)
    with Morse("127.0.0.1", ports, sync_port=got["sync"]) as simu:
        first = simu.step(1)
        ticks = [first]
        for n in (1, 5, 60):
            ticks.append(simu.step(n))
        assert [b - a for a, b in zip(ticks, ticks[1:])] == [1, 5, 60]
        assert ticks[-1].time == pytest.approx(ticks[-1].tick / 60.0, abs=1e-9)
        t_a = simu.time()  # services answer between steps, and time stands still
        time.sleep(0.3)
        assert simu.time() == t_a
        assert simu.step(1) == ticks[-1] + 1
        assert simu.time() == pytest.approx(t_a + 1 / 60.0, abs=1e-6)
        simu.lockstep_release()
        simu.sleep(0.1)  # runs free again once the sync client is gone
        simu.quit()
    assert_clean_exit(p)


def test_lockstep_example_runs(morsim_run, ports):
    p, got = start_scene(morsim_run, ports)
    env = dict(os.environ, PYTHONPATH=BINDINGS)
    r = subprocess.run([sys.executable, os.path.join(EXAMPLES, "lockstep_loop.py"),
                        "--port", str(ports), "--sync-port", str(got["sync"]), "--steps", "120",
                        "--quit"], env=env, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "LOCKSTEP OK" in r.stdout
    assert_clean_exit(p)


def test_drive_client_example(morsim_run, ports):
    p, _ = start_scene(morsim_run, ports)
    env = dict(os.environ, PYTHONPATH=BINDINGS)
    r = subprocess.run([sys.executable, os.path.join(EXAMPLES, "drive_client.py"),
                        "--port", str(ports), "--quit"],
                       env=env, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "arrived" in r.stdout
    assert_clean_exit(p)


# ------------------------------------------------- the scenario per client

def run_scenario(python, client, port):
    env = dict(os.environ, PYTHONPATH=BINDINGS)
    env.pop("PYENV_VERSION", None)
    return subprocess.run([python, os.path.join(HERE, "scenario.py"), "--client", client,
                           "--port", str(port), "--physics"],
                          env=env, capture_output=True, text=True, timeout=180)


def _versions():
    found = pyenv_pythons()
    names = sorted(set(found) | set(REQUIRED_VERSIONS), key=lambda v: tuple(map(int, v.split("."))))
    return [(v, found.get(v)) for v in names]


VERSIONS = _versions()


@pytest.mark.parametrize("version,python", VERSIONS, ids=[v for v, _ in VERSIONS])
def test_scenario_morsim_client(morsim_run, ports, version, python):
    """morsim run and morsim.client, both on this Python version."""
    if python is None:
        pytest.skip("Python %s is not installed (pyenv versions)" % version)
    p, _ = start_scene(morsim_run, ports, python=python)
    r = run_scenario(python, "morsim", ports)
    assert r.returncode == 0 and "SCENARIO OK" in r.stdout, r.stdout + r.stderr
    assert_clean_exit(p)


@pytest.mark.parametrize("version", REQUIRED_VERSIONS)
def test_scenario_pymorse(morsim_run, ports, version):
    """pymorse 1.4 from PyPI (with the asyncore backports on >= 3.12)."""
    python = dict(pyenv_pythons()).get(version)
    if python is None:
        pytest.skip("Python %s is not installed (pyenv versions)" % version)
    pm = pymorse_python(python)
    p, _ = start_scene(morsim_run, ports)
    r = run_scenario(pm, "pymorse", ports)
    assert r.returncode == 0 and "SCENARIO OK" in r.stdout, r.stdout + r.stderr
    assert_clean_exit(p)


def test_morse_test_harness_style_script(morsim_run, ports, tmp_path):
    """The script shape MORSE's testing.py generates (reference §6.1): the
    four builder imports, setUpEnv as a method with a local ``env``, the
    appended set_time_strategy line, then ``MyEnv().setUpEnv()``."""
    script = tmp_path / "harness_scene.py"
    script.write_text(
        "from morsim.builder import *\n"
        "from morsim.builder.actuators import *\n"
        "from morsim.builder.sensors import *\n"
        "from morsim.builder.blenderobjects import *\n"
        "class MyEnv():\n"
        "    def setUpEnv(self):\n"
        "        robot = ATRV()\n"
        "        robot.translate(z=-0.10 + 0.10)\n"
        "        pose = Pose()\n"
        "        pose.add_stream('socket', port=%d)\n"
        "        robot.append(pose)\n"
        "        robot.add_default_interface('socket')\n"
        "        motion = MotionVW()\n"
        "        robot.append(motion)\n"
        "        env = Environment('empty', fastmode = True)\n"
        "        env.set_camera_rotation([math.pi / 3, 0, -math.pi / 4])\n"
        "        env.set_time_strategy(TimeStrategies.FixedSimulationStep)\n"
        "MyEnv().setUpEnv()\n" % (ports + 1))
    p = morsim_run(str(script), ["--port", str(ports)])
    p.started(timeout=60)
    details = json.loads(rpc(ports, "1 simulation details").split(" ", 2)[2])
    comps = details["robots"][0]["components"]
    assert details["robots"][0]["name"] == "robot"
    assert set(comps) == {"robot.pose", "robot.motion"}
    assert "services" in comps["robot.motion"] and "stream_interfaces" in comps["robot.motion"]
    assert rpc(ports, '2 simulation get_stream_port ["robot.pose"]') == "2 SUCCESS %d\n" % (
        ports + 1)
    assert rpc(ports, "3 time mode") == '3 SUCCESS "Fixed Simulation Step"\n'
    # the script's set_camera_rotation reached the CameraFP, at MORSE's default place
    m = json.loads(rpc(ports, "4 simulation get_camarafp_transform").split(" ", 2)[2])
    assert [row[3] for row in m] == [5.0, -5.0, 5.0, 1.0]
    assert m[2][:3] == pytest.approx([0.0, math.sin(math.pi / 3), math.cos(math.pi / 3)])
    assert m[0][0] == pytest.approx(math.cos(-math.pi / 4))
    assert rpc(ports, "id1 simulation quit") == "id1 SUCCESS\n"  # the harness's stopmorse()
    assert_clean_exit(p)
