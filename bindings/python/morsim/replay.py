"""``morsim replay FILE.mcap``: a recording (``--record``, doc/recording.md)
played back.

Without a simulator: the recorded sensor streams are served on their
recorded ports at the recorded pace (simulated time, times ``--speed``), and
the service port answers every request the recording answered (matched on
component, service and parameters; the answer keeps the asker's id).

``--resimulate``: the recorded scene and seed are loaded into a library
world, stepped by hand, fed the recorded inputs (actuator stream lines and
service requests) at their recorded ticks, and every output line (sensor
stream lines and service answers) is checked to be byte-identical to the
recorded one; the first difference is reported (exit status 1).

The files are read with the ``mcap`` package from PyPI (imported only here,
when a replay runs). A file cut short (a crash) is read up to its last
complete chunk.
"""

import argparse
import asyncio
import collections
import json
import os
import sys
import tempfile
import time

SERVICE_REQUEST = "/morsim/service/request"
SERVICE_ANSWER = "/morsim/service/answer"
LOG = "/morsim/log"
FED_CONN = 1 << 63

EXIT_OK = 0
EXIT_DIFFERENT = 1
EXIT_ERROR = 2


class ReplayError(Exception):
    pass


def _mcap():
    try:
        from mcap.stream_reader import StreamReader
        from mcap import records
    except ImportError:
        raise ReplayError("reading MCAP files needs the `mcap` package from PyPI "
                          "(pip install mcap); Debian 12 does not package it")
    return StreamReader, records


class Recording:
    """Everything in a recording, in file order (MCAP stream reading: a
    file without its summary, cut short, is read up to its last whole
    record)."""

    def __init__(self, path):
        StreamReader, records = _mcap()
        self.path = path
        self.schemas = {}
        self.channels = {}  # id -> records.Channel
        self.messages = []  # (channel id, tick, log_time ns, data bytes)
        self.attachments = collections.OrderedDict()  # name -> bytes
        self.metadata = {}  # name -> dict
        self.complete = False
        self.truncated = None
        with open(path, "rb") as f:
            reader = StreamReader(f, skip_magic=False)
            try:
                for r in reader.records:
                    if isinstance(r, records.Schema):
                        self.schemas[r.id] = r
                    elif isinstance(r, records.Channel):
                        self.channels[r.id] = r
                    elif isinstance(r, records.Message):
                        self.messages.append((r.channel_id, r.sequence, r.log_time, r.data))
                    elif isinstance(r, records.Attachment):
                        self.attachments[r.name] = r.data
                    elif isinstance(r, records.Metadata):
                        self.metadata[r.name] = dict(r.metadata)
                    elif isinstance(r, records.Footer):
                        self.complete = True
            except Exception as e:  # cut short: keep what was whole
                self.truncated = "%s: %s" % (type(e).__name__, e)
        self.info = self.metadata.get("morsim", {})
        if not self.info and not self.messages:
            raise ReplayError("%s: not a morsim recording (no morsim metadata, no messages)" % path)
        self.by_topic = {c.topic: c for c in self.channels.values()}

    def topic(self, channel_id):
        return self.channels[channel_id].topic

    def streams(self, direction=None):
        """Stream channels (component topics), optionally of one direction."""
        out = []
        for c in self.channels.values():
            if "component" in c.metadata and (direction is None or c.metadata.get("direction") == direction):
                out.append(c)
        return out

    def duration(self):
        return (self.messages[-1][2] - self.messages[0][2]) * 1e-9 if self.messages else 0.0

    def scenes(self):
        names = [n for n in self.attachments if n == "scene.json" or
                 (n.startswith("scene-") and n.endswith(".json"))]
        names.sort(key=lambda n: 1 if n == "scene.json" else int(n[6:-5]))
        return [self.attachments[n] for n in names]


def _service_line(data):
    d = json.loads(data)
    return int(d["conn"]), d["line"]


def _split_request(line):
    parts = line.strip().split(None, 3)
    rid = parts[0] if parts else ""
    key = tuple(parts[1:3])
    params = parts[3].strip() if len(parts) > 3 else ""
    try:
        value = json.loads(params) if params else None
        # No parameters and an empty list are the same call (MORSE's `[]`).
        params = "" if value in (None, []) else json.dumps(value, sort_keys=True)
    except ValueError:
        pass
    return rid, key + (params,)


class _Progress:
    """One status line on a terminal (stdout a tty only)."""

    def __init__(self, total_s, label):
        self.tty = sys.stdout.isatty()
        self.total = total_s
        self.label = label
        self.last = 0.0
        self.t0 = time.monotonic()

    def show(self, sim_s, force=False):
        if not self.tty:
            return
        now = time.monotonic()
        if not force and now - self.last < 0.2:
            return
        self.last = now
        wall = now - self.t0
        rtf = sim_s / wall if wall > 0 else 0.0
        pct = 100.0 * sim_s / self.total if self.total > 0 else 100.0
        sys.stdout.write("\r%s %7.2f / %.2f s (%3.0f%%)  real-time factor %.2f " %
                         (self.label, sim_s, self.total, pct, rtf))
        sys.stdout.flush()

    def done(self):
        if self.tty:
            sys.stdout.write("\n")
            sys.stdout.flush()


# ------------------------------------------------------------ serving


class Server:
    """The recording served on sockets (asyncio)."""

    def __init__(self, rec, speed=1.0, service_port=None, wait=False, linger=1.0, bind="127.0.0.1"):
        self.rec = rec
        self.speed = speed
        self.bind = bind
        self.wait = wait
        self.linger = linger
        ports = rec.metadata.get("morsim.ports", {})
        self.service_port = service_port if service_port is not None else int(
            ports.get("service_port", rec.info.get("service_port", 4000)))
        self.readers = collections.defaultdict(set)  # channel id -> writers
        self.answers = self._answers()
        self.used = {}
        self.first_client = None
        self.quit = None
        self.sent = 0

    def _answers(self):
        """(component, service, params) -> recorded answers (without id), in order."""
        asked = {}
        answers = collections.defaultdict(list)
        req = self.rec.by_topic.get(SERVICE_REQUEST)
        ans = self.rec.by_topic.get(SERVICE_ANSWER)
        for cid, _tick, _t, data in self.rec.messages:
            if req and cid == req.id:
                conn, line = _service_line(data)
                rid, key = _split_request(line)
                asked[(conn, rid)] = key
            elif ans and cid == ans.id:
                conn, line = _service_line(data)
                rid, _, rest = line.partition(" ")
                key = asked.get((conn, rid))
                if key is not None:
                    answers[key].append(rest)
        return answers

    def answer(self, line):
        rid, key = _split_request(line)
        got = self.answers.get(key)
        if not got:
            return "%s FAILED the recording has no answer to %s" % (rid, " ".join(key).strip())
        i = self.used.get(key, 0)
        self.used[key] = i + 1
        return "%s %s" % (rid, got[min(i, len(got) - 1)])

    def _connected(self):
        if self.first_client is None:
            self.first_client = asyncio.get_running_loop().create_future()
        if not self.first_client.done():
            self.first_client.set_result(True)

    async def _service_client(self, reader, writer):
        self._connected()
        try:
            while True:
                line = await reader.readline()
                if not line:
                    break
                text = line.decode("utf-8", "replace").strip()
                if not text:
                    continue
                writer.write((self.answer(text) + "\n").encode())
                await writer.drain()
                if text.split()[1:3] == ["simulation", "quit"] and self.quit and not self.quit.done():
                    self.quit.set_result(True)
        except (ConnectionError, IndexError):
            pass
        finally:
            writer.close()

    def _stream_client(self, channel):
        async def serve(reader, writer):
            self._connected()
            self.readers[channel.id].add(writer)
            try:
                while await reader.read(65536):  # actuator writers: what they send is dropped
                    pass
            except ConnectionError:
                pass
            finally:
                self.readers[channel.id].discard(writer)
                writer.close()
        return serve

    async def run(self, out=sys.stdout):
        loop = asyncio.get_running_loop()
        self.quit = loop.create_future()
        if self.first_client is None:
            self.first_client = loop.create_future()
        servers = [await asyncio.start_server(self._service_client, self.bind, self.service_port)]
        self.service_port = servers[0].sockets[0].getsockname()[1]
        lines = ["service port %d" % self.service_port]
        for c in self.rec.streams():
            port = int(c.metadata.get("port", 0))
            srv = await asyncio.start_server(self._stream_client(c), self.bind, port)
            servers.append(srv)
            lines.append("stream %s (%s) on port %d" % (c.metadata["component"],
                                                        c.metadata.get("direction"),
                                                        srv.sockets[0].getsockname()[1]))
        out.write("morsim replay: %s: %d messages, %.2f s\n" % (self.rec.path, len(self.rec.messages),
                                                               self.rec.duration()))
        for l in lines:
            out.write("morsim replay: %s\n" % l)
        out.write("morsim replay: serving\n")
        out.flush()
        if self.wait:
            await asyncio.wait([self.first_client, self.quit], return_when=asyncio.FIRST_COMPLETED)
        outs = {c.id for c in self.rec.streams("out")}
        msgs = [m for m in self.rec.messages if m[0] in outs]
        progress = _Progress(self.rec.duration(), "replay")
        t0 = msgs[0][2] if msgs else 0
        start = loop.time()
        for cid, _tick, t, data in msgs:
            if self.quit.done():
                break
            due = start + (t - t0) * 1e-9 / self.speed
            delay = due - loop.time()
            if delay > 0:
                await asyncio.sleep(delay)
            payload = data + b"\n"
            for w in list(self.readers.get(cid, ())):
                # Latest wins for a slow reader, as the simulator's streams.
                if w.transport.get_write_buffer_size() < (1 << 20):
                    w.write(payload)
            self.sent += 1
            progress.show((t - t0) * 1e-9)
        progress.show(self.rec.duration(), force=True)
        progress.done()
        if not self.quit.done():
            try:
                await asyncio.wait_for(asyncio.shield(self.quit), self.linger)
            except asyncio.TimeoutError:
                pass
        for s in servers:
            s.close()
        for ws in self.readers.values():
            for w in list(ws):
                w.close()
        out.write("morsim replay: done, %d stream lines sent\n" % self.sent)
        out.flush()
        return EXIT_OK


# -------------------------------------------------------- re-simulation


class Difference:
    def __init__(self, topic, index, tick, recorded, resimulated):
        self.topic, self.index, self.tick = topic, index, tick
        self.recorded, self.resimulated = recorded, resimulated

    def __str__(self):
        def show(x):
            return "(nothing)" if x is None else x.decode("utf-8", "replace")
        return ("first difference on %s, message %d, tick %s:\n  recorded:    %s\n  resimulated: %s" %
                (self.topic, self.index, self.tick, show(self.recorded), show(self.resimulated)))


def _outputs(rec):
    """topic -> [(tick, bytes)] of every output: sensor lines and answers
    (their line, with the connection's id dropped of the fed bit)."""
    out = collections.OrderedDict()
    sensor = {c.id for c in rec.streams("out")}
    ans = rec.by_topic.get(SERVICE_ANSWER)
    for cid, tick, _t, data in rec.messages:
        if cid in sensor:
            out.setdefault(rec.topic(cid), []).append((tick, data))
        elif ans and cid == ans.id:
            conn, line = _service_line(data)
            out.setdefault(SERVICE_ANSWER, []).append(
                (tick, ("%d %s" % (conn & ~FED_CONN, line)).encode()))
    return out


def compare(recorded, resimulated):
    """The first difference (earliest tick) between two recordings' outputs,
    or None. A recording cut short (no footer) is compared as far as it
    goes: what the re-simulation has beyond its end is not a difference."""
    a, b = _outputs(recorded), _outputs(resimulated)
    cut = not recorded.complete
    first = None
    for topic in list(a) + [t for t in b if t not in a]:
        x, y = a.get(topic, []), b.get(topic, [])
        if cut:
            y = y[:len(x)]
        for i in range(max(len(x), len(y))):
            if i < len(x) and i < len(y) and x[i] == y[i]:
                continue
            tick = x[i][0] if i < len(x) else y[i][0]
            d = Difference(topic, i, tick, x[i][1] if i < len(x) else None,
                           y[i][1] if i < len(y) else None)
            if first is None or d.tick < first.tick:
                first = d
            break
    return first


def resimulate(rec, out=sys.stdout, lib=None, keep=None):
    """Re-runs `rec` and compares; returns (exit status, Difference or None)."""
    from .errors import ParseError
    from .world import World

    info = rec.info
    scenes = rec.scenes()
    if not scenes:
        raise ReplayError("%s has no scene attachment (a world built through the C API without "
                          "morsim_world_load_scene cannot be re-simulated)" % rec.path)
    inputs = collections.defaultdict(list)  # tick -> [(kind, a, b)]
    req = rec.by_topic.get(SERVICE_REQUEST)
    actuators = {c.id: c.metadata["component"] for c in rec.streams("in")}
    last_tick = 0
    for cid, tick, _t, data in rec.messages:
        if cid in actuators:
            inputs[tick].append(("stream", actuators[cid], data))
        elif req and cid == req.id:
            conn, line = _service_line(data)
            inputs[tick].append(("request", conn & ~FED_CONN, line.encode()))
        if cid != (rec.by_topic[LOG].id if LOG in rec.by_topic else -1):
            last_tick = max(last_tick, tick)
    fd, path = tempfile.mkstemp(suffix=".mcap", prefix="morsim-resim-")
    os.close(fd)
    world = World(lib)
    try:
        world.set_log_level("error")
        for s in scenes:
            world.load_scene(s)
        world.set_seed(int(info.get("seed", 0)))
        if "tick_rate" in info:
            world.set_tick_rate(float(info["tick_rate"]))
        if "gravity" in info:
            world.set_gravity(float(info["gravity"]))
        if info.get("environment"):
            world.set_environment(info["environment"])
        relative = info.get("relative_time") == "true"
        world.set_relative_time(relative)
        if not relative and float(info.get("start_time", 0)) > 0:
            world.set_start_time(float(info["start_time"]))
        world.set_time_strategy("unthrottled")
        world.set_time_sync(False)
        world.set_service_port(0)
        world.record(path, "lz4")
        world.start()
        rate = float(info.get("tick_rate", 60))
        progress = _Progress(last_tick / rate, "resimulate")
        ticks = sorted(inputs)
        for t in ticks + [last_tick]:
            if t > world.tick_count:
                world.step(t - world.tick_count)
            if t == world.tick_count:
                for kind, a, b in inputs.pop(t, ()):
                    if kind == "stream":
                        try:
                            world.feed_stream(a, b)
                        except ParseError:
                            pass  # a line the recorded run refused the same way (its log said so)
                    else:
                        world.feed_request(a, b)
            progress.show(world.tick_count / rate)
        progress.show(world.tick_count / rate, force=True)
        progress.done()
    finally:
        world.close()
    try:
        again = Recording(path)
        diff = compare(rec, again)
    finally:
        if keep:
            os.replace(path, keep)
        else:
            os.unlink(path)
    n = sum(len(v) for v in _outputs(rec).values())
    if diff is None:
        out.write("morsim replay: re-simulated %d ticks: all %d output lines byte-identical\n" %
                  (last_tick, n))
        return EXIT_OK, None
    out.write("morsim replay: re-simulated %d ticks: %s\n" % (last_tick, diff))
    return EXIT_DIFFERENT, diff


# ---------------------------------------------------------------- cli


def _positive(text):
    v = float(text)
    if not v > 0:
        raise argparse.ArgumentTypeError("must be > 0")
    return v


def add_parser(sub):
    p = sub.add_parser("replay", help="serve a recording (or re-simulate it and check it)",
                       description="Serve an MCAP recording (morsim-server --record, morsim run "
                                   "--record) on its recorded ports at its recorded pace, so a "
                                   "client can be tested without a simulator; or, with "
                                   "--resimulate, run the recorded scene and seed again with "
                                   "the recorded inputs and check every output line is "
                                   "byte-identical. Reads with the `mcap` package from PyPI.")
    p.add_argument("recording", metavar="FILE.mcap")
    p.add_argument("--resimulate", action="store_true",
                   help="re-run and compare instead of serving (exit 1 on a difference)")
    p.add_argument("--speed", type=_positive, default=1.0, metavar="X",
                   help="pace times X (default 1: the recorded pace)")
    p.add_argument("--port", type=int, metavar="N",
                   help="service port (default the recorded one; 0: any)")
    p.add_argument("--bind", default="127.0.0.1", metavar="ADDR")
    p.add_argument("--wait", action="store_true",
                   help="start the streams' clock when the first client connects")
    p.add_argument("--linger", type=float, default=1.0, metavar="S",
                   help="keep answering for S seconds after the last stream line (default 1)")
    p.add_argument("--keep", metavar="FILE.mcap",
                   help="with --resimulate: keep the re-simulation's own recording")
    p.set_defaults(func=cmd_replay)
    return p


def cmd_replay(args):
    try:
        rec = Recording(args.recording)
        if rec.truncated:
            sys.stderr.write("morsim replay: %s is cut short (%s); using its %d whole messages\n" %
                             (args.recording, rec.truncated, len(rec.messages)))
        if args.resimulate:
            status, _ = resimulate(rec, keep=args.keep)
            return status
        srv = Server(rec, speed=args.speed, service_port=args.port, wait=args.wait,
                     linger=args.linger, bind=args.bind)
        return asyncio.run(srv.run())
    except (ReplayError, OSError) as e:
        sys.stderr.write("morsim replay: %s\n" % e)
        return EXIT_ERROR
    except KeyboardInterrupt:
        return 130
