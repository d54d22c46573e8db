"""The service (RPC) port of the real morsim-server (issue 2).

Wire contract: MORSE reference §1 (framing, tokenising, dispatch, answers,
async services, cancel), §3 (simulator services) and §8 (what a
re-implementation must survive where MORSE crashed). Every answer is
checked byte for byte where MORSE's bytes are known ([verified] in the
reference), by its documented prefix otherwise.
"""

import json
import signal
import socket
import subprocess
import threading
import time

import pytest

from conftest import HOST, default_scene, free_block, free_ports

SRV_ARGS = ["--relative-time"]


def answer_parts(line):
    """MORSE's answer grammar `<id> <STATUS>[ <json>]`, as pymorse splits it."""
    parts = line.split(" ", 2)
    assert len(parts) >= 2, line
    payload = json.loads(parts[2]) if len(parts) == 3 else None
    return parts[0], parts[1], payload


def assert_alive_and_ticking(client, rid="alive"):
    """The server still answers on `client`, and simulated time still moves."""
    t0 = client.call_ok(f"{rid}0", "time", "now")
    deadline = time.monotonic() + 2.0
    while time.monotonic() < deadline:
        t1 = client.call_ok(f"{rid}1", "time", "now")
        if t1 > t0:
            return
        time.sleep(0.01)
    pytest.fail(f"time stuck at {t0}: the world no longer ticks")


@pytest.fixture(scope="module")
def shared(start_module_server):
    """One realtime server for the read-only and bad-input tests."""
    return start_module_server(args=SRV_ARGS, name="shared")


@pytest.fixture
def conn(shared):
    c = shared.client()
    yield c
    c.close()


# ----------------------------------------------------------- answer format

def test_success_answer_with_payload_is_exact_bytes(conn):
    conn.send("1 simulation list_robots\n")
    assert conn.readline_bytes() == b'1 SUCCESS ["robot"]\n'


def test_payloads_are_python_json_dumps(conn):
    """One space after the status, then json.dumps() text with Python's
    default separators and float repr (reference §1.4)."""
    for rid, comp, svc, params in [("d", "simulation", "details", None),
                                   ("p", "simulation", "get_all_stream_ports", None),
                                   ("l", "robot.pose", "get_local_data", None),
                                   ("c", "robot.pose", "get_configurations", None),
                                   ("m", "time", "mode", None),
                                   ("s", "time", "statistics", None),
                                   ("n", "time", "now", [])]:
        line = conn.call(rid, comp, svc, params)
        prefix = f"{rid} SUCCESS "
        assert line.startswith(prefix), line
        payload = line[len(prefix):]
        assert json.dumps(json.loads(payload)) == payload, line
    now = conn.call("n2", "time", "now").split(" ", 2)[2]
    assert repr(float(now)) == now


def test_falsy_results_are_bare(conn):
    """A falsy result (None, false, 0, [], "") gives a bare `<id> SUCCESS`."""
    conn.send("f1 robot.motion set_speed [0.0, 0.0]\n")
    assert conn.readline_bytes() == b"f1 SUCCESS\n"
    conn.send("f2 robot.motion stop []\n")
    assert conn.readline_bytes() == b"f2 SUCCESS\n"
    # set_object_dynamics echoes its `state` argument (reference §3.1)
    conn.send('f3 simulation set_object_dynamics ["robot", false]\n')
    assert conn.readline_bytes() == b"f3 SUCCESS\n"
    conn.send('f4 simulation set_object_dynamics ["robot", true]\n')
    assert conn.readline_bytes() == b"f4 SUCCESS true\n"
    conn.send('f5 robot.motion set_property ["ControlType", "Velocity"]\n')
    assert conn.readline_bytes() == b"f5 SUCCESS\n"


def test_failed_answer_is_a_json_string(conn):
    # reference §1.6, verified MORSE bytes
    conn.send("7 robot.motion nosuch []\n")
    assert conn.readline_bytes() == \
        b'7 FAILED "The request nosuch has not been registered in Socket service manager"\n'


def test_empty_params_list_and_null_mean_no_arguments(conn):
    for params in ("[]", "null", " [ ] "):
        rid, status, payload = answer_parts(conn.call("e", "time", "now", params))
        assert (rid, status) == ("e", "SUCCESS"), params
        assert isinstance(payload, float)


def test_id_is_echoed_verbatim(conn):
    long_id = "x" * 1000
    for rid in ["0", "abc-DEF_123", long_id, "\u00e9t\u00e9", "{weird}[id]"]:
        line = conn.call(rid, "simulation", "list_robots")
        assert line == f'{rid} SUCCESS ["robot"]', line[:80]


# ------------------------------------------------------------------ framing

def test_request_split_byte_by_byte(conn):
    """One request spread over many TCP segments (MORSE crashed, §8 item 1)."""
    conn.send_slowly(b'42 simulation get_stream_port ["robot.pose"]\n', pause=0.003)
    rid, status, port = answer_parts(conn.readline())
    assert (rid, status) == ("42", "SUCCESS") and isinstance(port, int)


def test_request_split_inside_the_json(conn):
    conn.send(b'43 robot.motion set_speed [1.0, ')
    conn.expect_silence(0.15)
    conn.send(b'0.0]\n44 simulation list')
    assert conn.readline_bytes() == b"43 SUCCESS\n"
    conn.send(b'_robots\n')
    assert conn.readline_bytes() == b'44 SUCCESS ["robot"]\n'


def test_coalesced_requests_answered_in_order(conn):
    reqs, want = [], []
    for i in range(30):
        if i % 3 == 0:
            reqs.append(f"c{i} simulation list_robots")
            want.append(f'c{i} SUCCESS ["robot"]')
        elif i % 3 == 1:
            reqs.append(f"c{i} robot.motion nosuch")
            want.append(f'c{i} FAILED "The request nosuch has not been registered in Socket service manager"')
        else:
            reqs.append(f"c{i} robot.motion set_speed [0, 0]")
            want.append(f"c{i} SUCCESS")
    conn.send("".join(r + "\n" for r in reqs))
    got = [conn.readline() for _ in reqs]
    assert got == want


def test_crlf_spaces_and_tabs_are_stripped(conn):
    """reference §1.2 step 4, verified MORSE cases plus tabs between tokens."""
    conn.send("   id1 \t robot.motion \t get_properties  \n")
    rid, status, payload = answer_parts(conn.readline())
    assert (rid, status) == ("id1", "SUCCESS") and "ControlType" in payload["properties"]
    conn.send("id2 robot.motion set_speed [1, 2]\r\n")
    assert conn.readline_bytes() == b"id2 SUCCESS\n"
    conn.send("id3\trobot.motion\tset_speed\t[0,\t0]\t\r\n")
    assert conn.readline_bytes() == b"id3 SUCCESS\n"
    conn.send("id4   simulation    list_robots   []  \r\n")
    assert conn.readline_bytes() == b'id4 SUCCESS ["robot"]\n'
    assert conn.call("id5", "robot.motion", "stop") == "id5 SUCCESS"


# -------------------------------------------------------------- bad inputs

MALFORMED = '"Malformed request! '
SYNTAX = '"Invalid request syntax: error while parsing the parameters: '
UNREG = '"The request {} has not been registered in Socket service manager"'
EXPECTED = '"Socket service manager: parameters expected for service {}! '
COUNT = '"Socket service manager: wrong # of parameters for service {}. '
TYPE = '"Socket service manager: wrong parameter type for service {}. '

# (bytes sent, answer expected: exact line, or prefix when it ends with "...")
BAD_INPUTS = [
    # fewer than two tokens (verified MORSE answers, §1.2 step 5)
    (b"lonely\n", 'lonely FAILED "Malformed request! "'),
    (b"\n", ' FAILED "Malformed request! "'),
    (b" \t  \r\n", ' FAILED "Malformed request! "'),
    # one token after the id: MORSE crashed (§1.2 step 7)
    (b"b1 simulation\n", "b1 FAILED " + MALFORMED + "..."),
    (b"b2 time \t \r\n", "b2 FAILED " + MALFORMED + "..."),
    # `id cancel extra` is not a cancel (verified, §1.2 step 6)
    (b"b3 cancel extra\n", "b3 FAILED " + UNREG.format("extra")),
    # non-list parameters: MORSE crashed on 5/true and unpacked the others (§8 item 8)
    (b"b4 robot.motion set_speed 5\n", "b4 FAILED " + SYNTAX + "<5>. ..."),
    (b"b5 robot.motion set_speed true\n", "b5 FAILED " + SYNTAX + "<true>. ..."),
    (b'b6 robot.motion set_speed {"v":1}\n', "b6 FAILED " + SYNTAX + '<{\\"v\\":1}>. ...'),
    (b'b7 robot.motion set_speed "ab"\n', "b7 FAILED " + SYNTAX + '<\\"ab\\">. ...'),
    (b'b8 robot.motion set_speed {"v": 1, "w": 2}\n', "b8 FAILED " + SYNTAX + "..."),
    # bad JSON and trailing junk (verified MORSE texts, §1.2 step 7)
    (b"b9 robot.motion set_speed (1, 2)\n",
     "b9 FAILED " + SYNTAX + '<(1, 2)>. Expecting value: line 1 column 1 (char 0)"'),
    (b"b10 robot.motion set_speed [1, 2] x\n",
     "b10 FAILED " + SYNTAX + '<[1, 2] x>. Extra data: line 1 column 8 (char 7)"'),
    (b"b11 robot.motion set_speed [1, 2\n", "b11 FAILED " + SYNTAX + "<[1, 2>. ..."),
    (b"b12 robot.motion set_speed [1 2]\n", "b12 FAILED " + SYNTAX + "<[1 2]>. ..."),
    (b"b13 robot.motion set_speed [" + b"[" * 5000 + b"]" * 5000 + b"]\n", "b13 FAILED ..."),
    # invalid UTF-8: MORSE crashed (§8 item 4)
    (b"b14 robot.motion set_speed [1, 2]\xff\n", "b14 FAILED ..."),
    (b'b15 robot.motion set_property ["ControlType", "\xc3\x28"]\n', "b15 FAILED ..."),
    (b"b16 robot.motion \xed\xa0\x80 []\n", "b16 FAILED ..."),
    # NUL bytes: not whitespace for Python, so MORSE kept them in the token
    # or failed to parse the JSON (json.loads('[1,\x00 2]'): "Expecting value")
    (b"b17 robot.motion set_speed [1,\x00 2]\n", "b17 FAILED " + SYNTAX + "..."),
    (b"b18 robot.motion set_speed \x00[1, 2]\n", "b18 FAILED " + SYNTAX + "..."),
    (b"b19 robot.motion set_\x00speed [1, 2]\n",
     'b19 FAILED "The request set_\\u0000speed has not been registered in Socket service manager"'),
    # a NUL after a real name must not match it (nor read past the name)
    (b"b43 robot.motion stop\x00junkjunkjunkjunkjunk []\n",
     'b43 FAILED "The request stop\\u0000junkjunkjunkjunkjunk has not been registered in Socket service manager"'),
    (b"b44 robot.motion\x00junkjunkjunkjunkjunkjunkjunkjunk stop\n", "b44 FAILED " + UNREG.format("stop")),
    (b"b45 time\x00zzzzzzzzzzzz now\n", "b45 FAILED " + UNREG.format("now")),
    # unknown components and services (§1.3); the name is quoted in full
    (b"b46 robot.motion " + b"s" * 300 + b"\n", "b46 FAILED " + UNREG.format("s" * 300)),
    (b"b20 robot.nope get_status\n", "b20 FAILED " + UNREG.format("get_status")),
    (b"b21 robot.motion nosuch []\n", "b21 FAILED " + UNREG.format("nosuch")),
    (b"b22 time nosuch\n", "b22 FAILED " + UNREG.format("nosuch")),
    (b"b23 robot get_properties\n", "b23 FAILED " + UNREG.format("get_properties")),
    (b"b24 robot.motion get_local_data\n", "b24 FAILED " + UNREG.format("get_local_data")),
    (b'b25 simulation get_stream_port ["robot.nope"]\n',
     'b25 FAILED "Stream unavailable for component robot.nope"'),
    # wrong arity (§1.3; pymorse needs the `wrong # of parameters` substring)
    (b"b26 robot.motion set_speed\n", "b26 FAILED " + EXPECTED.format("set_speed") + "..."),
    (b"b27 robot.motion set_speed []\n", "b27 FAILED " + EXPECTED.format("set_speed") + "..."),
    (b"b28 robot.motion set_speed [1]\n", "b28 FAILED " + COUNT.format("set_speed") + "..."),
    (b"b29 robot.motion set_speed [1, 2, 3]\n", "b29 FAILED " + COUNT.format("set_speed") + "..."),
    (b"b30 robot.motion set_speed [" + b"1, " * 3000 + b"1]\n",
     "b30 FAILED " + COUNT.format("set_speed") + "..."),
    (b"b31 time now [1]\n", "b31 FAILED " + COUNT.format("now") + "..."),
    (b"b32 time sleep\n", "b32 FAILED " + EXPECTED.format("sleep") + "..."),
    (b"b33 time sleep [1, 2]\n", "b33 FAILED " + COUNT.format("sleep") + "..."),
    # wrong types
    (b'b34 robot.motion set_speed ["a", 2]\n', "b34 FAILED " + TYPE.format("set_speed") + "..."),
    (b"b35 robot.motion set_speed [1, null]\n", "b35 FAILED " + TYPE.format("set_speed") + "..."),
    (b"b36 robot.motion set_speed [[1], 2]\n", "b36 FAILED " + TYPE.format("set_speed") + "..."),
    (b'b37 time sleep ["a"]\n', "b37 FAILED " + TYPE.format("sleep") + "..."),
    (b"b38 simulation get_stream_port [5]\n", "b38 FAILED " + TYPE.format("get_stream_port") + "..."),
    (b"b39 robot.motion set_speed [1e999, 0]\n", "b39 FAILED ..."),
    (b'b40 simulation set_log_level ["robot", "X"]\n', "b40 FAILED \"Unknown level: 'X'\""),
    (b'b41 robot.motion set_property ["NoSuchProp", 1]\n',
     'b41 FAILED "Property NoSuchProp does not exist for object robot.motion"'),
    (b'b42 simulation activate ["robot.nope"]\n', "b42 FAILED \"Component 'robot.nope' not found. Can't activate\""),
]


@pytest.mark.parametrize("sent,expected", BAD_INPUTS,
                         ids=[e.split(" ", 1)[0] or repr(s[:12]) for s, e in BAD_INPUTS])
def test_bad_input_answers_failed_and_server_carries_on(shared, sent, expected):
    c = shared.client()
    try:
        c.send(sent)
        raw = c.readline_bytes()
        line = raw.decode("utf-8")[:-1]  # every answer is valid UTF-8
        if expected.endswith("..."):
            assert line.startswith(expected[:-3]), line[:300]
        else:
            assert line == expected, line[:300]
        # the payload is one JSON string after exactly one space (pymorse needs it)
        rid, status, text = answer_parts(line)
        assert status == "FAILED" and isinstance(text, str)
        # nothing else was sent for that line, and this connection still works
        assert_alive_and_ticking(c)
    finally:
        c.close()


def test_bad_inputs_in_one_burst_are_all_answered_in_order(shared):
    c = shared.client()
    data = b"".join(s for s, _ in BAD_INPUTS) + b"last simulation list_robots\n"
    c.send(data)
    wrong = []
    for sent, expected in BAD_INPUTS:
        line = c.readline_bytes().decode("utf-8")[:-1]
        ok = line.startswith(expected[:-3]) if expected.endswith("...") else line == expected
        if not ok:
            wrong.append((sent[:60], line[:200]))
    assert c.readline() == 'last SUCCESS ["robot"]'
    assert_alive_and_ticking(c)
    assert wrong == [], "wrong answers (sent, answer): %r" % wrong


def test_nan_parameter_is_refused_as_infinity_is(conn):
    """json.loads reads NaN, as MORSE did: a NaN where a finite number is
    needed is the type error that Infinity gets, not a syntax error."""
    inf = conn.call("n1", "robot.motion", "set_speed", "[Infinity, 0]")
    nan = conn.call("n1", "robot.motion", "set_speed", "[NaN, 0]")
    assert inf.startswith("n1 FAILED " + TYPE.format("set_speed")), inf
    assert nan == inf, nan
    assert "(out of range)" in nan, nan
    nan = conn.call("n2", "simulation", "set_object_position", '["robot", [0, 0, NaN]]')
    assert nan.startswith("n2 FAILED " + TYPE.format("set_object_position")), nan
    assert_alive_and_ticking(conn)


def test_oversized_line_fails_and_closes_only_that_connection(shared):
    """A line over 64 KiB: FAILED, then that connection closes; another
    client keeps being answered (Redis's inline limit, conventions.md)."""
    other = shared.client()
    assert other.call_ok("o1", "simulation", "list_robots") == ["robot"]
    # without a newline: the limit is checked before the delimiter arrives
    big = shared.client()
    big.send(b"big1 robot.motion set_speed [" + b"1," * 40000)
    line = big.readline()
    assert line.startswith('big1 FAILED "Malformed request!'), line[:200]
    assert big.wait_eof(3), "the connection with the oversized line stayed open"
    assert other.call_ok("o2", "simulation", "list_robots") == ["robot"]
    # with a newline, in one send, followed by a request that must not run
    big2 = shared.client()
    try:
        big2.send(b"big2 robot.motion set_speed [" + b"1," * 40000 + b"1]\nnext time now\n")
    except (ConnectionResetError, BrokenPipeError):
        pass
    line = big2.readline()
    assert line.startswith('big2 FAILED "Malformed request!'), line[:200]
    assert big2.wait_eof(3)
    assert big2.buf == b"", f"answered after the oversized line: {big2.buf[:200]!r}"
    assert other.call_ok("o3", "simulation", "list_robots") == ["robot"]
    assert_alive_and_ticking(other)
    shared.wait_log(r"over 65536 bytes")


def test_line_just_under_the_limit_is_served(shared):
    c = shared.client()
    pad = " " * (65536 - 200)
    c.send(f"under robot.motion set_speed [0,{pad}0]\n")
    assert c.readline() == "under SUCCESS"


# ------------------------------------------------------------ async + cancel

def test_sleep_answers_after_exactly_the_sim_time(start_server):
    """`time sleep [0.5]` at 60 Hz fires on the 30th tick (alarm - now <
    half a tick, reference §3.4), answering a bare `<id> SUCCESS`."""
    srv = start_server(args=SRV_ARGS, sync=True)
    sync = srv.lockstep()
    c = srv.client()
    t0 = c.call_ok("t0", "time", "now")
    c.send("s1 time sleep [0.5]\n")
    c.expect_silence(0.2)  # no immediate answer, and no tick without triggers
    sync.step(29)
    c.expect_silence(0.2)
    tick, t = sync.step(1)
    assert c.readline_bytes(2) == b"s1 SUCCESS\n"
    assert abs(t - t0 - 0.5) < 1e-9
    assert abs(c.call_ok("t1", "time", "now") - (t0 + 0.5)) < 1e-9


def test_sleep_in_realtime(shared):
    c = shared.client()
    t0 = c.call_ok("r0", "time", "now")
    c.send("r1 time sleep [0.3]\n")
    assert c.readline_bytes(3) == b"r1 SUCCESS\n"
    t1 = c.call_ok("r2", "time", "now")
    assert 0.3 - 1 / 120 <= t1 - t0 <= 0.3 + 0.1, (t0, t1)


def test_cancel_answers_preempted_and_nothing_else(shared):
    c = shared.client()
    c.send("k1 time sleep [100]\n")
    c.expect_silence(0.1)
    c.send("k1 cancel\n")
    assert c.readline_bytes(2) == b"k1 PREEMPTED\n"
    # no answer to the cancel itself, none to a second cancel or an unknown id
    c.send("k1 cancel\nnobody cancel\n  k9   cancel  \r\n")
    c.expect_silence(0.3)
    assert c.call("k2", "simulation", "list_robots") == 'k2 SUCCESS ["robot"]'
    # the sleep slot is free again
    c.send("k3 time sleep [0.05]\n")
    assert c.readline_bytes(2) == b"k3 SUCCESS\n"


def test_cancel_is_keyed_on_the_connection(shared):
    """morsim keys cancel on (connection, id) (reference §8 item 9)."""
    a, b = shared.client(), shared.client()
    a.send("same time sleep [0.6]\n")
    a.expect_silence(0.1)
    b.send("same cancel\n")
    b.expect_silence(0.1)
    assert a.readline_bytes(3) == b"same SUCCESS\n"


def test_second_sleep_on_a_connection_fails_another_connection_works(shared):
    a, b = shared.client(), shared.client()
    a.send("a1 time sleep [0.8]\n")
    a.expect_silence(0.1)
    a.send("a2 time sleep [0.1]\n")
    assert a.readline_bytes() == \
        b'a2 FAILED "A service (sleep) is already running. I do not know what to do."\n'
    b.send("b1 time sleep [0.1]\n")
    assert b.readline_bytes(2) == b"b1 SUCCESS\n"
    # sync requests are still answered while a1 runs
    assert a.call("a3", "simulation", "list_robots") == 'a3 SUCCESS ["robot"]'
    assert a.readline_bytes(3) == b"a1 SUCCESS\n"


def test_client_gone_with_a_pending_sleep(shared):
    a = shared.client()
    a.send("g1 time sleep [0.1]\n")
    a.close()
    time.sleep(0.3)  # the alarm fires with nobody to answer
    c = shared.client()
    assert_alive_and_ticking(c)


# --------------------------------------------------------------- many clients

def rss_kib(pid):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    raise AssertionError("no VmRSS")


def test_pipelining_client_that_never_reads_is_paused_and_loses_nothing(start_server):
    """A client that pipelines requests and never reads its answers must not
    block the loop or other clients, nor make the server hold its answers:
    the server stops reading it (backpressure) while answers are queued, and
    once it reads it gets every answer, in order."""
    srv = start_server(args=SRV_ARGS)
    other = srv.client()
    hog = srv.client(rcvbuf=4096)
    rss0 = rss_kib(srv.proc.pid)
    # ~700 bytes per answer: about 21 MB of answers
    n = 30000
    flood = b"".join(b"p%d simulation details\n" % i for i in range(n))
    result = {}

    def pump():
        try:
            hog.sock.settimeout(60)
            hog.sock.sendall(flood)
            result["sent"] = True
        except OSError as e:
            result["sent"] = repr(e)

    th = threading.Thread(target=pump, daemon=True)
    th.start()
    t_first = other.call_ok("o0", "time", "now")
    worst = 0.0
    for i in range(15):
        t = time.monotonic()
        assert other.call("o%d" % (i + 1), "simulation", "list_robots") == f'o{i + 1} SUCCESS ["robot"]'
        worst = max(worst, time.monotonic() - t)
        time.sleep(0.03)
    assert worst < 0.5, f"another client waited {worst:.3f}s for an answer"
    rss = rss_kib(srv.proc.pid)
    assert rss - rss0 < 64 * 1024, f"the server grew from {rss0} to {rss} KiB for a client that does not read"
    # Now it reads: every answer arrives, in order, and its sender finishes.
    for i in range(n):
        line = hog.readline(20)
        assert line.startswith(f"p{i} SUCCESS "), (i, line[:80])
    th.join(20)
    assert result.get("sent") is True, result
    assert other.call_ok("olast", "time", "now") > t_first
    assert_alive_and_ticking(other)


def test_sixty_clients_at_once(shared):
    clients = [shared.client() for _ in range(60)]
    try:
        for i, c in enumerate(clients):
            c.send(f"m{i} simulation get_stream_port [\"robot.pose\"]\nn{i} time now\n")
        ports = set()
        for i, c in enumerate(clients):
            rid, status, port = answer_parts(c.readline(5))
            assert (rid, status) == (f"m{i}", "SUCCESS")
            ports.add(port)
            rid, status, now = answer_parts(c.readline(5))
            assert (rid, status) == (f"n{i}", "SUCCESS") and isinstance(now, float)
        assert ports == {shared.stream_ports["robot.pose"]}
    finally:
        for c in clients:
            c.close()


# ------------------------------------------------------------------- exiting

def test_quit_answers_then_exits_0(start_server):
    srv = start_server(args=SRV_ARGS)
    bystander = srv.client()
    assert bystander.call_ok("x", "time", "now") is not None
    c = srv.client()
    c.send("q1 simulation quit\n")
    assert c.readline_bytes() == b"q1 SUCCESS\n"
    srv.expect_exit = True
    assert c.wait_eof(5), "the connection stayed open after quit"
    assert srv.wait_exit(5) == 0
    assert bystander.wait_eof(2)
    assert "quit requested" in srv.log()
    # teardown checks the log for alarming lines


def test_quit_with_other_requests_in_the_same_segment(start_server):
    srv = start_server(args=SRV_ARGS)
    c = srv.client()
    c.send("q0 simulation list_robots\nq1 simulation quit\n")
    assert c.readline_bytes() == b'q0 SUCCESS ["robot"]\n'
    assert c.readline_bytes() == b"q1 SUCCESS\n"
    srv.expect_exit = True
    assert srv.wait_exit(5) == 0


def test_sigterm_exits_0_cleanly(start_server):
    srv = start_server(args=SRV_ARGS)
    c = srv.client()
    c.send("z1 time sleep [100]\n")
    assert c.call_ok("z2", "time", "now") is not None
    assert srv.terminate() == 0
    assert c.wait_eof(2)
    assert "stopped by signal" in srv.log()


def test_sigint_exits_0_cleanly(start_server):
    srv = start_server(args=SRV_ARGS)
    assert srv.client().call_ok("i", "time", "now") is not None
    srv.expect_exit = True
    srv.proc.send_signal(signal.SIGINT)
    assert srv.wait_exit(5) == 0
    assert "stopped by signal" in srv.log()


def test_quit_while_the_world_waits_for_a_sync_trigger(start_server):
    srv = start_server(args=SRV_ARGS, sync=True)
    sync = srv.lockstep()
    c = srv.client()
    c.send("q simulation quit\n")
    assert c.readline_bytes() == b"q SUCCESS\n"
    srv.expect_exit = True
    assert srv.wait_exit(5) == 0
    assert sync.wait_eof(2)


# ----------------------------------------------------------- odds and ends

def test_invalid_utf8_ids_get_valid_utf8_answers(conn):
    for sent in (b"\xff\n", b"\xff robot.motion stop\n", b"id\xc3 time now\n",
                 b"\xed\xa0\x80 simulation list_robots []\n"):
        conn.send(sent)
        line = conn.readline_bytes().decode("utf-8")  # raises on invalid UTF-8
        assert line.count("\n") == 1
        rid, status, text = answer_parts(line[:-1])
        assert status == "FAILED" and text.startswith("Malformed request!"), line


def test_half_closed_client_still_gets_its_answers(shared):
    c = shared.client()
    c.send("h1 simulation list_robots\nh2 robot.motion nosuch\n")
    c.sock.shutdown(socket.SHUT_WR)
    assert c.readline() == 'h1 SUCCESS ["robot"]'
    assert c.readline().startswith('h2 FAILED "The request nosuch')
    assert c.wait_eof(3)


def test_time_mode_scale_and_statistics_realtime(start_server):
    srv = start_server(args=SRV_ARGS)
    c = srv.client()
    assert c.call_ok("m", "time", "mode") == "Best Effort"
    st = c.call_ok("s", "time", "statistics")
    assert set(st) == {"mean_time", "variance_time", "mean_frame_by_sec", "variance_frame_by_sec",
                       "real_time_factor"}
    assert c.call("x", "time", "set_time_scale", [2]) == "x SUCCESS true"
    t0, w0 = c.call_ok("a", "time", "now"), time.monotonic()
    time.sleep(0.6)
    t1, w1 = c.call_ok("b", "time", "now"), time.monotonic()
    rate = (t1 - t0) / (w1 - w0)
    assert 1.2 < rate < 2.3, f"{rate} simulated seconds per real second at scale 2"
    assert c.call("y", "time", "set_time_scale", [0]).startswith('y FAILED "')


def test_time_mode_and_statistics_fast(start_server):
    srv = start_server(args=SRV_ARGS + ["--fast"], sync=True)
    srv.lockstep()  # holds the world: no busy loop on a shared machine
    c = srv.client()
    assert c.call_ok("m", "time", "mode") == "Fixed Simulation Step"
    st = c.call_ok("s", "time", "statistics")
    assert set(st) == {"mean_time", "variance_time", "diff_real_time", "real_time_factor"}


def test_busy_service_port_moves_to_the_next_one(start_server):
    """reference §1.1: bind() failing adds 1 to the port and tries again."""
    first = free_block(3)
    blocker = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    try:
        blocker.bind((HOST, first))
        blocker.listen(1)
        srv = start_server(args=SRV_ARGS + ["--port", str(first)])
        assert srv.service_port == first + 1
        assert srv.client().call_ok("p", "simulation", "list_robots") == ["robot"]
    finally:
        blocker.close()


def test_every_service_port_busy_fails_at_start(server_binary, tmp_path):
    first = free_block(11)
    p, m = free_ports(2)
    blockers = []
    try:
        for port in range(first, first + 11):
            s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
            s.bind((HOST, port))
            s.listen(1)
            blockers.append(s)
        path = tmp_path / "scene.json"
        path.write_text(json.dumps(default_scene(p, m)))
        r = subprocess.run([server_binary, "--bind", HOST, "--port", str(first), "--scene", str(path)],
                           stdin=subprocess.DEVNULL, capture_output=True, timeout=10)
        assert r.returncode != 0
        assert b"Couldn't bind the socket server! Port busy?" in r.stderr, r.stderr
    finally:
        for s in blockers:
            s.close()
