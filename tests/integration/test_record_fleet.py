"""A run driven and observed through fleet streams (doc/fleet-streams.md) is
recorded like one through component streams (doc/recording.md): a channel
per fleet stream with its schema, every aggregate line out and every command
line in, and the recording re-simulates byte for byte."""

import json
import os
import subprocess
import sys
import time

from conftest import free_ports
from test_fleet import fleet_scene

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(REPO, "tests", "python"))

from mcap_testlib import ensure_mcap  # noqa: E402
from morsim_testlib import sanitizer_preload  # noqa: E402

MCAP_PATH = ensure_mcap()
from mcap.reader import make_reader  # noqa: E402


def test_fleet_streams_are_recorded_and_resimulate(start_server, tmp_path):
    path = str(tmp_path / "fleet.mcap")
    sp, ap = free_ports(2)
    scene = fleet_scene(6, fleet={"name": "swarm", "robots": "r*", "sensor": "pose",
                                  "actuator": "motion", "sensor_port": sp, "actuator_port": ap})
    srv = start_server(scene, args=["--record", path, "--seed", "5"])
    reader = srv.client(sp)
    writer = srv.client(ap)
    sent = ['{"r0": {"v": 1.0, "w": 0.0}, "r3": {"v": 0.5, "w": 0.3}}',
            '{"r5": {"v": 0.2, "w": -0.1}, "nobody": {"v": 1}}',
            'not json at all',
            '{"r0": {"v": 0.0, "w": 0.0}}']
    for line in sent:
        writer.send(line + "\n")
        reader.read_for(0.4)
    _, rc = srv.quit()
    assert rc == 0, srv.log()

    with open(path, "rb") as f:
        r = make_reader(f)
        summary = r.get_summary()
        msgs = [(ch.topic, m.sequence, m.data) for _s, ch, m in r.iter_messages()]
    topics = {c.topic: c for c in summary.channels.values()}
    assert {"/swarm.pose", "/swarm.motion"} <= set(topics)
    out, cmd = topics["/swarm.pose"], topics["/swarm.motion"]
    assert out.metadata == {"component": "swarm.pose", "type": "fleet", "fleet": "swarm",
                            "direction": "out", "port": str(sp)}
    assert cmd.metadata["direction"] == "in" and cmd.metadata["port"] == str(ap)
    s_out = summary.schemas[out.schema_id]
    assert s_out.name == "morsim.Fleet.Pose" and s_out.encoding == "jsonschema"
    member = json.loads(s_out.data)["properties"]["robots"]["additionalProperties"]
    assert list(member["properties"]) == ["timestamp", "x", "y", "z", "yaw", "pitch", "roll"]
    assert summary.schemas[cmd.schema_id].name == "morsim.FleetCommand.MotionVW"
    # Every command line, once, as it came (the broken one too: a re-simulation feeds it).
    assert [d.decode() for t, _s, d in msgs if t == "/swarm.motion"] == sent
    # One aggregate line per tick, read or not, every member in it.
    lines = [(s, json.loads(d)) for t, s, d in msgs if t == "/swarm.pose"]
    assert [s for s, _ in lines] == list(range(1, len(lines) + 1)) and len(lines) > 60
    assert all(sorted(doc["robots"]) == sorted("r%d" % i for i in range(6)) for _, doc in lines)
    # The members' own channels get nothing twice: they have no streams here.
    assert not [t for t, _s, _d in msgs if t.startswith("/r")]

    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        p for p in (os.path.join(REPO, "bindings", "python"), MCAP_PATH, env.get("PYTHONPATH", "")) if p)
    runtimes = sanitizer_preload(env.get("MORSIM_LIBRARY"))
    if runtimes:
        env["LD_PRELOAD"] = ":".join(runtimes)
        env["ASAN_OPTIONS"] = "detect_leaks=0:abort_on_error=1"
    res = subprocess.run([sys.executable, "-m", "morsim", "replay", "--resimulate", path],
                         capture_output=True, text=True, timeout=120, env=env)
    assert res.returncode == 0 and "byte-identical" in res.stdout, res.stdout + res.stderr
    # And the robots r0 and r3 did move in the recording (the commands were taken).
    first, last = lines[0][1]["robots"], lines[-1][1]["robots"]
    assert last["r0"]["x"] - first["r0"]["x"] > 0.3
    assert abs(last["r1"]["x"] - first["r1"]["x"]) < 0.01
