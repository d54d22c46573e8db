"""A maintained MORSE client with pymorse 1.4's API, on threads and plain
sockets (no ``asyncore``), for Python 3.8 and later.

    from morsim.client import Morse

    with Morse() as simu:                      # localhost:4000
        print(simu.robot.pose.get())           # next Pose record (a dict)
        simu.robot.motion.publish({"v": 1.0, "w": 0.0})
        simu.sleep(1.0)                        # simulated seconds
        f = simu.robot2.motion.goto(5.0, 0.0, 0.0)
        f.cancel()                             # f.result() raises MorseServicePreempted
        print(simu.time())
        simu.step(10)                          # lockstep extension: run 10 ticks

What is the same as pymorse: robots and components are attributes built from
``simulation details`` (``simu.<robot>.<component>``, robots named ``X_NNN``
also gathered in ``simu.Xs``); every service is a method returning a future
(``result()``, ``cancel()``, comparisons and ``repr`` wait for the result);
``IN`` streams have ``publish(dict)``, ``OUT`` streams ``get(timeout=None)``,
``last()``, ``subscribe(cb)``, ``unsubscribe(cb)``; a stream socket opens
when its component is first reached as an attribute; FAILED answers raise :class:`MorseServiceFailed` (``TypeError``
when the text says ``wrong # of parameters``), PREEMPTED ones
:class:`MorseServicePreempted`; the bytes on the wire are pymorse's.

What is better: ``close()`` never hangs (all threads are daemons, pending
requests are failed after ``timeout``) and works on Python >= 3.8; user
callbacks (stream subscribers, ``add_done_callback``) run on one dispatcher
thread, never on the socket thread, so a callback may call services; stream
lines are reassembled across TCP reads; ``last(n)`` returns the ``n`` newest
records; several ``Morse`` objects are independent.

Lockstep (a morsim extension of MORSE's time-sync port): :meth:`Morse.step`
connects to the sync port (default 6000) on first use, sends ``@lockstep``,
and then releases ``n`` ticks per call, returning the tick reached (an int
that also carries ``.time``, the simulated seconds since start).
"""

import collections
import concurrent.futures
import json
import logging
import queue
import re
import selectors
import socket
import threading

logger = logging.getLogger("morsim.client")

__all__ = [
    "Morse",
    "MorseFuture",
    "MorseServiceError",
    "MorseServiceFailed",
    "MorseServicePreempted",
    "MorseServerError",
    "MorseTimeoutError",
    "MorseLockstepError",
    "StepResult",
    "normalize_name",
]

SUCCESS = "SUCCESS"
FAILURE = "FAILED"
PREEMPTED = "PREEMPTED"

DEFAULT_PORT = 4000
DEFAULT_SYNC_PORT = 6000
STREAM_QUEUE = 100  # records kept per OUT stream (pymorse: 100)
_MAX_LINE = 256 << 20  # a line longer than this is a broken peer


class MorseServiceError(Exception):
    """A service answered something other than SUCCESS/FAILED/PREEMPTED, or
    the connection went away before the answer."""


class MorseServiceFailed(MorseServiceError):
    """The service answered FAILED; the message is the server's text."""


class MorseServicePreempted(MorseServiceError):
    """The service answered PREEMPTED (cancelled or replaced)."""


# pymorse's documentation calls it that.
MorseServerError = MorseServiceError


class MorseTimeoutError(RuntimeError, TimeoutError):
    """No answer within the timeout (pymorse raises a RuntimeError)."""


class MorseLockstepError(RuntimeError):
    """The sync port does not speak the lockstep extension."""


def normalize_name(name):
    """Blender names to Python identifiers (pymorse's rule: ``.-~`` -> ``_``)."""
    for illegal in ".-~":
        name = name.replace(illegal, "_")
    return name


def parse_response(raw):
    """``"<id> <STATUS>[ <json>]"`` -> (id, status, result)."""
    parts = raw.split(" ", 2)
    if len(parts) == 3:
        try:
            result = json.loads(parts[2])
        except ValueError:
            logger.error("could not decode the answer payload: %r", parts[2])
            result = parts[2]
        return parts[0], parts[1], result
    if len(parts) == 2:
        return parts[0], parts[1], None
    return None, FAILURE, "invalid answer from the simulator: %r" % raw


def result_or_raise(status, result):
    if status == SUCCESS:
        return result
    if status == FAILURE:
        if isinstance(result, str) and "wrong # of parameters" in result:
            raise TypeError(result)
        raise MorseServiceFailed(result)
    if status == PREEMPTED:
        raise MorseServicePreempted(result)
    raise MorseServiceError(result)


class StepResult(int):
    """The tick reached after :meth:`Morse.step` (an int), with ``.tick``
    and ``.time`` (simulated seconds since start)."""

    def __new__(cls, tick, sim_time):
        self = int.__new__(cls, tick)
        self.time = sim_time
        return self

    @property
    def tick(self):
        return int(self)

    def __repr__(self):
        return "StepResult(tick=%d, time=%r)" % (int(self), self.time)


# ------------------------------------------------------------------ threads

class _Dispatcher:
    """Runs user callbacks, in order, on one thread of their own."""

    def __init__(self):
        self._q = queue.SimpleQueue()
        self._thread = threading.Thread(target=self._run, name="morsim-client-callbacks",
                                        daemon=True)
        self._thread.start()

    def submit(self, fn, *args):
        self._q.put((fn, args))

    def _run(self):
        while True:
            item = self._q.get()
            if item is None:
                return
            fn, args = item
            try:
                fn(*args)
            except Exception:
                logger.exception("exception in a morsim.client callback")

    def close(self, timeout):
        self._q.put(None)
        if threading.current_thread() is not self._thread:
            self._thread.join(timeout)


class _IOLoop:
    """One thread reading every socket of a Morse instance (selectors)."""

    def __init__(self):
        self._sel = selectors.DefaultSelector()
        self._wake_r, self._wake_w = socket.socketpair()
        self._wake_r.setblocking(False)
        self._sel.register(self._wake_r, selectors.EVENT_READ, None)
        self._ops = []
        self._lock = threading.Lock()
        self._stopping = False
        self._thread = threading.Thread(target=self._run, name="morsim-client-io", daemon=True)
        self._thread.start()

    def _wake(self):
        try:
            self._wake_w.send(b"x")
        except OSError:
            pass

    def add(self, sock, conn):
        with self._lock:
            self._ops.append(("add", sock, conn))
        self._wake()

    def stop(self, timeout):
        with self._lock:
            self._stopping = True
        self._wake()
        if threading.current_thread() is not self._thread:
            self._thread.join(timeout)

    def _run(self):
        try:
            while True:
                with self._lock:
                    ops, self._ops = self._ops, []
                    stopping = self._stopping
                if stopping:
                    return
                for op, sock, conn in ops:
                    try:
                        self._sel.register(sock, selectors.EVENT_READ, conn)
                    except (ValueError, KeyError, OSError) as e:
                        conn.eof(e)
                for key, _ in self._sel.select():
                    if key.data is None:
                        try:
                            while self._wake_r.recv(4096):
                                pass
                        except BlockingIOError:
                            pass
                        continue
                    conn = key.data
                    try:
                        data = key.fileobj.recv(1 << 16, socket.MSG_DONTWAIT)
                    except (BlockingIOError, InterruptedError):
                        continue
                    except OSError as e:
                        data, err = b"", e
                    else:
                        err = None
                    if data:
                        conn.feed(data)
                    else:
                        self._sel.unregister(key.fileobj)
                        conn.eof(err)
        finally:
            for key in list(self._sel.get_map().values()):
                if key.data is not None:
                    key.data.eof(None)
            self._sel.close()
            self._wake_r.close()
            self._wake_w.close()


class _LineConnection:
    """A TCP connection whose incoming bytes are split into lines."""

    def __init__(self, host, port, io, timeout, on_line, on_eof=None):
        self.host, self.port = host, port
        self._on_line = on_line
        self._on_eof = on_eof
        self._buf = bytearray()
        self._send_lock = threading.Lock()
        self.closed = False
        self.sock = socket.create_connection((host, port), timeout=timeout)
        self.sock.settimeout(None)
        self.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        io.add(self.sock, self)

    def feed(self, data):
        self._buf += data
        while True:
            i = self._buf.find(b"\n")
            if i < 0:
                if len(self._buf) > _MAX_LINE:
                    logger.error("%s:%d sent a line longer than %d bytes; dropped",
                                 self.host, self.port, _MAX_LINE)
                    self._buf.clear()
                return
            line = bytes(self._buf[:i])
            del self._buf[:i + 1]
            try:
                self._on_line(line)
            except Exception:
                logger.exception("error handling a line from %s:%d", self.host, self.port)

    def eof(self, err):
        if self.closed:
            return
        self.closed = True
        if self._on_eof:
            self._on_eof(err)

    def send(self, data):
        with self._send_lock:
            if self.closed:
                raise ConnectionError("connection to %s:%d is closed" % (self.host, self.port))
            self.sock.sendall(data)

    def close(self):
        self.closed = True
        try:
            self.sock.shutdown(socket.SHUT_RDWR)
        except OSError:
            pass
        self.sock.close()


# ------------------------------------------------------------------ futures

class MorseFuture(concurrent.futures.Future):
    """A pending service call. ``cancel()`` sends MORSE's ``<id> cancel``;
    the future then fails with :class:`MorseServicePreempted` when the
    server answers PREEMPTED. Comparisons and ``repr`` wait for the result,
    as pymorse's futures do (``motion.get_status() == "Arrived"``)."""

    def __init__(self, morse, rqst_id):
        super().__init__()
        self.rqst_id = rqst_id
        self._morse = morse
        self.set_running_or_notify_cancel()

    def cancel(self):
        """Ask the server to cancel the request. Returns False if it had
        already finished."""
        if self.done():
            return False
        self._morse.cancel(self.rqst_id)
        return True

    def cancelled(self):
        return False

    def add_done_callback(self, fn):
        """``fn(future)`` runs on the client's callback thread."""
        dispatcher = self._morse._dispatcher
        super().add_done_callback(lambda f: dispatcher.submit(fn, f))

    __hash__ = object.__hash__

    def __eq__(self, other):
        return self.result() == other

    def __ne__(self, other):
        return self.result() != other

    def __lt__(self, other):
        return self.result() < other

    def __le__(self, other):
        return self.result() <= other

    def __gt__(self, other):
        return self.result() > other

    def __ge__(self, other):
        return self.result() >= other

    def __repr__(self):
        return repr(self.result())


# ------------------------------------------------------------------ streams

class Stream:
    """A component's socket stream, connected when its component is first
    reached as an attribute, or on first use."""

    def __init__(self, morse, fqn, port, directions):
        self._morse = morse
        self.fqn = fqn
        self.port = port
        self.directions = set(directions)
        self._conn = None
        self._lock = threading.Lock()
        self._cv = threading.Condition()
        self._queue = collections.deque(maxlen=STREAM_QUEUE)
        self._seq = 0
        self._callbacks = []
        self._eof = False

    # pymorse exposes the queue of pending output as producer_fifo.
    producer_fifo = ()

    def _connection(self):
        with self._lock:
            if self._conn is None:
                if self._morse._closed:
                    raise ConnectionError("client is closed")
                self._conn = _LineConnection(self._morse.host, self.port, self._morse._io,
                                             self._morse.connect_timeout, self._on_line,
                                             self._on_eof)
            return self._conn

    def connect(self):
        self._connection()
        return self

    def is_up(self):
        return self._conn is not None and not self._conn.closed

    def _on_line(self, line):
        if not line.strip():
            return
        try:
            record = json.loads(line)
        except ValueError:
            logger.error("%s: undecodable stream line %r", self.fqn, line[:200])
            return
        with self._cv:
            self._queue.append(record)
            self._seq += 1
            self._cv.notify_all()
            callbacks = list(self._callbacks)
        for cb in callbacks:
            self._morse._dispatcher.submit(cb, record)

    def _on_eof(self, err):
        with self._cv:
            self._eof = True
            self._cv.notify_all()

    def get(self, timeout=None):
        """Wait for the next record and return the newest one; None on
        timeout or if the stream closed."""
        self._connection()
        with self._cv:
            seq = self._seq
            if not self._cv.wait_for(lambda: self._seq > seq or self._eof or self._morse._closed,
                                     timeout):
                return None
            if self._seq > seq:
                return self._queue[-1]
            return None

    def last(self, n=1):
        """The newest record (n == 1) or a list of the ``n`` newest; None if
        nothing arrived yet."""
        self._connection()
        with self._cv:
            if not self._queue:
                return None
            if n == 1:
                return self._queue[-1]
            return list(self._queue)[-n:]

    def subscribe(self, callback):
        """``callback(record)`` for every record, on the callback thread."""
        self._connection()
        with self._cv:
            self._callbacks.append(callback)

    def unsubscribe(self, callback):
        with self._cv:
            self._callbacks.remove(callback)

    def publish(self, record):
        """Send one record (a dict) to the actuator."""
        conn = self._connection()
        conn.send(json.dumps(record).encode("utf-8") + b"\n")

    def close(self):
        with self._lock:
            conn, self._conn = self._conn, None
        if conn is not None:
            conn.close()
        with self._cv:
            self._eof = True
            self._cv.notify_all()


# --------------------------------------------------------------- components

def _service_method(owner, fqn, service):
    def method(*args):
        return owner._morse._call(fqn, service, args)

    method.__name__ = str(service)
    method.__doc__ = "Proxy for the MORSE service %s.%s (returns a MorseFuture)." % (fqn, service)
    return method


class Component:
    """A sensor or actuator: its services as methods, its stream's methods
    (``get``/``last``/``subscribe``/``unsubscribe`` or ``publish``)."""

    def __init__(self, morse, name, fqn, stream=None, services=()):
        self._morse = morse
        self.name = name
        self.fqn = fqn
        self.stream = stream
        self.services = list(services)
        for s in self.services:
            if not hasattr(type(self), s):
                setattr(self, s, _service_method(self, fqn, s))
        if stream is not None:
            if "IN" in stream.directions:
                self.publish = stream.publish
            if "OUT" in stream.directions:
                self.get = stream.get
                self.last = stream.last
                self.subscribe = stream.subscribe
                self.unsubscribe = stream.unsubscribe

    def _lazy_init(self):
        # pymorse opens a component's stream when the component is first
        # reached as an attribute (simu.robot.pose), so data is already
        # flowing when last() is called later. Same here.
        stream = object.__getattribute__(self, "stream")
        if stream is not None and stream._conn is None:
            stream.connect()

    def __getattribute__(self, name):
        value = object.__getattribute__(self, name)
        if isinstance(value, Component):
            value._lazy_init()
        return value

    def __repr__(self):
        return "<component %s>" % self.fqn

    def close(self):
        if self.stream is not None:
            self.stream.close()


class Robot(dict):
    """A robot: a dict of its direct components, also reachable as
    attributes, plus the robot's own services."""

    def __init__(self, morse, name, services=()):
        dict.__init__(self)
        self._morse = morse
        self.name = name
        self.fqn = name
        self.services = list(services)
        for s in self.services:
            if not hasattr(type(self), s):
                setattr(self, s, _service_method(self, name, s))

    def __getattr__(self, name):
        try:
            comp = self[name]
        except KeyError:
            raise AttributeError("robot has no component or attribute %r" % name) from None
        comp._lazy_init()
        return comp

    def __repr__(self):
        return "<robot %s: %s>" % (self.name, ", ".join(sorted(self)))

    __hash__ = object.__hash__


# --------------------------------------------------------------------- Morse

class Morse:
    """A connection to a morsim (or MORSE) simulator.

    ``Morse(host="localhost", port=4000)`` connects, asks ``simulation
    details`` and builds ``self.<robot>.<component>``. Use it as a context
    manager, or call :meth:`close`.
    """

    def __init__(self, host="localhost", port=DEFAULT_PORT, sync_port=DEFAULT_SYNC_PORT,
                 connect_timeout=10.0, details_timeout=15.0):
        self.host = host
        self.port = port
        self.sync_port = sync_port
        self.connect_timeout = connect_timeout
        self._closed = False
        self._id_lock = threading.Lock()
        self._next_id = 0
        self._pending = {}
        self._pending_lock = threading.Lock()
        self._streams = []
        self._sync = None
        self._sync_buf = bytearray()
        self._sync_lock = threading.Lock()
        self.sync_tick = None
        self.robots = []
        self._dispatcher = _Dispatcher()
        self._io = _IOLoop()
        try:
            self._service = _LineConnection(host, port, self._io, connect_timeout,
                                            self._on_answer, self._on_service_eof)
            self.initialize_api(details_timeout)
        except BaseException:
            self.close(timeout=0)
            raise

    # -- service connection ------------------------------------------------
    def _on_answer(self, line):
        text = line.decode("utf-8", "replace").strip("\r")
        rid, status, result = parse_response(text)
        with self._pending_lock:
            fut = self._pending.pop(rid, None)
        if fut is None:
            logger.warning("answer for an unknown request: %r", text[:200])
            return
        try:
            fut.set_result(result_or_raise(status, result))
        except BaseException as e:  # the mapped exception
            if not fut.done():
                fut.set_exception(e)

    def _on_service_eof(self, err):
        self._fail_pending(MorseServiceError("the simulator closed the connection"))

    def _fail_pending(self, exc):
        with self._pending_lock:
            pending, self._pending = list(self._pending.values()), {}
        for f in pending:
            if not f.done():
                f.set_exception(exc)

    def is_up(self):
        return not self._closed and not self._service.closed

    def _call(self, component, service, args):
        with self._id_lock:
            rid = "%i" % self._next_id
            self._next_id += 1
        fut = MorseFuture(self, rid)
        with self._pending_lock:
            self._pending[rid] = fut
        line = "%s %s %s %s\n" % (rid, component, service, json.dumps(list(args)))
        logger.debug("request: %s", line.rstrip())
        try:
            self._service.send(line.encode("utf-8"))
        except OSError as e:
            with self._pending_lock:
                self._pending.pop(rid, None)
            fut.set_exception(MorseServiceError("cannot send the request: %s" % e))
        return fut

    def _wait(self, fut, timeout):
        try:
            return fut.result(timeout)
        except concurrent.futures.TimeoutError:
            if not self.is_up():
                raise RuntimeError("simulation service is down") from None
            raise MorseTimeoutError("timeout exceeded while waiting for response") from None

    def rpc(self, component, service, *args):
        """Call a service and wait for its result."""
        return self._wait(self._call(component, service, args), None)

    def rpc_t(self, timeout, component, service, *args):
        """rpc() with a timeout in seconds (MorseTimeoutError when exceeded)."""
        return self._wait(self._call(component, service, args), timeout)

    def rpc_async(self, component, service, *args):
        """Send a request and return its MorseFuture."""
        return self._call(component, service, args)

    def cancel(self, service_id):
        """Send ``<id> cancel``; the server answers the request PREEMPTED."""
        self._service.send(("%s cancel\n" % service_id).encode("utf-8"))

    # -- the scene ---------------------------------------------------------
    def initialize_api(self, timeout=15.0):
        details = self.rpc_t(timeout, "simulation", "details")
        if not details:
            raise ValueError("simulation details not available")
        self.robots = []
        for rd in details["robots"]:
            pyname = normalize_name(rd["name"])
            robot = Robot(self, rd["name"], rd.get("services", []))
            self.robots.append(pyname)
            setattr(self, pyname, robot)
            comps = rd.get("components", {})
            for fqn in sorted(comps):
                self._add_component(robot, fqn, comps[fqn])
        names = sorted(self.robots)
        while names:
            name = names.pop(0)
            rx = re.compile("^" + re.escape(name) + "_[0-9]{3}$")
            group = [n for n in names if rx.match(n)]
            if group:
                setattr(self, name + "s", [getattr(self, n) for n in [name] + group])
                for n in group:
                    names.remove(n)

    def _add_component(self, robot, fqn, details):
        stream = None
        interfaces = details.get("stream_interfaces")
        if interfaces:
            try:
                port = self.get_stream_port(fqn)
            except MorseServiceFailed:
                logger.warning("component %s has a non-socket stream; not available here", fqn)
            else:
                stream = Stream(self, fqn, port, [i[1] for i in interfaces])
                self._streams.append(stream)
        path = fqn.split(".")[1:]
        if not path:
            logger.error("component %s of robot %s has an invalid name", fqn, robot.name)
            return
        comp = Component(self, path[-1], fqn, stream, details.get("services", []))
        if len(path) == 1:
            robot[path[0]] = comp
        else:
            parent = robot[path[0]]
            for seg in path[1:-1]:
                parent = getattr(parent, seg)
            if hasattr(parent, path[-1]):
                raise RuntimeError("sub-component name <%s> conflicts with <%s.%s>"
                                   % (path[-1], parent.name, path[-1]))
            setattr(parent, path[-1], comp)

    # -- simulator services (pymorse's helpers) ------------------------------
    def quit(self):
        """``simulation quit``, then close()."""
        try:
            self.rpc("simulation", "quit")
        finally:
            self.close()

    def reset(self):
        return self.rpc("simulation", "reset_objects")

    def streams(self):
        return self.rpc("simulation", "list_streams")

    def get_stream_port(self, stream):
        return self.rpc("simulation", "get_stream_port", stream)

    def activate(self, cmpnt):
        return self.rpc("simulation", "activate", cmpnt)

    def deactivate(self, cmpnt):
        return self.rpc("simulation", "deactivate", cmpnt)

    def sleep(self, time):
        """Wait ``time`` *simulated* seconds (``time sleep``)."""
        return self.rpc("time", "sleep", time)

    def time(self):
        """``time now``: the simulated time in seconds."""
        return self.rpc("time", "now")

    def spin(self):
        """Block until the simulator closes the connection."""
        done = threading.Event()
        while self.is_up() and not done.wait(0.1):
            pass

    # -- lockstep ------------------------------------------------------------
    def _sync_readline(self, timeout):
        sock = self._sync
        sock.settimeout(timeout)
        while b"\n" not in self._sync_buf:
            try:
                data = sock.recv(4096)
            except socket.timeout:
                raise MorseTimeoutError("no answer on the sync port %d within %ss"
                                        % (self.sync_port, timeout)) from None
            if not data:
                raise ConnectionError("the sync port %d closed the connection" % self.sync_port)
            self._sync_buf += data
            if len(self._sync_buf) > 4096:
                raise MorseLockstepError("garbage on the sync port: %r" % bytes(self._sync_buf[:80]))
        i = self._sync_buf.index(b"\n")
        line = bytes(self._sync_buf[:i]).decode("ascii", "replace").strip()
        del self._sync_buf[:i + 1]
        return line

    def _lockstep_connect(self, timeout):
        s = socket.create_connection((self.host, self.sync_port), timeout=self.connect_timeout)
        s.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self._sync = s
        self._sync_buf = bytearray()
        s.sendall(b"@lockstep\n")
        try:
            line = self._sync_readline(timeout)
        except MorseTimeoutError:
            self._sync_close()
            raise MorseLockstepError(
                "the sync port %d did not answer '@lockstep' (time_sync off, or a server "
                "without the lockstep extension?)" % self.sync_port) from None
        parts = line.split()
        if len(parts) != 3 or parts[0] != "@lockstep":
            self._sync_close()
            raise MorseLockstepError("unexpected lockstep handshake answer: %r" % line)
        self.sync_tick = StepResult(int(parts[1]), float(parts[2]))

    def _sync_close(self):
        s, self._sync = self._sync, None
        if s is not None:
            try:
                s.close()
            except OSError:
                pass

    def step(self, n=1, timeout=None, handshake_timeout=10.0):
        """Run exactly ``n`` simulation ticks (lockstep) and return the tick
        count reached, a :class:`StepResult` (an int with ``.time``).

        The first call connects to the sync port (``sync_port``, default
        6000; the scene must enable ``time_sync``) and switches it to
        lockstep: from then on the simulation advances only when stepped, until
        this client closes."""
        n = int(n)
        if n < 1:
            raise ValueError("step(n) needs n >= 1")
        with self._sync_lock:
            if self._closed:
                raise ConnectionError("client is closed")
            if self._sync is None:
                self._lockstep_connect(handshake_timeout)
            self._sync.sendall(b"%d\n" % n)
            line = self._sync_readline(timeout)
            parts = line.split()
            if len(parts) != 2:
                raise MorseLockstepError("unexpected lockstep acknowledgement: %r" % line)
            self.sync_tick = StepResult(int(parts[0]), float(parts[1]))
            return self.sync_tick

    def lockstep_release(self):
        """Close the sync connection: the simulation runs free again."""
        with self._sync_lock:
            self._sync_close()

    # -- closing -------------------------------------------------------------
    def close(self, cancel_async_services=False, wait_publishers=True, timeout=10.0):
        """Close every socket and stop the client's threads.

        Pending service calls are waited for up to ``timeout`` seconds (after
        sending a cancel for each one if ``cancel_async_services``); whatever
        is still pending then fails with MorseServiceError. Never hangs.
        ``wait_publishers`` is accepted for pymorse compatibility (publish()
        sends synchronously, so there is nothing to drain)."""
        if self._closed:
            return
        with self._pending_lock:
            pending = list(self._pending.values())
        service = getattr(self, "_service", None)
        if pending and service is not None and not service.closed:
            if cancel_async_services:
                for f in pending:
                    try:
                        self.cancel(f.rqst_id)
                    except OSError:
                        break
            if timeout:
                concurrent.futures.wait(pending, timeout)
        self._closed = True
        self._fail_pending(MorseServiceError("the client was closed"))
        for s in self._streams:
            s.close()
        with self._sync_lock:
            self._sync_close()
        if service is not None:
            service.close()
        self._io.stop(timeout=2.0)
        self._dispatcher.close(timeout=2.0)

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc_val, exc_tb):
        if exc_type is None:
            self.close()
        else:
            self.close(cancel_async_services=True, timeout=2.0)
        return False

    def __del__(self):
        try:
            if not self._closed:
                self.close(timeout=0)
        except Exception:
            pass
