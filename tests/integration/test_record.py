"""Recording to MCAP, replay and re-simulation (issue 14; doc/recording.md).

One module-wide recording: 5 s of the default-like scene (robot.pose out,
robot.motion in, services) with the robot driven over its stream, the
requests pymorse makes at connection, a few get_local_data, then `simulation
quit`. It is read back with the `mcap` package from PyPI, replayed to plain
sockets and to pymorse 1.4, re-simulated (byte-identical) and re-simulated
after a deliberate change (the first difference reported). A server killed
with SIGKILL and a file cut in the middle of a chunk are still readable up to
their last complete chunk.
"""

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import textwrap
import time

import pytest

from conftest import HOST, Client, default_scene, free_ports

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PYTHONPATH = os.path.join(REPO, "bindings", "python")
sys.path.insert(0, PYTHONPATH)
sys.path.insert(0, os.path.join(REPO, "tests", "python"))

from mcap_testlib import ensure_mcap  # noqa: E402
from morsim_testlib import sanitizer_preload  # noqa: E402

MCAP_PATH = ensure_mcap()
from mcap.reader import make_reader  # noqa: E402

RATE = 60
COMMANDS = [{"v": 1.0, "w": 0.0}, {"v": 1.0, "w": 0.5}, {"v": 0.5, "w": -0.3}, {"v": 0.0, "w": 0.0}]


def _env():
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (PYTHONPATH, MCAP_PATH, env.get("PYTHONPATH", "")) if p)
    runtimes = sanitizer_preload(env.get("MORSIM_LIBRARY"))
    if runtimes:
        env["LD_PRELOAD"] = ":".join(runtimes)
        env["ASAN_OPTIONS"] = "detect_leaks=0:abort_on_error=1"  # the interpreter's, not ours
    return env


def morsim_cli(*args, timeout=120):
    return subprocess.run([sys.executable, "-m", "morsim", *args], capture_output=True,
                          text=True, timeout=timeout, env=_env())


@pytest.fixture(scope="module")
def recording(start_module_server, tmp_path_factory):
    d = tmp_path_factory.mktemp("rec")
    path = str(d / "run.mcap")
    pose_port, motion_port = free_ports(2)
    scene = default_scene(pose_port, motion_port)
    scene["environment"] = {"tick_rate": RATE}
    srv = start_module_server(scene, args=["--record", path, "--seed", "7"], name="recorder")
    svc = srv.client()
    # What pymorse asks at connection (so that the replay can answer it).
    details = svc.call_ok("0", "simulation", "details")
    svc.call_ok("1", "simulation", "get_stream_port", ["robot.motion"])
    svc.call_ok("2", "simulation", "get_stream_port", ["robot.pose"])
    motion = srv.client(motion_port)
    pose = srv.client(pose_port)
    sent = []
    t0 = time.monotonic()
    for i, cmd in enumerate(COMMANDS):
        line = json.dumps(cmd)
        motion.send(line + "\n")
        sent.append(line)
        svc.call_ok("p%d" % i, "robot.pose", "get_local_data")
        while time.monotonic() < t0 + 1.25 * (i + 1):
            pose.read_for(0.1)
    ans, rc = srv.quit()
    assert rc == 0, srv.log()
    return {"path": path, "scene": scene, "sent": sent, "details": details,
            "pose_port": pose_port, "motion_port": motion_port, "server_log": srv.log()}


def read_all(path):
    with open(path, "rb") as f:
        r = make_reader(f)
        summary = r.get_summary()
        msgs = [(ch.topic, m.sequence, m.log_time, m.data) for _s, ch, m in r.iter_messages(log_time_order=False)]
        attachments = {a.name: a.data for a in r.iter_attachments()}
        metadata = {m.name: dict(m.metadata) for m in r.iter_metadata()}
    return summary, msgs, attachments, metadata


def test_channels_schemas_and_counts(recording):
    summary, msgs, attachments, metadata = read_all(recording["path"])
    topics = {c.topic: c for c in summary.channels.values()}
    assert set(topics) == {"/robot.pose", "/robot.motion", "/morsim/service/request",
                           "/morsim/service/answer", "/morsim/log"}
    for c in topics.values():
        assert c.message_encoding == "json"
        s = summary.schemas[c.schema_id]
        assert s.encoding == "jsonschema"
        json.loads(s.data)
    pose_schema = json.loads(summary.schemas[topics["/robot.pose"].schema_id].data)
    assert summary.schemas[topics["/robot.pose"].schema_id].name == "morsim.Pose"
    assert list(pose_schema["properties"]) == ["timestamp", "x", "y", "z", "yaw", "pitch", "roll"]
    assert pose_schema["properties"]["x"]["type"] == "number"
    assert summary.schemas[topics["/morsim/log"].schema_id].name == "foxglove.Log"
    assert topics["/robot.pose"].metadata == {"component": "robot.pose", "type": "Pose",
                                              "direction": "out",
                                              "port": str(recording["pose_port"])}
    assert topics["/robot.motion"].metadata["direction"] == "in"

    counts = {t: 0 for t in topics}
    for t, *_ in msgs:
        counts[t] += 1
    stats = summary.statistics.channel_message_counts
    assert {topics[t].id: n for t, n in counts.items() if n} == {k: v for k, v in stats.items() if v}
    # Every command line, once; the requests (3 + 4 + quit) and as many answers.
    motion = [d.decode() for t, _s, _l, d in msgs if t == "/robot.motion"]
    assert motion == recording["sent"]
    reqs = [json.loads(d)["line"] for t, _s, _l, d in msgs if t == "/morsim/service/request"]
    assert reqs[:3] == ['0 simulation details', '1 simulation get_stream_port ["robot.motion"]',
                        '2 simulation get_stream_port ["robot.pose"]']
    assert reqs[-1] == "quit_1 simulation quit"
    assert len(reqs) == 8 and counts["/morsim/service/answer"] == 8
    # About 5 s of 60 Hz pose lines, one per tick, ticks 1, 2, 3 ...
    ticks = [s for t, s, _l, _d in msgs if t == "/robot.pose"]
    assert ticks == list(range(1, len(ticks) + 1))
    assert len(ticks) >= 4.5 * RATE
    # Log time is simulated time: the tick over the rate, non-decreasing in the file.
    times = [l for _t, _s, l, _d in msgs]
    assert times == sorted(times)
    for t, s, l, _d in msgs:
        assert l == round(s * 1e9 / RATE), (t, s, l)
    logs = [json.loads(d) for t, _s, _l, d in msgs if t == "/morsim/log"]
    assert any("recording to" in x["message"] and x["level"] == 2 for x in logs)
    # The scene and the seed.
    assert json.loads(attachments["scene.json"]) == recording["scene"]
    assert metadata["morsim"]["seed"] == "7"
    assert metadata["morsim"]["tick_rate"] == "60"
    assert float(metadata["morsim"]["start_time"]) > 1.6e9
    # A stream line is the line that went out: the answers' records have its fields.
    first = json.loads(next(d for t, _s, _l, d in msgs if t == "/robot.pose"))
    assert set(first) == set(pose_schema["properties"])


def test_resimulate_is_byte_identical(recording):
    r = morsim_cli("replay", "--resimulate", recording["path"])
    assert r.returncode == 0, r.stdout + r.stderr
    assert "byte-identical" in r.stdout
    assert "\r" not in r.stdout  # no progress line when stdout is not a terminal


def _rewrite(src, dst, change):
    """Copies an MCAP file message by message through `change(topic, data)`."""
    from mcap.writer import Writer
    with open(src, "rb") as f, open(dst, "wb") as out:
        r = make_reader(f)
        summary = r.get_summary()
        w = Writer(out)
        w.start()
        schema_ids = {sid: w.register_schema(s.name, s.encoding, s.data)
                      for sid, s in summary.schemas.items()}
        chan_ids = {cid: w.register_channel(c.topic, c.message_encoding,
                                            schema_ids.get(c.schema_id, 0), c.metadata)
                    for cid, c in summary.channels.items()}
        for a in r.iter_attachments():
            w.add_attachment(a.create_time, a.log_time, a.name, a.media_type, a.data)
        for m in r.iter_metadata():
            w.add_metadata(m.name, dict(m.metadata))
        for _s, ch, m in r.iter_messages(log_time_order=False):
            w.add_message(chan_ids[ch.id], m.log_time, change(ch.topic, m.data), m.publish_time,
                          m.sequence)
        w.finish()


def test_resimulate_reports_the_first_difference(recording, tmp_path):
    altered = str(tmp_path / "altered.mcap")
    done = []

    def change(topic, data):
        if topic == "/robot.motion" and not done and b'"w": 0.5' in data:
            done.append(1)
            return data.replace(b'"w": 0.5', b'"w": 0.25')
        return data
    _rewrite(recording["path"], altered, change)
    assert done
    # The copy itself re-simulates identically but for that line.
    r = morsim_cli("replay", "--resimulate", altered)
    assert r.returncode == 1, r.stdout + r.stderr
    m = re.search(r"first difference on (\S+), message (\d+), tick (\d+):\n  recorded: +(.*)\n"
                  r"  resimulated: +(.*)", r.stdout)
    assert m, r.stdout
    assert m.group(1) == "/robot.pose"
    _s, msgs, _a, _m = read_all(recording["path"])
    tick_of_change = next(s for t, s, _l, d in msgs if t == "/robot.motion" and b'"w": 0.5' in d)
    assert int(m.group(3)) > tick_of_change
    assert m.group(4) != m.group(5)


class Replay:
    def __init__(self, path, *args):
        self.proc = subprocess.Popen([sys.executable, "-m", "morsim", "replay", path, *args],
                                     stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                     env=_env())
        self.lines = []
        deadline = time.monotonic() + 30
        while True:
            line = self.proc.stdout.readline()
            assert line, "replay exited early:\n" + "".join(self.lines)
            self.lines.append(line)
            if "serving" in line:
                break
            assert time.monotonic() < deadline
        text = "".join(self.lines)
        self.service_port = int(re.search(r"service port (\d+)", text).group(1))

    def finish(self, timeout=30):
        try:
            out, _ = self.proc.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            out, _ = self.proc.communicate()
            raise AssertionError("replay did not finish:\n" + "".join(self.lines) + out)
        return self.proc.returncode, "".join(self.lines) + out


def _is_subsequence(got, recorded):
    it = iter(recorded)
    return all(any(x == y for y in it) for x in got)


def test_replay_to_plain_sockets(recording):
    _s, msgs, _a, _m = read_all(recording["path"])
    recorded = [d.decode() for t, _s2, _l, d in msgs if t == "/robot.pose"]
    rep = Replay(recording["path"], "--port", "0", "--wait", "--speed", "4", "--linger", "0.5")
    try:
        pose = Client(recording["pose_port"])
        svc = Client(rep.service_port)
        # A recorded request (another id): the recorded answer, with the asker's id.
        ans = svc.call("mine", "robot.pose", "get_local_data")
        assert ans.startswith("mine SUCCESS {")
        answers = [json.loads(d)["line"] for t, _s2, _l, d in msgs if t == "/morsim/service/answer"]
        assert ans[len("mine"):] == answers[3][len("p0"):]
        assert svc.call("x", "robot.pose", "no_such_service").startswith("x FAILED")
        got = []
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline:
            line = pose.readline(timeout=5)
            if line is None:
                break
            got.append(line)
            if len(got) >= 100:
                break
        assert len(got) >= 100
        assert _is_subsequence(got, recorded)
        pose.close()
        svc.close()
    finally:
        rc, out = rep.finish()
    assert rc == 0, out
    assert "stream robot.pose (out) on port %d" % recording["pose_port"] in out


PYMORSE_CLIENT = textwrap.dedent("""
    import json, sys, time
    import pymorse
    port = int(sys.argv[1])
    out = []
    m = pymorse.Morse(port=port)
    for _ in range(20):
        out.append(m.robot.pose.get(timeout=10))
        time.sleep(0.02)
    out.append(m.robot.pose.get_local_data().result(timeout=10))
    m.close(wait_publishers=False)  # as tests/python/scenario.py closes pymorse 1.4
    print(json.dumps(out))
    """)


def test_replay_to_pymorse(recording, tmp_path):
    from morsim_testlib import pymorse_python
    python = pymorse_python()
    _s, msgs, _a, _m = read_all(recording["path"])
    recorded = [json.loads(d) for t, _s2, _l, d in msgs if t == "/robot.pose"]
    script = tmp_path / "client.py"
    script.write_text(PYMORSE_CLIENT)
    rep = Replay(recording["path"], "--port", "0", "--speed", "1", "--linger", "0.5")
    try:
        r = subprocess.run([python, "-W", "ignore", str(script), str(rep.service_port)],
                           capture_output=True, text=True, timeout=60)
        assert r.returncode == 0, r.stdout + r.stderr
        got = json.loads(r.stdout.strip().splitlines()[-1])
    finally:
        rep.proc.send_signal(signal.SIGINT)
        rep.finish()
    streamed, answered = got[:-1], got[-1]
    assert len(streamed) == 20
    assert all(g in recorded for g in streamed)
    # get_local_data's recorded answer (its first recording, p0's).
    first_answer = next(json.loads(d)["line"] for t, _s2, _l, d in msgs
                        if t == "/morsim/service/answer" and json.loads(d)["line"].startswith("p0 "))
    assert answered == json.loads(first_answer.split(" ", 2)[2])


def test_killed_server_leaves_a_readable_file(start_server, tmp_path):
    path = str(tmp_path / "killed.mcap")
    srv = start_server(args=["--record", path])
    motion = srv.stream("robot.motion")
    motion.send('{"v": 1.0, "w": 0.0}\n')
    time.sleep(2.0)
    srv.expect_exit = True
    srv.proc.send_signal(signal.SIGKILL)
    srv.proc.wait(5)
    srv.proc = None  # killed on purpose: nothing for the teardown to check
    from morsim.replay import Recording
    rec = Recording(path)
    assert not rec.complete  # no footer: the process died
    pose = rec.by_topic["/robot.pose"].id
    ticks = [tick for cid, tick, _t, _d in rec.messages if cid == pose]
    # Chunks are written at least every 0.5 s: more than 1 s of the 2 s is there.
    assert ticks and ticks == list(range(1, len(ticks) + 1))
    assert ticks[-1] >= RATE
    assert rec.scenes()


def test_file_cut_in_a_chunk_is_read_up_to_it(recording, tmp_path):
    from morsim.replay import Recording
    full = Recording(recording["path"])
    with open(recording["path"], "rb") as f:
        summary = make_reader(f).get_summary()
    chunks = sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset)
    assert len(chunks) >= 3  # flushed as the run went
    mid = chunks[len(chunks) // 2]
    cut = str(tmp_path / "cut.mcap")
    shutil.copyfile(recording["path"], cut)
    os.truncate(cut, mid.chunk_start_offset + mid.chunk_length // 2)
    part = Recording(cut)
    assert part.truncated and not part.complete
    assert 0 < len(part.messages) < len(full.messages)
    assert part.messages == full.messages[:len(part.messages)]
    # Every message of the chunks before the cut is there.
    last_whole = chunks[len(chunks) // 2 - 1]
    assert part.messages[-1][2] >= last_whole.message_end_time
    # And it re-simulates identically as far as it goes.
    r = morsim_cli("replay", "--resimulate", cut)
    assert r.returncode == 0, r.stdout + r.stderr
