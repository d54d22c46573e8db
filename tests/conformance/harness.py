"""Runs the corpus against MORSE's code (oracle.py) and morsim-server, and
compares the answers byte for byte.

    python3 tests/conformance/harness.py [--server PATH] [-v]

prints every case that differs and a summary. test_conformance.py runs the
same thing under pytest and checks the differences against ledger.py.

Each case runs on a fresh connection to each server: its bytes are sent,
the answers of the ids it awaits are read (async ones), then a sentinel
request `zz simulation list_robots` marks the end of what the case caused;
the sentinel's own answer is not part of the transcript. A connection the
oracle closes because MORSE would have exited ends the transcript with
MORSE's `!MORSE-CRASHED ...` line; then both servers start afresh (MORSE
would have been restarted, from the scene). Cases run one at a time, in corpus
order, on the same two servers (each case on both at once): a case that changes the scene (set_speed,
deactivate, ...) is followed by one that restores it.
"""

import argparse
import concurrent.futures
import copy
import importlib.util
import json
import os
import re
import select
import signal
import socket
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
HOST = "127.0.0.1"
SENTINEL = b"zz simulation list_robots\n"
CRASH = b"!MORSE-CRASHED"


def _integration_support():
    """tests/integration/conftest.py's server and port helpers, imported
    under another name (it is not this directory's conftest)."""
    name = "morsim_integration_support"
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(
        name, os.path.join(REPO, "tests", "integration", "conftest.py"))
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    return mod


support = _integration_support()
free_ports = support.free_ports


def load_scene():
    with open(os.path.join(HERE, "scene.json")) as f:
        return json.load(f)


def streamed(scene):
    return sorted(c["name"] for r in scene["robots"] for c in r["components"]
                  if c.get("stream") is not None)


class Oracle:
    """oracle.py in a subprocess, on free ports."""

    def __init__(self, workdir, scene, wait=True, standby=False):
        """Started on its own free ports. A spare (standby=True, wait=False) is
        only spawned: it gets ready and listens but does not tick until
        activate() (so it is a fresh MORSE whenever a crash needs one)."""
        self.workdir = workdir
        names = streamed(scene)
        # the oracle takes consecutive stream ports: find a free run
        for _ in range(50):
            port, base = free_ports(2)
            if all(support.is_free(base + i) for i in range(len(names))) and \
                    port not in range(base, base + len(names)) and base + len(names) < 60000:
                break
        self.service_port = port
        self.stream_ports = {n: base + i for i, n in enumerate(names)}
        self.base = base
        self.scene_path = os.path.join(workdir, "oracle-scene.json")
        if not os.path.exists(self.scene_path):  # spares read it meanwhile
            with open(self.scene_path + ".tmp", "w") as f:
                json.dump(scene, f)
            os.replace(self.scene_path + ".tmp", self.scene_path)
        self.standby = standby
        self.spawn()
        if wait:
            self.wait_ready()

    _starts = 0

    def activate(self):
        self.wait_ready()
        self.proc.send_signal(signal.SIGUSR1)
        time.sleep(0.1)  # a few ticks, as a restarted MORSE had run before a client came

    def start(self):
        """A fresh MORSE (also after a crash: MORSE exited, the user restarts it)."""
        self.spawn()
        self.wait_ready()

    def spawn(self):
        Oracle._starts += 1
        self.log_path = os.path.join(self.workdir, f"oracle-{Oracle._starts}.stderr")
        self.err = open(self.log_path, "wb")
        env = dict(os.environ, PYTHONDONTWRITEBYTECODE="1")
        self.proc = subprocess.Popen(
            [sys.executable, "-S", "-W", "ignore::SyntaxWarning", os.path.join(HERE, "oracle.py"),
             "--scene", self.scene_path, "--port", str(self.service_port),
             "--stream-base", str(self.base)] + (["--standby"] if self.standby else []),
            stdin=subprocess.DEVNULL, stdout=self.err, stderr=self.err, env=env)

    def wait_ready(self):
        deadline = time.monotonic() + 15
        while not re.search(r"now listening on port \d+", self.log()):
            if self.proc.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError("the oracle did not start:\n" + self.log())
            time.sleep(0.02)
        # MORSE moves up to the next port when the one asked for was taken
        # meanwhile (a test running alongside): use the ports it says.
        while True:
            log = self.log()
            ports = dict(re.findall(r"stream (\S+) on port (\d+)", log))
            if len(ports) >= len(self.stream_ports) or self.proc.poll() is not None:
                break
            time.sleep(0.02)
        self.service_port = int(re.search(r"now listening on port (\d+)", log).group(1))
        for name, port in ports.items():
            self.stream_ports[name] = int(port)

    def crash_text(self):
        found = re.findall(r"MORSE crashed: (.*)", self.log())
        return (found[-1] if found else "(no crash logged)").encode("utf-8", "replace")

    def log(self):
        with open(self.log_path, "rb") as f:
            return f.read().decode("utf-8", "replace")

    def stop(self):
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(5)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(5)
        self.err.close()


_morsim_starts = 0


def start_morsim(binary, workdir, scene):
    scene = copy.deepcopy(scene)
    ports = free_ports(len(streamed(scene)))
    for r in scene["robots"]:
        for c in r["components"]:
            if c.get("stream") is not None:
                c["stream"] = {"port": ports.pop()}
    global _morsim_starts
    _morsim_starts += 1
    srv = support.Server(binary, workdir, scene, name=f"morsim-{_morsim_starts}", log_level="info")
    return srv.start()


def _id_of(line):
    return line.split(b" ", 1)[0]


def run_case(port, case, timeout=3.0, streams=None):
    """The transcript (a list of answer lines, bytes, newline stripped).
    A ("write", stream, bytes) step writes to a component's input stream
    (`streams`: name -> port), on a connection kept open to the case's end."""
    sock = socket.create_connection((HOST, port), timeout=timeout)
    writers = {}
    sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    buf = b""
    lines = []
    eof = False

    def read_until(pred):
        nonlocal buf, eof
        deadline = time.monotonic() + timeout
        while True:
            while b"\n" in buf:
                line, _, buf = buf.partition(b"\n")
                lines.append(line.rstrip(b"\r"))
                if line.startswith(CRASH):
                    eof = True
                    return
                if pred(line):
                    return
            left = deadline - time.monotonic()
            if eof or left <= 0:
                if buf:
                    lines.append(buf + b"<no newline>")
                    buf = b""
                if not eof:
                    lines.append(b"<timeout>")
                return
            sock.settimeout(left)
            try:
                chunk = sock.recv(65536)
            except socket.timeout:
                continue
            except (ConnectionResetError, BrokenPipeError):
                chunk = b""
            if not chunk:
                eof = True
                lines.append(b"<closed>")
            buf += chunk

    def send(data):
        try:
            sock.sendall(data)
            return True
        except OSError:  # the peer is gone: read what it said before
            read_until(lambda line: False)
            return False

    try:
        for step in case["steps"]:
            kind, arg = step
            if eof:
                break
            if kind == "send":
                if not send(arg):
                    break
            elif kind == "pause":
                time.sleep(arg)
            elif kind == "write":
                name, data = arg
                if name not in writers:
                    writers[name] = socket.create_connection((HOST, streams[name]), timeout=timeout)
                writers[name].sendall(data)
            elif kind == "await":
                want = arg.encode()
                read_until(lambda line: _id_of(line) == want)
        if not eof:
            # The case's bytes in their own read (MORSE: one recv a tick), and
            # read before the sentinel is sent: once something answered them
            # (or 0.3 s passed: some requests answer nothing), so that what
            # they do in the next tick (a component choking on a value: MORSE
            # crashes) comes before the sentinel's answer even on a loaded machine.
            if case["steps"] and case["steps"][-1][0] == "send" and not buf:
                select.select([sock], [], [], 0.3)
            time.sleep(0.02)  # a few ticks: MORSE skips a tick now and then (periodic_call)
            if send(SENTINEL):
                read_until(lambda line: line.startswith(b"zz "))
            if lines and lines[-1].startswith(b"zz "):
                lines.pop()
    finally:
        sock.close()
        for w in writers.values():
            w.close()
    return lines


TIMESTAMP = re.compile(rb'"timestamp": (?:-?\d+\.?\d*(?:[eE][+-]?\d+)?)')
NUMBER = re.compile(rb"-?(?:\d+\.?\d*(?:[eE][+-]?\d+)?|Infinity)|NaN")


def _rounded(m):
    """A number to 2 decimals (physics noise of a resting robot is far below)."""
    try:
        text = b"%.2f" % float(m.group(0))
    except ValueError:
        return m.group(0)
    return b"0.00" if text == b"-0.00" else text


def mask(lines, how, ports):
    """Masks what cannot be the same on both servers (documented per case)."""
    out = []
    for line in lines:
        for name, port in ports.items():
            line = re.sub(rb"\b%d\b" % port, b"<port " + name.encode() + b">", line)
        if how == "data":  # a sensor at rest: its timestamp masked, the rest rounded
            line = TIMESTAMP.sub(b'"timestamp": #', line)
            how_line = "round"
        else:
            how_line = how
        if how_line == "round":
            head, sep, payload = line.partition(b" ")
            st, sep2, rest = payload.partition(b" ")
            line = head + sep + st + sep2 + NUMBER.sub(_rounded, rest)
        elif how_line == "all-numbers":
            line = NUMBER.sub(b"#", line)
        elif how_line == "numbers":
            head, sep, payload = line.partition(b" ")
            st, sep2, rest = payload.partition(b" ")
            line = head + sep + st + sep2 + NUMBER.sub(b"#", rest)
        out.append(line)
    return out


def read_stream_line(port, timeout=3.0):
    sock = socket.create_connection((HOST, port), timeout=timeout)
    try:
        buf = b""
        deadline = time.monotonic() + timeout
        while b"\n" not in buf and time.monotonic() < deadline:
            chunk = sock.recv(65536)
            if not chunk:
                break
            buf += chunk
        return buf.partition(b"\n")[0]
    finally:
        sock.close()


class Outcome:
    def __init__(self, case, morse, morsim):
        self.case = case
        self.morse = morse
        self.morsim = morsim

    @property
    def same(self):
        return self.morse == self.morsim

    @property
    def morse_crashed(self):
        return any(line.startswith(CRASH) for line in self.morse)


def _stop(srv, problems):
    """Stops a morsim-server; what went wrong with it (a crash, a sanitizer
    report, a bad exit) goes to `problems`."""
    problem = srv.stop()
    if problem:
        problems.append(f"{srv.name}: {problem}\n{srv.log()[-2000:]}")


def run_corpus(binary, workdir, cases=None, log=None, problems=None):
    """Outcomes of the corpus; morsim-server's own trouble goes to `problems`."""
    problems = [] if problems is None else problems
    import corpus
    scene = load_scene()
    cases = corpus.CASES if cases is None else cases
    oracle = Oracle(workdir, scene)
    # fresh MORSEs, ready to take over when one crashes (crashes come in runs)
    spares = [Oracle(workdir, scene, wait=False, standby=True) for _ in range(3)]
    morsim = None
    outcomes = []
    pool = concurrent.futures.ThreadPoolExecutor(1)
    try:
        morsim = start_morsim(binary, workdir, scene)
        for case in cases:
            if oracle.proc.poll() is not None and outcomes:
                # MORSE crashed after the last case's answers (a component
                # choking on a value some ticks later): that case crashed it
                last = outcomes[-1]
                last.morse.append(CRASH + b" (after the answers) " + oracle.crash_text())
                oracle.err.close()
                oracle = spares.pop(0)
                oracle.activate()
                spares.append(Oracle(workdir, scene, wait=False, standby=True))
                _stop(morsim, problems)
                morsim = start_morsim(binary, workdir, scene)
            if case.get("stream"):
                name = case["stream"]
                a = [read_stream_line(oracle.stream_ports[name])]
                b = [read_stream_line(morsim.stream_ports[name])]
            else:
                if case.get("quits"):
                    morsim.expect_exit = True
                # both at once: the servers are independent (halves the wall time)
                fa = pool.submit(run_case, oracle.service_port, case, streams=oracle.stream_ports)
                b = run_case(morsim.service_port, case, streams=morsim.stream_ports)
                a = fa.result()
            a = mask(a, case.get("mask"), oracle.stream_ports)
            b = mask(b, case.get("mask"), morsim.stream_ports)
            outcomes.append(Outcome(case, a, b))
            if outcomes[-1].morse_crashed:
                # MORSE exited: the user starts it again, from the scene. So
                # does the comparison, for both, or their states part ways.
                oracle.proc.wait(10)  # it exits after saying so
                oracle.err.close()
                oracle = spares.pop(0)
                oracle.activate()
                spares.append(Oracle(workdir, scene, wait=False, standby=True))
                _stop(morsim, problems)
                morsim = start_morsim(binary, workdir, scene)
            if log:
                log(outcomes[-1])
    finally:
        pool.shutdown()
        if morsim is not None:
            _stop(morsim, problems)
        oracle.stop()
        for spare in spares:
            spare.stop()
    return outcomes


def main():
    sys.path.insert(0, HERE)
    ap = argparse.ArgumentParser()
    ap.add_argument("--server", default=support.server_path())
    ap.add_argument("-v", action="store_true", help="print identical cases too")
    ap.add_argument("-k", default=None, help="only cases whose id contains this")
    args = ap.parse_args()
    import corpus
    import tempfile
    cases = [c for c in corpus.CASES if not args.k or args.k in c["id"]]
    with tempfile.TemporaryDirectory() as d:
        outs = run_corpus(args.server, d, cases)
    for o in outs:
        if o.same and not args.v:
            continue
        print(("SAME " if o.same else "DIFF ") + o.case["id"])
        print("   sent  ", b"".join(a for k, a in o.case["steps"] if k == "send")[:300])
        for line in o.morse:
            print("   MORSE ", line[:400])
        for line in o.morsim:
            print("   morsim", line[:400])
    same = sum(o.same for o in outs)
    print(f"{len(outs)} cases: {same} identical, {len(outs) - same} differ "
          f"({sum(o.morse_crashed for o in outs)} where MORSE crashed)")


if __name__ == "__main__":
    main()
