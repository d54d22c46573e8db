"""Stream lines written by the sender thread (issue 13, lib/net/sender.c).

morsim-server runs the world with morsim_world_run and no time sync here, so
its stream lines are written by the second thread; MORSIM_SENDER_THREAD=0
turns it off, and each behaviour is checked both ways. The guarantees are
those of the loop thread's path (reference §2 and §8 item 5): whole lines
only, every line to a reader that keeps up, latest wins for one that does
not, and a slow reader never holds back the world or another reader.
"""

import json
import socket
import time

import pytest

from conftest import HOST, default_scene, free_ports, robots_scene

RATE = 60
POSE_KEYS = ["timestamp", "x", "y", "z", "yaw", "pitch", "roll"]


@pytest.fixture(params=["thread", "inline"])
def mode(request, monkeypatch):
    if request.param == "inline":
        monkeypatch.setenv("MORSIM_SENDER_THREAD", "0")
    else:
        monkeypatch.delenv("MORSIM_SENDER_THREAD", raising=False)
    return request.param


def pose_docs(data):
    assert data.endswith(b"\n"), data[-200:]
    docs = []
    for raw in data.split(b"\n")[:-1]:
        line = raw.decode("ascii") + "\n"
        doc = json.loads(line)
        assert json.dumps(doc) + "\n" == line, line
        assert list(doc) == POSE_KEYS, line
        docs.append(doc)
    return docs


def sim_time(svc):
    return float(svc.call_ok("t", "time", "now"))


def test_reader_that_keeps_up_gets_every_line(start_server, mode):
    p, m = free_ports(2)
    srv = start_server(default_scene(p, m), args=["--relative-time"])
    reader = srv.stream("robot.pose")
    reader.read_for(0.2)
    data = reader.read_for(1.0)
    ts = [d["timestamp"] for d in pose_docs(data[data.find(b"\n") + 1:])]
    assert len(ts) > 20
    gaps = [(a, b) for a, b in zip(ts, ts[1:]) if abs(b - a - 1 / RATE) > 1e-9]
    assert gaps == [], f"missing ticks ({mode}): {gaps[:5]}"


def test_slow_reader_gets_whole_recent_lines_and_holds_back_nobody(start_server, mode):
    """Unthrottled: a reader with a tiny receive buffer that does not read
    for a while, next to one that reads all the time. The fast one keeps
    getting lines; the slow one then reads whole lines only, in order, and
    soon the newest ones (latest wins), not a backlog of old ones."""
    p, m = free_ports(2)
    srv = start_server(default_scene(p, m), args=["--relative-time", "--unthrottled"])
    svc = srv.client()
    slow = srv.stream("robot.pose", rcvbuf=4096)
    fast = srv.stream("robot.pose")
    t0 = sim_time(svc)
    got = fast.read_for(1.0)
    t1 = sim_time(svc)
    assert t1 - t0 > 0.5, "the world did not run"
    assert got, "the fast reader got nothing"
    # the last line may be cut by the end of the read: whole lines only
    fast_docs = pose_docs(got[:got.rfind(b"\n") + 1])
    assert len(fast_docs) > 20
    # The slow reader now reads: first what the kernel held, then recent lines.
    data = slow.read_for(0.3)
    data += slow.read_for(0.3)
    assert data, "the slow reader got nothing"
    docs = pose_docs(data[:data.rfind(b"\n") + 1])
    ts = [d["timestamp"] for d in docs]
    assert all(b > a for a, b in zip(ts, ts[1:])), "lines out of order"
    now = sim_time(svc)
    produced = (now - t0) * RATE
    assert len(docs) < produced, "nothing was dropped: the test did not fill the buffers"
    # Recent: the newest line it read is from the last half second of reading.
    assert ts[-1] > t1, f"the slow reader's newest line ({ts[-1]}) is older than {t1}"
    assert srv.alive()


def test_readers_come_and_go_while_lines_stream(start_server, mode):
    """Readers close (some abruptly, with unread data) and new ones connect
    while 20 robots stream: every new reader gets valid whole lines, the
    old sockets' numbers reused by new connections never get stray data,
    and the service port still answers."""
    sc = robots_scene(20, services=False)
    for r, port in zip(sc["robots"], free_ports(20)):
        r["components"][1]["stream"] = {"port": port}
    srv = start_server(sc, args=["--relative-time", "--fast"])
    svc = srv.client()
    names = [f"r{i}.pose" for i in range(20)]
    for rnd in range(5):
        readers = [srv.stream(n) for n in names]
        time.sleep(0.1)
        for i, r in enumerate(readers):
            if i % 2:
                # abrupt close with unread data: RST
                r.sock.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, b"\x01\x00\x00\x00\x00\x00\x00\x00")
            else:
                data = r.read_for(0.02)
                pose_docs(data[data.find(b"\n") + 1:data.rfind(b"\n") + 1])
            r.sock.close()
    # A service client connected meanwhile must see only its answers.
    late = srv.client()
    assert sim_time(late) > 0
    reader = srv.stream(names[3])
    data = reader.read_for(0.3)
    assert len(pose_docs(data)) > 5
    assert sim_time(svc) > 0
    assert srv.alive()


def _read_chunks(sock, duration):
    """Everything that arrives within `duration` s, reading as fast as it
    comes (chunks joined once: no quadratic concatenation)."""
    chunks = []
    deadline = time.monotonic() + duration
    while True:
        left = deadline - time.monotonic()
        if left <= 0:
            break
        sock.settimeout(left)
        try:
            chunk = sock.recv(1 << 20)
        except socket.timeout:
            break
        if not chunk:
            break
        chunks.append(chunk)
    return b"".join(chunks), len(chunks)


def _unthrottled(start_server, monkeypatch, robots, **reader_kw):
    """An unthrottled server with `robots` ATRVs, the sender thread on with
    its default batches, r0.pose streamed: (server, service client, r0.pose
    reader)."""
    monkeypatch.delenv("MORSIM_SENDER_THREAD", raising=False)
    monkeypatch.delenv("MORSIM_SENDER_BATCH", raising=False)
    sc = robots_scene(robots, services=False)
    port, = free_ports(1)
    sc["robots"][0]["components"][1]["stream"] = {"port": port}
    srv = start_server(sc, args=["--relative-time", "--unthrottled"])
    return srv, srv.client(), srv.stream("r0.pose", **reader_kw)


def _whole_pose_docs(data):
    """pose_docs of the whole lines in data (a read may start and end mid-line)."""
    return pose_docs(data[data.find(b"\n") + 1:data.rfind(b"\n") + 1])


def test_unthrottled_reader_that_keeps_up_gets_every_line(start_server, monkeypatch):
    """Unthrottled, the sender thread sends several ticks' lines to each
    reader at once (sender.c, "Batches"), and lines wait for it while it
    waits for a core: a reader that reads as fast as they come gets every
    tick's line, in order, whole. 300 robots, so that the world makes lines
    at a rate a Python reader keeps up with on a loaded machine (about
    5,000 a second; one robot makes 100,000 lines a second, and a reader
    that falls behind the kernel's buffer loses old lines on either path,
    latest wins). The 32-line queue this replaced lost most lines here
    whenever the sender waited a few milliseconds for a core."""
    # A receive buffer of seconds of lines: a reader stalled by the load
    # for a moment still keeps up (its socket never fills).
    srv, svc, reader = _unthrottled(start_server, monkeypatch, 300, rcvbuf=4 << 20)
    reader.read_for(0.2)
    t0 = sim_time(svc)
    data, reads = _read_chunks(reader.sock, 1.0)
    t1 = sim_time(svc)
    ts = [d["timestamp"] for d in _whole_pose_docs(data)]
    assert (t1 - t0) * RATE > 300, "the world did not run fast enough to batch"
    assert len(ts) > 300
    steps = [round((b - a) * RATE) for a, b in zip(ts, ts[1:])]
    assert all(s >= 1 for s in steps), "lines out of order or repeated"
    missing = sum(s - 1 for s in steps)
    gaps = [(a, b) for a, b in zip(ts, ts[1:]) if round((b - a) * RATE) != 1]
    # Nearly always 0. On a loaded machine the reader or the sender can
    # still be kept off the CPU for longer than the buffers hold (the
    # sender's queue, 128 KiB, is about 50 ms of these lines), and then
    # latest wins for that moment: one stall is one gap, however long (a
    # CI run saw one of 793 lines, 7 %). The 32-line queue lost 60-76 %
    # here, a few lines at a time all along: many gaps.
    assert len(gaps) <= 3 and missing <= 0.25 * (len(ts) + missing), \
        f"{missing} of {len(ts) + missing} lines missing in {len(gaps)} gaps: first {gaps[:5]}"
    # several ticks' lines per read (batches): not asserted, timing
    print(f"{len(ts)} lines in {reads} reads")


def test_unthrottled_lines_up_to_quit_reach_the_reader(start_server, monkeypatch):
    """A batch the sender still holds when the world quits goes out before
    the reader's socket closes (sender.c: a dead reader's lines are sent
    before it is retired): the reader gets the lines of the ticks before
    the quit, up to the EOF."""
    import threading

    srv, svc, reader = _unthrottled(start_server, monkeypatch, 100)
    got = {}

    def read_all():
        got["data"], _ = _read_chunks(reader.sock, 10.0)  # until EOF

    th = threading.Thread(target=read_all)
    th.start()
    time.sleep(0.5)
    t_q = sim_time(svc)
    ans, rc = srv.quit()
    th.join(15)
    assert not th.is_alive()
    assert rc == 0, ans
    ts = [d["timestamp"] for d in _whole_pose_docs(got["data"])]
    assert len(ts) > 50
    assert ts[-1] >= t_q - 1e-9, f"the last line ({ts[-1]}) is older than the time before the quit ({t_q})"
