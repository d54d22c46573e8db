"""Time under load, over real sockets (issue 9 items 1, 2 and 3).

* A world that cannot keep its pace still serves every socket between
  ticks: `time now` is answered, `time statistics` reports the real-time
  factor achieved, one warning says it is falling behind, and SIGTERM
  makes morsim-server exit 0 at once (on libuv 1.44 a 0 ms timer that
  re-arms itself runs again in the same pass, so before the fix no socket
  was served and only SIGKILL stopped the server).
* A time-scale change takes effect at the next tick (`[0.001]` then `[1]`
  froze the world for 16.7 s: the pending timer was never re-armed).
* `--fast` (MORSE's Fixed Simulation Step) is paced to wall time times the
  time scale; `--unthrottled` runs as fast as the CPU allows, and even
  then a reader that pauses is never served stale lines by the server.

Each test checks behaviour (answers, exit codes, what a reader gets), not
speed: the bounds are generous, and the measured figures are printed (run
pytest with -s to see them). Free loopback ports only (conftest).
"""

import json
import os
import re
import time

import pytest

from conftest import default_scene, free_ports, robots_scene

RATE = 60


def now(c, rid="t", timeout=1.0):
    """`time now` (relative time) and how long its answer took."""
    t = time.monotonic()
    value = float(c.call_ok(rid, "time", "now", timeout=timeout))
    return value, time.monotonic() - t


def statistics(c, timeout=1.0):
    stats = c.call_ok("st", "time", "statistics", timeout=timeout)
    assert isinstance(stats.get("real_time_factor"), (int, float)), stats
    return stats


def serves_while_behind(srv, c, scale, label):
    """The checks of item 1 on a world that is behind its pace: answers
    within 1 s, time advancing, the factor reported, SIGTERM -> 0."""
    time.sleep(1.5)  # behind for a while; the factor covers the last second or so
    values, latencies = [], []
    for i in range(5):
        v, dt = now(c, f"n{i}")
        values.append(v)
        latencies.append(dt)
        time.sleep(0.1)
    assert values[-1] > values[0], f"simulated time did not advance: {values}"
    rtf = statistics(c)["real_time_factor"]
    t = time.monotonic()
    rc = srv.terminate(timeout=2.0)
    stop_s = time.monotonic() - t
    print(f"{label}: time now latency max {max(latencies) * 1e3:.1f} ms "
          f"(all {[round(x * 1e3, 1) for x in latencies]}), real_time_factor {rtf:.3g} "
          f"for time scale {scale}, SIGTERM -> exit in {stop_s * 1e3:.0f} ms")
    assert rc == 0, f"exit status {rc} after SIGTERM:\n{srv.log()[-2000:]}"
    return rtf


def test_fifty_robots_at_time_scale_1000_keep_serving(start_server):
    """50 robots at time scale 1000 (the issue's scene). At the issue's
    60 Hz they need 60,000 ticks a second, about 1.25 times what a 2-core
    machine ran (48,000) when the issue was filed; resting robots have
    become so cheap since that 240 Hz (240,000 ticks a second, 4.2 us a
    tick) was kept up with here at load 1. 10,000 Hz asks for 10 million
    ticks a second, 0.1 us a tick for 50 robots, which no machine runs:
    the world is sure to be behind, which is what this test is about."""
    srv = start_server(robots_scene(50), args=["--relative-time", "--tick-rate", "10000"])
    c = srv.client()
    assert c.call_ok("s", "time", "set_time_scale", [1000]) is True
    rtf = serves_while_behind(srv, c, 1000, "50 robots, 10,000 Hz, time scale 1000")
    assert rtf < 0.9 * 1000, f"the world kept up (real_time_factor {rtf}): not overloaded"
    assert re.search(r"falling behind", srv.log()), srv.log()[-2000:]


def test_ten_thousand_robots_at_1x_keep_serving(start_server):
    """10,000 robots at time scale 1. At 60 Hz their tick took 15 ms here,
    just inside its 16.7 ms, so the world starved only now and then; 240 Hz
    puts it well behind. Whether it is behind depends on the machine (and
    on how cheap resting robots become), so the warning is checked against
    the factor reported rather than assumed; the answers and the exit are
    checked whatever the load."""
    t = time.monotonic()
    srv = start_server(robots_scene(10000, services=False),
                       args=["--relative-time", "--tick-rate", "240"], timeout=120)
    print(f"10,000 robots: server started in {time.monotonic() - t:.1f} s")
    c = srv.client()
    rtf = serves_while_behind(srv, c, 1, "10,000 robots, 240 Hz, time scale 1")
    if rtf < 0.9:
        assert re.search(r"falling behind", srv.log()), (rtf, srv.log()[-2000:])


def test_time_scale_change_takes_effect_at_the_next_tick(start_server):
    p, m = free_ports(2)
    srv = start_server(default_scene(p, m), args=["--relative-time"])
    c = srv.client()
    assert c.call_ok("s1", "time", "set_time_scale", [0.001]) is True
    time.sleep(0.3)  # a tick now lasts 16.7 s of wall time
    assert c.call_ok("s2", "time", "set_time_scale", [1]) is True
    t0, _ = now(c)
    w0 = time.monotonic()
    time.sleep(1.0)
    t1, _ = now(c)
    wall = time.monotonic() - w0
    print(f"after [0.001] then [1]: {t1 - t0:.3f} s simulated in {wall:.3f} s")
    assert t1 - t0 > 0.5 * wall, f"simulated time went from {t0} to {t1} in {wall:.2f} s"
    assert "real_time_factor" in statistics(c)


def run_queue_wait(pid):
    """Seconds the server's threads have spent runnable but waiting for a
    CPU (the second field of each thread's schedstat), or None."""
    total = 0
    try:
        for tid in os.listdir(f"/proc/{pid}/task"):
            with open(f"/proc/{pid}/task/{tid}/schedstat") as f:
                total += int(f.read().split()[1])
    except (OSError, ValueError, IndexError):
        return None
    return total / 1e9


def paced_ratio(c, seconds, lo, hi, tries=3, pid=None):
    """Simulated seconds per wall second over a window of `seconds`, until
    one window falls in [lo, hi] (at most `tries`): a shared machine can
    keep the server off the CPU for part of one window, while a pacing bug
    (0.68x and 0.27x before the fix) misses every window. Returns the last
    ratio measured. With `pid`, a window in which the server waited for a
    CPU over a tenth of the time says nothing about its pacing: when every
    window missed and every one was such, the test is skipped, saying so."""
    starved = 0
    for _ in range(tries):
        q0 = run_queue_wait(pid) if pid else None
        t0, _ = now(c)
        w0 = time.monotonic()
        time.sleep(seconds)
        t1, _ = now(c)
        wall = time.monotonic() - w0
        ratio = (t1 - t0) / wall
        if lo <= ratio <= hi:
            return ratio
        q1 = run_queue_wait(pid) if pid else None
        if q0 is not None and q1 is not None and q1 - q0 > 0.1 * wall:
            starved += 1
    if pid and starved == tries:
        pytest.skip(f"the machine kept the server waiting for a CPU in each of {tries} windows "
                    f"(last {ratio:.2f}x): too loaded to judge pacing")
    return ratio


def truly_behind(log):
    """Every "falling behind" warning reports a factor well below the one
    asked: it says what the load did, not a false alarm at pace."""
    found = re.findall(r"falling behind real time: ([\d.]+) simulated seconds per second where ([\d.]+) are asked", log)
    return all(float(got) < 0.9 * float(want) for got, want in found) and \
        len(found) == len(re.findall(r"falling behind", log))


def test_fast_mode_is_paced_to_wall_time_times_the_scale(start_server):
    """MORSE's Fixed Simulation Step ran near real time (Blender capped the
    frame rate): 2 s of wall time are about 2 s of simulated time, and at
    time scale 4 about four times that."""
    p, m = free_ports(2)
    srv = start_server(default_scene(p, m), args=["--fast", "--relative-time"])
    c = srv.client()
    assert c.call_ok("m", "time", "mode") == "Fixed Simulation Step"
    ratio = paced_ratio(c, 2.0, 0.5, 1.5)
    print(f"--fast at 1x: {ratio:.3f} simulated s per wall s")
    assert 0.5 <= ratio <= 1.5, f"--fast ran {ratio:.1f} times real time"
    rtf = statistics(c)["real_time_factor"]
    assert 0.5 <= rtf <= 1.5, f"real_time_factor {rtf} at time scale 1"
    assert c.call_ok("s", "time", "set_time_scale", [4]) is True
    ratio4 = paced_ratio(c, 1.0, 2.0, 6.0)
    print(f"--fast at 4x: {ratio4:.3f} simulated s per wall s")
    assert 2.0 <= ratio4 <= 6.0, f"--fast at time scale 4 ran {ratio4:.1f} times real time"
    assert truly_behind(srv.log()), srv.log()[-2000:]


@pytest.mark.parametrize("rate", [4000, 10000])
def test_fast_mode_keeps_pace_when_ticks_are_shorter_than_the_timer(start_server, rate):
    """At 4000 or 10000 Hz a cheap tick lasts far less than the timer's own
    lateness (a millisecond or two): Fixed Simulation Step must still run at
    1x, not drop the ticks every wake-up comes late for (it ran at 0.68x and
    0.27x while its schedule moved on 2 ticks of lateness)."""
    p, m = free_ports(2)
    srv = start_server(default_scene(p, m), args=["--fast", "--relative-time", "--tick-rate", str(rate)])
    c = srv.client()
    ratio = paced_ratio(c, 2.0, 0.85, 1.15, tries=4, pid=srv.proc.pid)
    print(f"--fast at {rate} Hz: {ratio:.3f} simulated s per wall s")
    assert 0.85 <= ratio <= 1.15, f"--fast at {rate} Hz ran {ratio:.2f} times real time"


def test_unthrottled_reader_gets_a_fresh_line_after_a_pause(start_server):
    """--unthrottled: fixed steps as fast as the CPU allows. A Pose reader
    whose receive buffer is 4 KiB reads a few lines, pauses 2 s, and then,
    among the first 100 lines it reads, finds one at most two ticks older
    than a `time now` asked just before: what it still gets old is only
    what its own receive buffer and a few records of the server's send
    buffer held. (Before the fix, with --fast, the first such line came
    after hundreds of megabytes.)"""
    p, m = free_ports(2)
    srv = start_server(default_scene(p, m), args=["--unthrottled", "--relative-time"])
    svc = srv.client()
    assert svc.call_ok("m", "time", "mode") == "Fixed Simulation Step"
    reader = srv.stream("robot.pose", rcvbuf=4096)
    for _ in range(5):
        json.loads(reader.readline(2))
    time.sleep(2.0)
    t_now, _ = now(svc)
    stamps = []
    for _ in range(100):
        doc = json.loads(reader.readline(2))  # whole lines only
        stamps.append(doc["timestamp"])
        if doc["timestamp"] >= t_now - 2 / RATE:
            break
    print(f"--unthrottled: time now {t_now:.3f}; read {len(stamps)} lines, "
          f"from {stamps[0]:.3f} to {stamps[-1]:.3f}")
    assert stamps[-1] >= t_now - 2 / RATE, (
        f"no line within two ticks of {t_now} among the first {len(stamps)}: "
        f"they run from {stamps[0]} to {stamps[-1]}")
    assert "real_time_factor" in statistics(svc)
