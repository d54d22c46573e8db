"""`time statistics` in Best Effort: mean_frame_by_sec and
variance_frame_by_sec mean what they meant in MORSE (core/morse_time.py):
the ticks counted in each second, their mean and variance. (They used to
be 1/mean tick interval and its delta-method variance.)"""

import json
import time


def statistics(conn, rid):
    ans = conn.call(rid, "time", "statistics")
    assert ans.startswith(f"{rid} SUCCESS "), ans
    return json.loads(ans[len(rid) + 9:])


def whole_count_average(x, most=6):
    """x is an average of at most `most` whole numbers: x*n is whole for some n."""
    return any(abs(x * n - round(x * n)) < 1e-9 for n in range(1, most + 1))


def test_frames_by_sec_are_counts_per_second(start_server):
    srv = start_server(args=["--relative-time"])
    conn = srv.client()
    first = statistics(conn, "s1")  # no second counted yet
    assert first["mean_frame_by_sec"] == 0.0 and first["variance_frame_by_sec"] == 0.0, first
    time.sleep(2.5)
    st = statistics(conn, "s2")
    keys = ["mean_time", "variance_time", "mean_frame_by_sec", "variance_frame_by_sec",
            "real_time_factor"]
    assert list(st) == keys, st
    fps = st["mean_frame_by_sec"]
    # a 60 Hz world counts about 60 ticks in each second it has counted
    assert 45 <= fps <= 65, st
    assert whole_count_average(fps), f"{fps} is not an average of tick counts"
    assert st["variance_frame_by_sec"] >= 0, st
