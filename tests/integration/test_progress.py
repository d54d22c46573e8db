"""A long recording shows its progress on a terminal (issue 14): while
morsim-server records with stderr on a terminal it keeps one status line
(simulated time, real-time factor, messages recorded), redrawn every second
and cleared around log lines; with stderr a pipe or a file it prints none.
The terminal is a real pseudo-terminal."""

import json
import os
import pty
import re
import select
import socket
import subprocess
import time

from conftest import HOST, free_ports, default_scene

STATUS = re.compile(r"\r\x1b\[Krecording (\S+): ([0-9.]+) s simulated, ([0-9.]+)x real time, (\d+) messages")


def _quit(port):
    with socket.create_connection((HOST, port), timeout=5) as s:
        s.sendall(b"q simulation quit\n")
        s.recv(64)


def _serve(server_binary, tmp_path, stderr):
    service, pose, motion = free_ports(3)
    scene = tmp_path / "scene.json"
    scene.write_text(json.dumps(default_scene(pose, motion)))
    path = str(tmp_path / "run.mcap")
    proc = subprocess.Popen([server_binary, "--scene", str(scene), "--port", str(service),
                             "--record", path], stdin=subprocess.DEVNULL,
                            stdout=subprocess.DEVNULL, stderr=stderr)
    proc.motion_port = motion
    return proc, service, path


def _wait_port(port, proc, timeout=10):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        assert proc.poll() is None, "the server exited"
        try:
            socket.create_connection((HOST, port), timeout=1).close()
            return
        except OSError:
            time.sleep(0.05)
    raise AssertionError("the server did not start")


def test_status_line_on_a_terminal(server_binary, tmp_path):
    master, slave = pty.openpty()
    proc, port, path = _serve(server_binary, tmp_path, slave)
    os.close(slave)
    out = b""
    try:
        _wait_port(port, proc)
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline and len(STATUS.findall(out.decode(errors="replace"))) < 3:
            if select.select([master], [], [], 0.2)[0]:
                out += os.read(master, 65536)
        # a log line while the status line shows: two writers on one actuator
        writers = [socket.create_connection((HOST, proc.motion_port), timeout=5) for _ in range(2)]
        end = time.monotonic() + 1.5
        while time.monotonic() < end:
            if select.select([master], [], [], 0.2)[0]:
                out += os.read(master, 65536)
        for c in writers:
            c.close()
        _quit(port)
        assert proc.wait(10) == 0
        while select.select([master], [], [], 0.2)[0]:
            try:
                chunk = os.read(master, 65536)
            except OSError:  # the other end closed
                break
            if not chunk:
                break
            out += chunk
    finally:
        if proc.poll() is None:
            proc.kill()
        os.close(master)
    text = out.decode(errors="replace")
    lines = STATUS.findall(text)
    assert len(lines) >= 3, text
    assert all(p == path for p, *_ in lines)
    times = [float(t) for _p, t, _r, _m in lines]
    counts = [int(m) for *_x, m in lines]
    assert times == sorted(times) and times[-1] > times[0], times
    assert counts == sorted(counts) and counts[-1] > 0, counts
    # about real time once the first window closed (a loaded machine runs slower)
    assert 0.2 < float(lines[-1][2]) < 3.0, lines[-1]
    # log lines clear the status line first and end with a newline of their own
    assert "\r\x1b[K[morsim][INFO] robot.motion: 2 writers connected" in text, text[-800:]
    # and the status line is drawn again after it
    after = text.split("2 writers connected", 1)[1]
    assert STATUS.search(after), after
    # the last line starts on a line of its own
    assert re.search(r"messages\r?\n\[morsim\]\[INFO\] quit requested", text), text[-300:]
    assert os.path.getsize(path) > 0


def test_no_status_line_without_a_terminal(server_binary, tmp_path):
    proc, port, _path = _serve(server_binary, tmp_path, subprocess.PIPE)
    _wait_port(port, proc)
    time.sleep(1.5)
    _quit(port)
    _out, err = proc.communicate(timeout=10)
    assert proc.returncode == 0
    assert b"\r" not in err and b"\x1b[K" not in err
    assert b"[morsim][INFO]" in err
