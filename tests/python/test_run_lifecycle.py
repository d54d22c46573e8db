"""How ``morsim run`` ends when the script or the user does not cooperate:
a signal during a script that never returns, a script that leaves a
non-daemon thread behind, a second signal. Each run is a real subprocess
with a small script, on a free service port (--port 0), and every wait is
bounded. The statuses are the documented ones (doc/python.md, `morsim run`):
143 for a SIGTERM before the world is served, 130 for a second signal, 0 once
the world has stopped, whatever threads the script left."""

import signal
import socket
import time

# A script that announces itself, then never returns.
LOOPS_FOREVER = (
    "print('SCRIPT RUNNING', flush=True)\n"
    "while True:\n"
    "    pass\n")

# A script that swallows the first interruption and keeps going, so that
# the next signal is really a second one.
SWALLOWS_INTERRUPTS = (
    "import time\n"
    "announced = False\n"
    "while True:\n"
    "    try:\n"
    "        if not announced:\n"
    "            announced = True\n"
    "            print('SCRIPT RUNNING', flush=True)\n"
    "        time.sleep(3600)\n"
    "    except BaseException as e:\n"
    "        print('SWALLOWED', type(e).__name__, flush=True)\n")

# A valid scene whose script also starts a thread that never ends.
LEAVES_A_THREAD = (
    "import threading\n"
    "from morsim.builder import *\n"
    "robot = ATRV()\n"
    "env = Environment('empty')\n"
    "threading.Thread(target=threading.Event().wait, name='stuck-worker').start()\n")


def script(tmp_path, text):
    p = tmp_path / "scene.py"
    p.write_text(text)
    return str(p)


def error_lines(lines):
    return [l for l in lines if "[ERROR][MORSE]" in l]


def rpc(port, line, timeout=10.0):
    with socket.create_connection(("127.0.0.1", port), timeout=timeout) as s:
        s.sendall(line.encode() + b"\n")
        buf = b""
        while not buf.endswith(b"\n"):
            data = s.recv(4096)
            if not data:
                break
            buf += data
        return buf.decode()


def test_sigterm_during_a_script_that_never_returns(morsim_run, tmp_path):
    p = morsim_run(script(tmp_path, LOOPS_FOREVER), ["--port", "0"])
    p.wait_for(r"^SCRIPT RUNNING$")
    p.proc.send_signal(signal.SIGTERM)
    rc = p.wait(10)
    out, err = p.output()
    assert rc == 128 + signal.SIGTERM, (rc, out, err[-10:])
    errors = error_lines(out)
    assert len(errors) == 1 and "SIGTERM" in errors[0], out
    assert "SCENE INITIALIZED" not in out


def test_second_sigint_exits_at_once_with_130(morsim_run, tmp_path):
    p = morsim_run(script(tmp_path, SWALLOWS_INTERRUPTS), ["--port", "0"])
    p.wait_for(r"^SCRIPT RUNNING$")
    p.proc.send_signal(signal.SIGINT)
    p.wait_for(r"^SWALLOWED ")  # the first one was delivered, and ignored
    p.proc.send_signal(signal.SIGINT)
    rc = p.wait(10)
    out, err = p.output()
    assert rc == 130, (rc, out, err[-10:])
    errors = error_lines(out)
    assert len(errors) == 1 and "second signal (SIGINT)" in errors[0], out


def test_two_quick_sigints_give_130_and_one_error_line(morsim_run, tmp_path):
    """Back to back: the second may come while the first is being reported."""
    p = morsim_run(script(tmp_path, LOOPS_FOREVER), ["--port", "0"])
    p.wait_for(r"^SCRIPT RUNNING$")
    p.proc.send_signal(signal.SIGINT)
    p.proc.send_signal(signal.SIGINT)
    rc = p.wait(10)
    out, err = p.output()
    assert rc == 130, (rc, out, err[-10:])
    assert len(error_lines(out)) == 1, out


def test_a_leftover_thread_does_not_keep_the_process_alive(morsim_run, tmp_path):
    p = morsim_run(script(tmp_path, LEAVES_A_THREAD), ["--port", "0"])
    ports = p.started(timeout=60)
    assert rpc(ports["service"], "1 simulation quit") == "1 SUCCESS\n"
    p.wait_for(r"^EXITING SIMULATION$", 10)
    t0 = time.monotonic()
    rc = p.wait(15)
    out, err = p.output()
    assert rc == 0, (rc, out, err[-10:])
    assert time.monotonic() - t0 < 15
    warnings = [l for l in err if "WARNING" in l and "'stuck-worker'" in l]
    assert len(warnings) == 1, err[-10:]
    assert not error_lines(out + err), (out, err[-10:])


def test_sigterm_while_serving_with_a_leftover_thread(morsim_run, tmp_path):
    p = morsim_run(script(tmp_path, LEAVES_A_THREAD), ["--port", "0"])
    p.started(timeout=60)
    p.proc.send_signal(signal.SIGTERM)
    rc = p.wait(15)
    out, err = p.output()
    assert rc == 0, (rc, out, err[-10:])
    assert out[-1] == "EXITING SIMULATION", out
    assert any("'stuck-worker'" in l for l in err), err[-10:]
    assert not error_lines(out), out
