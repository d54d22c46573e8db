"""Recordings open the way Foxglove and Lichtblick open them (issue 14: "a
file must open in Foxglove and Lichtblick").

Both apps read MCAP with the format's own TypeScript library, @mcap/core,
and decompress chunks with @mcap/support's wasm zstd and lz4: an indexed
reader (the summary, then the chunks) for a local file, a stream reader for
a file without a usable summary. tests/tools/mcap_js_open.mjs runs both over
a recording made by the real server; the packages come from the npm registry
once (tests/integration/foxglove_js.py). The tests skip when Node.js or the
packages are not available (a package build has no network).
"""

import os
import shutil
import time

import pytest

import foxglove_js
from conftest import free_ports, default_scene


@pytest.fixture(scope="module")
def node_path():
    return foxglove_js.node_modules()


def open_like_foxglove(node_path, path):
    return foxglove_js.run("mcap_js_open.mjs", path)


def record(start_server, tmp_path, compression):
    path = str(tmp_path / ("run-%s.mcap" % compression))
    pose_port, motion_port = free_ports(2)
    srv = start_server(default_scene(pose_port, motion_port),
                       args=["--record", path, "--record-compression", compression])
    svc = srv.client()
    svc.call_ok("1", "simulation", "list_robots")
    motion = srv.client(motion_port)
    motion.send('{"v": 1.0, "w": 0.2}\n')
    time.sleep(1.5)
    svc.call_ok("2", "robot.pose", "get_local_data")
    _, rc = srv.quit()
    assert rc == 0, srv.log()
    return path


@pytest.mark.parametrize("compression", ["zstd", "lz4", "none"])
def test_recording_opens_with_the_apps_reader(start_server, tmp_path, node_path, compression):
    got = open_like_foxglove(node_path, record(start_server, tmp_path, compression))
    ix, st = got["indexed"], got["stream"]
    chans = ix["channels"]
    assert set(chans) == {"/robot.pose", "/robot.motion", "/morsim/service/request",
                          "/morsim/service/answer", "/morsim/log"}
    for topic, c in chans.items():
        # JSON messages with JSON Schemas: what the apps decode without a plugin.
        assert c["messageEncoding"] == "json" and c["schemaEncoding"] == "jsonschema", topic
        assert c["schemaIsJson"] and c["badJson"] == 0, topic
    assert chans["/robot.pose"]["schemaName"] == "morsim.Pose"
    assert chans["/morsim/log"]["schemaName"] == "foxglove.Log"
    assert chans["/robot.pose"]["count"] >= 60  # 1.5 s at 60 Hz
    assert chans["/robot.motion"]["count"] == 1
    assert chans["/morsim/service/request"]["count"] == 3  # list_robots, get_local_data, quit
    assert chans["/morsim/service/answer"]["count"] == 3
    assert ix["ordered"], "messages out of log-time order"
    total = sum(c["count"] for c in chans.values())
    assert ix["statistics"] == {"messageCount": total, "channelCount": 5}
    if compression == "none":
        assert ix["compression"] == [""]
    else:  # the writer keeps a chunk that does not shrink uncompressed ("")
        assert compression in ix["compression"] and set(ix["compression"]) <= {compression, ""}
    assert ix["attachments"] == ["scene.json"] and "seed" in ix["metadata"]["morsim"]
    # The stream reader: every record front to back, CRCs checked, the same messages.
    assert st["footer"] and st["done"] and st["messages"] == total


def test_a_file_cut_short_streams_up_to_its_last_chunk(start_server, tmp_path, node_path):
    """A run that died leaves no summary; the apps then read front to back."""
    path = record(start_server, tmp_path, "zstd")
    full = open_like_foxglove(node_path, path)["stream"]["messages"]
    cut = str(tmp_path / "cut.mcap")
    shutil.copyfile(path, cut)
    os.truncate(cut, os.path.getsize(path) * 2 // 3)
    got = open_like_foxglove(node_path, cut)
    assert "error" in got["indexed"]  # no footer, no summary: the indexed reader refuses it
    st = got["stream"]
    assert "streamError" not in got, got["streamError"]
    assert not st["done"] and not st["footer"]
    # every complete chunk before the cut is read
    assert 0 < st["messages"] < full
