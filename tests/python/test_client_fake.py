"""morsim.client against the fake MORSE server (no libmorsim needed), plus
the same scenario run by pymorse 1.4 to check that the fake (and so the
client's expectations) match the real MORSE client."""

import os
import subprocess
import threading
import time

import pytest

from morsim_testlib import BINDINGS, HERE, REQUIRED_VERSIONS, pymorse_python, pyenv_pythons
from fake_morse import FakeMorse
from morsim import client as mc


@pytest.fixture
def fake():
    f = FakeMorse().start()
    yield f
    f.stop()


@pytest.fixture
def simu(fake):
    m = mc.Morse("127.0.0.1", fake.port, sync_port=fake.sync_port)
    yield m
    m.close(timeout=1)


def client_threads():
    return [t for t in threading.enumerate() if t.name.startswith("morsim-client")]


def test_scene_objects_and_request_bytes(fake, simu):
    assert simu.robots == ["robot", "robot2"]
    assert isinstance(simu.robot, dict) and set(simu.robot) == {"pose", "motion"}
    assert simu.robot.pose.fqn == "robot.pose"
    assert callable(simu.robot.motion.publish) and not hasattr(simu.robot.motion, "get")
    assert callable(simu.robot.pose.get) and not hasattr(simu.robot.pose, "publish")
    assert callable(simu.robot2.waypoint.goto)
    # the same bytes pymorse sends (reference §7.2)
    assert fake.requests[:3] == ['0 simulation details []',
                                 '1 simulation get_stream_port ["robot.motion"]',
                                 '2 simulation get_stream_port ["robot.pose"]']


def test_stream_get_last_subscribe(simu):
    assert simu.robot.pose.last() is None or "x" in simu.robot.pose.last()
    rec = simu.robot.pose.get(timeout=5)
    assert rec["z"] == pytest.approx(0.1)  # lines were split across TCP segments
    got = []
    ev = threading.Event()

    def cb(r):
        got.append(r)
        if len(got) >= 3:
            ev.set()

    simu.robot.pose.subscribe(cb)
    assert ev.wait(5)
    simu.robot.pose.unsubscribe(cb)
    newest = simu.robot.pose.last(3)
    assert len(newest) == 3 and newest[0]["timestamp"] < newest[-1]["timestamp"]


def test_publish_reaches_the_actuator(fake, simu):
    simu.robot.motion.publish({"v": 0.5, "w": 0.1})
    deadline = time.monotonic() + 5
    while not fake.stream_input["robot.motion"] and time.monotonic() < deadline:
        time.sleep(0.01)
    assert fake.stream_input["robot.motion"] == [{"v": 0.5, "w": 0.1}]


def test_service_results_and_errors(simu):
    assert simu.robot2.waypoint.get_status() == "Arrived"  # comparison waits for the result
    assert repr(simu.robot2.waypoint.get_status()) == "'Arrived'"
    assert simu.robot.motion.set_speed(1.0, 0.0).result(timeout=5) is None  # bare SUCCESS
    with pytest.raises(mc.MorseServiceFailed, match="has not been registered"):
        simu.rpc("robot.motion", "nosuch")
    with pytest.raises(TypeError, match="wrong # of parameters"):
        simu.robot2.waypoint.goto(1.0).result(timeout=5)
    with pytest.raises(mc.MorseServiceFailed, match="Stream unavailable"):
        simu.get_stream_port("robot.nope")
    assert issubclass(mc.MorseServicePreempted, mc.MorseServiceError)


def test_cancel_gives_preempted_and_new_goto_preempts_old(fake, simu):
    f1 = simu.robot2.waypoint.goto(100.0, 0.0, 0.0)
    f2 = simu.robot2.waypoint.goto(100.0, 5.0, 0.0)
    with pytest.raises(mc.MorseServicePreempted):
        f1.result(timeout=5)
    assert f2.cancel() is True
    with pytest.raises(mc.MorseServicePreempted):
        f2.result(timeout=5)
    assert f2.cancel() is False  # already done
    assert "%s cancel" % f2.rqst_id in fake.requests


def test_done_callbacks_run_off_the_socket_thread(simu):
    ev = threading.Event()
    seen = {}

    def done(fut):
        seen["thread"] = threading.current_thread().name
        # a callback may itself call a service without deadlocking
        seen["status"] = simu.robot2.waypoint.get_status().result(timeout=5)
        ev.set()

    simu.robot2.waypoint.get_status().add_done_callback(done)
    assert ev.wait(5)
    assert seen == {"thread": "morsim-client-callbacks", "status": "Arrived"}


def test_sleep_time_and_timeout(simu):
    t0 = simu.time()
    simu.sleep(0.2)
    assert simu.time() - t0 >= 0.2
    with pytest.raises(mc.MorseTimeoutError):
        simu.rpc_t(0.05, "time", "sleep", 5.0)


def test_lockstep_step(fake, simu):
    first = simu.step(1)
    assert simu.sync_tick == first
    t5 = simu.step(5)
    assert int(t5) == int(first) + 5
    assert t5.tick == int(first) + 5
    assert t5.time == pytest.approx(t5.tick / 60.0)
    time.sleep(0.2)  # the simulation does not advance between steps
    assert simu.step(1) == t5 + 1
    with pytest.raises(ValueError):
        simu.step(0)
    simu.lockstep_release()
    deadline = time.monotonic() + 5
    while fake.tick < t5 + 10 and time.monotonic() < deadline:
        time.sleep(0.02)
    assert fake.tick >= t5 + 10  # runs free again


def test_lockstep_handshake_timeout_is_a_clear_error():
    import socket

    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(1)  # accepts, never answers: a MORSE sync port
    fake = FakeMorse().start()
    try:
        m = mc.Morse("127.0.0.1", fake.port, sync_port=srv.getsockname()[1])
        with pytest.raises(mc.MorseLockstepError, match="did not answer"):
            m.step(1, handshake_timeout=0.3)
        m.close(timeout=1)
    finally:
        fake.stop()
        srv.close()


def test_close_is_clean_and_does_not_hang_on_pending_requests(fake):
    before = len(client_threads())
    m = mc.Morse("127.0.0.1", fake.port)
    m.robot.pose.get(timeout=5)
    pending = m.robot2.waypoint.goto(1000.0, 0.0, 0.0)
    t = time.monotonic()
    m.close(timeout=0.3)
    assert time.monotonic() - t < 3
    with pytest.raises(mc.MorseServiceError):
        pending.result(timeout=1)
    deadline = time.monotonic() + 3
    while len(client_threads()) > before and time.monotonic() < deadline:
        time.sleep(0.02)
    assert len(client_threads()) == before
    m.close()  # idempotent


def test_context_manager_cancels_on_exception(fake):
    with pytest.raises(RuntimeError):
        with mc.Morse("127.0.0.1", fake.port) as m:
            f = m.robot2.waypoint.goto(1000.0, 0.0, 0.0)
            raise RuntimeError("boom")
    with pytest.raises(mc.MorseServiceError):
        f.result(timeout=1)


def test_quit_closes(fake):
    m = mc.Morse("127.0.0.1", fake.port)
    m.quit()
    assert not m.is_up()
    # the fake answers first and stops afterwards, on its own thread
    assert fake.stopped.wait(timeout=10)


def test_connection_refused_is_immediate():
    import socket

    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    with pytest.raises(OSError):
        mc.Morse("127.0.0.1", port, connect_timeout=2)


def test_normalize_and_loop_robot_lists(monkeypatch, fake):
    details = fake.details()
    for name in ("m", "m_001", "m_002", "m_1", "my-bot.x"):
        details["robots"].append({"name": name, "type": "ATRV", "components": {}})
    monkeypatch.setattr(fake, "details", lambda: details)
    with mc.Morse("127.0.0.1", fake.port) as m:
        assert "my_bot_x" in m.robots and m.my_bot_x.name == "my-bot.x"
        assert [r.name for r in m.ms] == ["m", "m_001", "m_002"]  # not m_1
        assert m.m_1.name == "m_1"


# ------------------------------------------------ the scenario, per version

def _run_scenario(python, client, port, timeout=120):
    env = dict(os.environ, PYTHONPATH=BINDINGS)
    env.pop("PYENV_VERSION", None)
    cmd = [python, os.path.join(HERE, "scenario.py"), "--client", client, "--port", str(port)]
    return subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=timeout)


def _versions():
    found = pyenv_pythons()
    names = sorted(set(found) | set(REQUIRED_VERSIONS), key=lambda v: tuple(map(int, v.split("."))))
    return [(v, found.get(v)) for v in names]


@pytest.mark.parametrize("version,python", _versions(), ids=[v for v, _ in _versions()])
def test_fake_scenario_with_morsim_client(version, python):
    if python is None:
        pytest.skip("Python %s is not installed (pyenv versions)" % version)
    f = FakeMorse().start()
    try:
        r = _run_scenario(python, "morsim", f.port)
    finally:
        f.stop()
    assert r.returncode == 0 and "SCENARIO OK" in r.stdout, r.stdout + r.stderr


def test_fake_scenario_with_pymorse():
    python = pymorse_python()
    f = FakeMorse().start()
    try:
        r = _run_scenario(python, "pymorse", f.port)
    finally:
        f.stop()
    assert r.returncode == 0 and "SCENARIO OK" in r.stdout, r.stdout + r.stderr


def test_stream_opens_on_attribute_access_like_pymorse(simu):
    pose = simu.robot.pose  # pymorse connects here
    assert pose.stream.is_up()
    time.sleep(0.3)
    assert pose.last() is not None  # records arrived without calling get()
    assert not simu.robot2["waypoint"].stream.is_up()  # item access does not connect
