"""The time-sync port of the real morsim-server (issue 3).

MORSE's protocol (reference §2.6): while a sync client is connected, a tick
runs only when it has sent something; it disconnecting frees the world.
Unlike MORSE, the service port keeps answering while the world waits
(§8 item 12).

The lockstep extension (comment at the top of lib/net/sync.c): a client
that opens with `@lockstep\\n` gets `@lockstep <tick> <time>`; then each
line is empty (one tick) or a count N in [1, 1000000], acknowledged with
`<tick> <time>` once its ticks have run; a bad line gets `@error ...` and
releases nothing. Several sync clients form a barrier.
"""

import json
import re
import socket
import struct
import subprocess
import sys
import time

import pytest

from conftest import HOST, default_scene, free_ports

RATE = 10
DT = 1.0 / RATE


@pytest.fixture(params=["dynamic", "kinematic"])
def world(start_server, request):
    """Realtime at 10 Hz with the time-sync port, relative time; the robot
    dynamic or kinematic (morsim-server --kinematic, issue 13)."""
    p, m = free_ports(2)
    kinematic = ["--kinematic"] if request.param == "kinematic" else []
    srv = start_server(default_scene(p, m), sync=True,
                       args=["--tick-rate", str(RATE), "--relative-time"] + kinematic)
    return srv


def now(svc, rid="t"):
    return svc.call_ok(rid, "time", "now", timeout=2)


def wait_time_change(svc, t_old, timeout=2.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        t = now(svc)
        if t != t_old:
            return t
        time.sleep(0.02)
    return t_old


def connected(srv, count):
    """Waits until the server logged `count` sync connections in total."""
    deadline = time.monotonic() + 5
    while time.monotonic() < deadline:
        if len(re.findall(r"sync client connected", srv.log())) >= count:
            return
        time.sleep(0.01)
    pytest.fail(f"the server never saw sync client #{count}:\n{srv.log()}")


def assert_frozen(svc, duration=0.4):
    t0 = now(svc)
    time.sleep(duration)
    t1 = now(svc)
    assert t1 == t0, f"time moved from {t0} to {t1} without a trigger"
    return t0


def assert_runs_free(svc, duration=0.5):
    t0 = now(svc)
    time.sleep(duration)
    t1 = now(svc)
    # realtime 10 Hz: about duration * RATE ticks; at least a third of them
    assert t1 - t0 >= duration / 3, f"time only went from {t0} to {t1}"


# ----------------------------------------------------------- MORSE protocol

def test_morse_scenario_silent_client_freezes_one_trigger_one_tick(world):
    """MORSE's own test (Fixed step, 10 Hz): with a sync client connected and
    silent, the clock does not advance; `foo` runs exactly one tick of 0.1 s;
    after the client leaves the world runs free again."""
    svc = world.client()
    sync = world.sync_client()
    connected(world, 1)
    t0 = assert_frozen(svc)  # and the service port answered while waiting
    sync.send(b"foo")
    t1 = wait_time_change(svc, t0)
    assert abs(t1 - t0 - DT) < 1e-9, (t0, t1)
    t2 = assert_frozen(svc, 0.3)  # exactly one tick
    assert t2 == t1
    sync.send(b"bar")
    t3 = wait_time_change(svc, t2)
    assert abs(t3 - t2 - DT) < 1e-9, (t2, t3)
    sync.close()
    world.wait_log(r"sync client gone: the world runs free")
    assert_runs_free(svc)


def test_morse_mode_sync_client_gets_no_answers(world):
    svc = world.client()
    sync = world.sync_client()
    connected(world, 1)
    t0 = now(svc)
    sync.send(b"sync\n")
    assert abs(wait_time_change(svc, t0) - t0 - DT) < 1e-9
    sync.expect_silence(0.3)


def test_streams_stop_while_the_world_waits(world):
    sync = world.sync_client()
    connected(world, 1)
    reader = world.stream("robot.pose")
    time.sleep(0.2)
    reader.expect_silence(0.4)
    sync.send(b"x")
    doc = json.loads(reader.readline(2))
    assert list(doc)[0] == "timestamp"
    reader.expect_silence(0.3)


def one_tick(svc, sync, t0):
    """`sync` sends a byte: exactly one tick runs (issue 9 item 6)."""
    sync.send(b"x")
    t1 = wait_time_change(svc, t0)
    assert abs(t1 - t0 - DT) < 1e-9, f"a byte from the sync client went from {t0} to {t1}"
    return assert_frozen(svc, 0.2)


def test_morse_mode_waiting_client_bytes_count_once_it_is_served(world):
    """As in MORSE's backlog, what a waiting client sent is read when its
    turn comes: one byte sent while waiting releases exactly one tick then."""
    svc = world.client()
    first = world.sync_client()
    connected(world, 1)
    second = world.sync_client()
    connected(world, 2)
    second.send(b"y")  # waits, unread
    t = assert_frozen(svc, 0.3)
    t = one_tick(svc, first, t)
    first.close()
    world.wait_log(r"the waiting sync client takes over")
    t1 = wait_time_change(svc, t)
    assert abs(t1 - t - DT) < 1e-9, f"the waiting client's byte went from {t} to {t1}"
    t = assert_frozen(svc, 0.3)
    one_tick(svc, second, t)


def test_morse_mode_second_client_waits_for_the_first(world):
    """MORSE accepts one sync client at a time: a second one waits in the
    backlog and the first alone releases ticks; when the first leaves, the
    second takes over. (It used to join a barrier: the first's bytes
    released nothing while the second was silent.)"""
    svc = world.client()
    first = world.sync_client()
    connected(world, 1)
    second = world.sync_client()  # never sends while the first is there
    time.sleep(0.2)
    t = assert_frozen(svc, 0.3)
    for _ in range(3):
        t = one_tick(svc, first, t)
    first.close()
    world.wait_log(r"sync client gone")
    time.sleep(0.3)
    t = assert_frozen(svc, 0.4)  # the second holds the world now
    for _ in range(2):
        t = one_tick(svc, second, t)
    second.close()
    world.wait_log(r"sync client gone: the world runs free")
    assert_runs_free(svc)


# ------------------------------------------------------------------ lockstep

def test_lockstep_handshake_answers_tick_and_time(world):
    svc = world.client()
    sync = world.sync_client()
    sync.send("@lockstep\n")
    line = sync.readline()
    m = re.fullmatch(r"@lockstep (\d+) (\S+)", line)
    assert m, line
    tick, t = int(m.group(1)), m.group(2)
    assert repr(float(t)) == t, "time is not printed as Python's repr"
    assert abs(float(t) - tick * DT) < 1e-9
    assert now(svc) == float(t)  # frozen at the handshake's tick
    sync.expect_silence(0.3)


def test_lockstep_handshake_split_across_segments(world):
    svc = world.client()
    sync = world.sync_client()
    sync.send_slowly(b"@lockstep\n", pause=0.02)
    m = re.fullmatch(r"@lockstep (\d+) (\S+)", sync.readline())
    assert m
    tick = int(m.group(1))
    sync.send("\n")
    tick_s, t_s = sync.readline().split(" ")
    assert int(tick_s) == tick + 1 and abs(float(t_s) - (tick + 1) * DT) < 1e-9
    assert now(svc) == float(t_s)


def test_lockstep_one_tick_then_five_with_one_ack(world):
    svc = world.client()
    sync = world.lockstep()
    tick0, t0 = sync.tick, sync.time
    tick, t = sync.step()
    assert tick == tick0 + 1 and abs(t - t0 - DT) < 1e-9
    assert now(svc) == t
    tick, t = sync.step(5)
    assert tick == tick0 + 6 and abs(t - t0 - 6 * DT) < 1e-9
    sync.expect_silence(0.3)  # one ack for the five
    assert now(svc) == t
    # the ack's time is Python's repr of tick / rate
    sync.send("\n")
    line = sync.readline()
    tick_s, t_s = line.split(" ")
    assert int(tick_s) == tick0 + 7 and t_s == repr(float(t_s))
    assert abs(float(t_s) - int(tick_s) / RATE) < 1e-9


def test_lockstep_lines_pipelined_are_acked_in_order(world):
    sync = world.lockstep()
    tick0 = sync.tick
    sync.send("\n3\n\n2\r\n  4  \n")
    ticks = [int(sync.readline().split(" ")[0]) for _ in range(5)]
    assert ticks == [tick0 + 1, tick0 + 4, tick0 + 5, tick0 + 7, tick0 + 11]
    sync.expect_silence(0.3)


@pytest.mark.parametrize("bad", ["x", "0", "-1", "1000001", "1.5", "5 5", "+3", "0x10",
                                 "99999999999999999999", "@lockstep"])
def test_lockstep_bad_line_answers_error_and_releases_nothing(world, bad):
    svc = world.client()
    sync = world.lockstep()
    tick0, t0 = sync.tick, sync.time
    sync.send(bad + "\n")
    line = sync.readline()
    assert line.startswith("@error "), line
    sync.expect_silence(0.3)
    assert now(svc) == t0
    tick, t = sync.step()  # the client is still in lockstep
    assert tick == tick0 + 1


def test_lockstep_largest_count(world):
    """1000000 is accepted (the documented maximum): it starts running and
    the world is still answering while it does."""
    svc = world.client()
    sync = world.lockstep()
    t0 = sync.time
    sync.send("1000000\n")
    t1 = wait_time_change(svc, t0)
    assert t1 > t0
    assert not sync.read_for(0.2).startswith(b"@error")


def test_deterministic_loop_reads_exactly_one_pose_per_step(world):
    sync = world.lockstep()
    reader = world.stream("robot.pose")
    time.sleep(0.2)  # the reader is registered; no tick runs meanwhile
    reader.expect_silence(0.1)
    n = 25
    stamps = []
    for i in range(n):
        tick, t = sync.step()
        doc = json.loads(reader.readline(2))
        assert doc["timestamp"] == t, (doc["timestamp"], t)
        stamps.append(doc["timestamp"])
    reader.expect_silence(0.3)
    assert len(stamps) == n
    assert all(abs(b - a - DT) < 1e-9 for a, b in zip(stamps, stamps[1:])), stamps


def test_two_sync_clients_are_a_barrier(world):
    svc = world.client()
    a = world.lockstep()
    b = world.lockstep()
    t0, tick0 = now(svc), b.tick
    a.send("\n")
    a.expect_silence(0.3)  # b has not released its tick
    assert now(svc) == t0
    b.send("\n")
    assert a.readline() == b.readline()
    assert abs(now(svc) - t0 - DT) < 1e-9
    # a releases 3, b one at a time: a tick runs only when both have released
    a.send("3\n")
    for k in range(1, 4):
        a.expect_silence(0.1)
        tick, _ = b.step()
        assert tick == tick0 + 1 + k
    assert int(a.readline().split(" ")[0]) == tick0 + 4
    b.expect_silence(0.1)


def test_barrier_with_a_morse_mode_client(world):
    svc = world.client()
    a = world.lockstep()
    morse = world.sync_client()
    connected(world, 2)
    t0 = now(svc)
    a.send("\n")
    a.expect_silence(0.3)
    morse.send(b"go")
    tick, t = a.readline().split(" ")
    assert abs(float(t) - t0 - DT) < 1e-9


def test_vanished_client_close_without_shutdown_frees_the_world(world):
    svc = world.client()
    sync = world.lockstep()
    assert_frozen(svc, 0.3)
    sync.sock.close()  # no shutdown(), no goodbye
    world.wait_log(r"sync client gone: the world runs free")
    assert_runs_free(svc)


def test_vanished_client_reset_frees_the_world(world):
    svc = world.client()
    sync = world.lockstep()
    sync.send("2\n")
    sync.readline()
    assert_frozen(svc, 0.3)
    # SO_LINGER 0: close() sends a reset
    sync.sock.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
    sync.sock.close()
    world.wait_log(r"sync client gone: the world runs free")
    assert_runs_free(svc)


@pytest.mark.parametrize("lockstep", [False, True], ids=["morse", "lockstep"])
def test_killed_client_process_frees_the_world(world, lockstep):
    svc = world.client()
    code = ("import socket, sys, time\n"
            f"s = socket.create_connection(('{HOST}', {world.sync_port}))\n"
            + ("s.sendall(b'@lockstep\\n'); s.recv(100)\n" if lockstep else "")
            + "print('ready', flush=True)\n"
            "time.sleep(60)\n")
    child = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE)
    try:
        assert child.stdout.readline().strip() == b"ready"
        connected(world, 1)
        assert_frozen(svc, 0.3)
        child.kill()
        child.wait(5)
        world.wait_log(r"sync client gone: the world runs free")
        assert_runs_free(svc)
    finally:
        if child.poll() is None:
            child.kill()
            child.wait(5)


def test_one_of_two_clients_vanishing_leaves_the_other_in_charge(world):
    svc = world.client()
    a = world.lockstep()
    b = world.lockstep()
    b.sock.close()
    world.wait_log(r"sync client gone")
    t0 = assert_frozen(svc, 0.3)  # a still gates the world
    tick, t = a.step()
    assert abs(t - t0 - DT) < 1e-9
    a.close()
    world.wait_log(r"sync client gone: the world runs free")
    assert_runs_free(svc)


def test_service_sleep_completes_by_lockstep_steps(world):
    svc = world.client()
    sync = world.lockstep()
    svc.send("s time sleep [0.3]\n")
    svc.expect_silence(0.2)
    sync.step(2)
    svc.expect_silence(0.1)
    sync.step()
    assert svc.readline_bytes(2) == b"s SUCCESS\n"


def test_lockstep_handshake_and_count_in_one_segment(world):
    svc = world.client()
    sync = world.sync_client()
    sync.send("@lockstep\n3\n")
    m = re.fullmatch(r"@lockstep (\d+) (\S+)", sync.readline())
    assert m, "no handshake answer"
    tick = int(m.group(1))
    tick_s, t_s = sync.readline().split(" ")
    assert int(tick_s) == tick + 3 and abs(float(t_s) - (tick + 3) * DT) < 1e-9
    assert now(svc) == float(t_s)


def test_quit_and_sigterm_while_gated(start_server):
    for how in ("quit", "sigterm"):
        p, m = free_ports(2)
        srv = start_server(default_scene(p, m), sync=True, name=how,
                           args=["--tick-rate", str(RATE), "--relative-time"])
        a, b = srv.lockstep(), srv.sync_client()
        a.send("5\n")  # waits for b forever
        if how == "quit":
            assert srv.quit()[1] == 0
        else:
            assert srv.terminate() == 0
        assert a.wait_eof(2) and b.wait_eof(2)
