"""Recording through the library (morsim_world_record, morsim_world_feed_*,
morsim_world_set_start_time) and `morsim run --record` (doc/recording.md)."""

import json
import os
import socket

import pytest

from mcap_testlib import ensure_mcap
from morsim_testlib import MorsimRun, free_port_block

ensure_mcap()
from mcap.reader import make_reader  # noqa: E402

from morsim import errors, replay  # noqa: E402
from morsim.world import World  # noqa: E402

FED = 1 << 63


def scene(base, extra=()):
    return {"morsim_scene": 1, "environment": {"tick_rate": 50},
            "robots": [{"name": "robot", "type": "ATRV", "services": False, "components": [
                {"name": "robot.pose", "type": "Pose", "services": True, "stream": {"port": base}},
                {"name": "robot.motion", "type": "MotionVW", "services": True,
                 "stream": {"port": base + 1}},
                {"name": "robot.wp", "type": "Waypoint", "services": True}, *extra]}]}


def read(path):
    with open(path, "rb") as f:
        r = make_reader(f)
        s = r.get_summary()
        msgs = [(ch.topic, m.sequence, m.log_time, m.data) for _s, ch, m in r.iter_messages(log_time_order=False)]
        meta = {m.name: dict(m.metadata) for m in r.iter_metadata()}
        att = {a.name: a.data for a in r.iter_attachments()}
    return s, msgs, meta, att


def test_a_hand_stepped_world_records_what_it_is_fed(tmp_path):
    path = str(tmp_path / "fed.mcap")
    sc = scene(free_port_block(2))
    w = World()
    try:
        w.set_log_level("warning")
        w.set_service_port(0)
        w.load_scene(sc)
        w.record(path, "lz4")
        w.set_start_time(1700000000.5)
        w.start()
        w.feed_stream("robot.motion", '{"v": 1.0, "w": 0.0}\n')
        w.feed_request(5, "a robot.pose get_local_data")
        w.feed_request(5, 'b robot.wp goto [3.0, 0.0, 0.0, 0.5, 1.0]')  # asynchronous
        w.step(25)
        w.feed_request(6, "c robot.wp get_status")
        w.step(25)
        with pytest.raises(errors.MorsimError):
            w.feed_stream("robot.pose", "{}")  # a sensor takes no input
    finally:
        w.close()
    s, msgs, meta, att = read(path)
    assert json.loads(att["scene.json"]) == sc
    assert meta["morsim"]["start_time"] == "1700000000.5"
    assert meta["morsim"]["tick_rate"] == "50"
    poses = [(tick, json.loads(d)) for t, tick, _l, d in msgs if t == "/robot.pose"]
    assert [tick for tick, _ in poses] == list(range(1, 51))
    # Timestamps from the start time given, one tick (1/50 s) apart.
    for tick, p in poses:
        assert p["timestamp"] == pytest.approx(1700000000.5 + tick / 50, abs=1e-6)
    assert poses[-1][1]["x"] > 0.5  # driven by the fed line
    assert [d for t, *_x, d in msgs if t == "/robot.motion"] == [b'{"v": 1.0, "w": 0.0}']
    reqs = [(tick, json.loads(d)) for t, tick, _l, d in msgs if t == "/morsim/service/request"]
    answers = [(tick, json.loads(d)) for t, tick, _l, d in msgs if t == "/morsim/service/answer"]
    assert [r["line"] for _t, r in reqs] == ["a robot.pose get_local_data",
                                             "b robot.wp goto [3.0, 0.0, 0.0, 0.5, 1.0]",
                                             "c robot.wp get_status"]
    assert {r["conn"] for _t, r in reqs} == {FED | 5, FED | 6}
    assert [t for t, _r in reqs] == [0, 0, 25]
    lines = [a["line"] for _t, a in answers]
    assert lines[0].startswith("a SUCCESS {")
    assert lines[1] == "c SUCCESS \"Transit\""
    assert len(lines) == 2  # goto has not arrived within 1 s
    # What it was fed re-simulates to the same bytes.
    rec = replay.Recording(path)
    status, diff = replay.resimulate(rec, out=open(os.devnull, "w"))
    assert status == 0 and diff is None


def test_record_errors(tmp_path):
    w = World()
    try:
        with pytest.raises(errors.MorsimError, match="compression"):
            w.record(str(tmp_path / "x.mcap"), "gzip")
        w.set_service_port(0)
        w.record(str(tmp_path / "no" / "such" / "dir" / "x.mcap"))
        with pytest.raises(errors.MorsimError, match="x.mcap"):
            w.start()
    finally:
        w.close()
    w = World()
    try:
        w.set_service_port(0)
        w.start()
        with pytest.raises(errors.MorsimError, match="before the world starts"):
            w.record(str(tmp_path / "late.mcap"))
        with pytest.raises(errors.MorsimError):
            w.set_start_time(1.0)
    finally:
        w.close()


def test_morsim_run_record(tmp_path):
    path = str(tmp_path / "run.mcap")
    base = free_port_block(2)
    scene_path = tmp_path / "scene.json"
    scene_path.write_text(json.dumps(scene(base)))
    run = MorsimRun(str(scene_path), ["--port", "0", "--record", path, "--record-compression", "none"])
    try:
        ports = run.started()
        svc = socket.create_connection(("127.0.0.1", ports["service"]), timeout=10)
        svc.sendall(b"q simulation quit\n")
        assert svc.recv(100).startswith(b"q SUCCESS")
        svc.close()
        assert run.wait(30) == 0
    finally:
        run.kill()
    s, msgs, meta, att = read(path)
    assert {c.topic for c in s.channels.values()} >= {"/robot.pose", "/robot.motion",
                                                      "/morsim/service/request"}
    assert "scene.json" in att
    assert [json.loads(d)["line"] for t, *_x, d in msgs if t == "/morsim/service/request"][-1] == \
        "q simulation quit"


def test_replay_without_mcap_says_what_is_missing(tmp_path, monkeypatch):
    import builtins
    real = builtins.__import__

    def no_mcap(name, *a, **k):
        if name == "mcap" or name.startswith("mcap."):
            raise ImportError("no mcap")
        return real(name, *a, **k)
    monkeypatch.setattr(builtins, "__import__", no_mcap)
    with pytest.raises(replay.ReplayError, match="pip install mcap"):
        replay.Recording(str(tmp_path / "any.mcap"))
