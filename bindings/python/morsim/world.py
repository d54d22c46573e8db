"""Python objects over libmorsim's world handle.

    from morsim.world import World
    with World() as w:
        w.load_scene(open("scene.json").read())
        w.set_service_port(0)
        w.start()
        w.step(60)
        print(w.robot("robot").pose)

A :class:`World` owns its ``morsim_world *`` and frees it on :meth:`close`
(or when garbage collected). Entities returned by :meth:`World.robot` and
:meth:`World.component` hold a reference to their world, so the world stays
alive as long as any of them does.

Threads: a world belongs to the thread that runs it. Only
:meth:`World.stop_async` may be called from another thread.
"""

import ctypes
import json
import os
import threading

from . import _lib
from .errors import BufferTooSmallError

# morsim_time_strategy (include/morsim/morsim.h), by value and by the names
# scene files use for them.
TIME_REALTIME = 0  # MORSE's Best Effort
TIME_FAST = 1  # MORSE's Fixed Simulation Step, paced to wall time x time scale
TIME_UNTHROTTLED = 2  # fixed steps as fast as the CPU allows (not a MORSE mode)
TIME_STRATEGIES = {"realtime": TIME_REALTIME, "fast": TIME_FAST,
                   "unthrottled": TIME_UNTHROTTLED}

LOG_LEVELS = {"error": 0, "warning": 1, "info": 2, "debug": 3}

# morsim_cluster_time (include/morsim/morsim.h, doc/cluster.md).
CLUSTER_LOCKSTEP = 0
CLUSTER_FREE = 1
CLUSTER_TIMES = {"lockstep": CLUSTER_LOCKSTEP, "free": CLUSTER_FREE}
CLUSTER_DEFAULT_SKEW = 5


def _b(s):
    return s.encode("utf-8") if isinstance(s, str) else s


class World:
    """A simulated world (``morsim_world``)."""

    def __init__(self, lib=None):
        self._lib = lib or _lib.load()
        handle = ctypes.c_void_p()
        self._lib.morsim_world_new(ctypes.byref(handle))
        self._h = handle
        self._log_cb = None  # keeps the ctypes callback alive
        self._free_lock = threading.Lock()

    # -- life cycle ------------------------------------------------------
    @property
    def handle(self):
        if not self._h:
            raise ValueError("world is closed")
        return self._h

    @property
    def closed(self):
        return not self._h

    def close(self):
        """Free the world (closing its sockets). Idempotent."""
        with self._free_lock:
            h, self._h = self._h, None
        if h:
            self._lib.morsim_world_free(h)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass

    @property
    def errmsg(self):
        return _lib._decode(self._lib.morsim_world_errmsg(self.handle))

    # -- configuration ---------------------------------------------------
    def set_tick_rate(self, hz):
        self._lib.morsim_world_set_tick_rate(self.handle, float(hz))

    def set_time_strategy(self, strategy):
        """A TIME_* value or its name: "realtime", "fast" or "unthrottled"."""
        if isinstance(strategy, str):
            try:
                strategy = TIME_STRATEGIES[strategy]
            except KeyError:
                raise ValueError("unknown time strategy %r (one of %s)"
                                 % (strategy, ", ".join(TIME_STRATEGIES))) from None
        self._lib.morsim_world_set_time_strategy(self.handle, int(strategy))

    def set_time_scale(self, scale):
        self._lib.morsim_world_set_time_scale(self.handle, float(scale))

    def set_bind_address(self, address):
        self._lib.morsim_world_set_bind_address(self.handle, _b(address))

    def set_service_port(self, port):
        self._lib.morsim_world_set_service_port(self.handle, int(port))

    def set_time_sync(self, enabled, port=0):
        self._lib.morsim_world_set_time_sync(self.handle, 1 if enabled else 0, int(port or 0))

    def set_view_port(self, port):
        """The live view (Foxglove WebSocket protocol): -1 off, 0 any free port."""
        self._lib.morsim_world_set_view_port(self.handle, int(port))

    def set_relative_time(self, relative):
        self._lib.morsim_world_set_relative_time(self.handle, 1 if relative else 0)

    def set_environment(self, name):
        self._lib.morsim_world_set_environment(self.handle, _b(name))

    def set_gravity(self, g):
        self._lib.morsim_world_set_gravity(self.handle, float(g))

    def set_seed(self, seed):
        """Seed everything random in the simulation (same scene, seed and
        inputs: bit-identical results)."""
        self._lib.morsim_world_set_seed(self.handle, int(seed) & 0xFFFFFFFFFFFFFFFF)

    def set_kinematic(self, enabled=True):
        """Every ground robot kinematic (morsim_world_set_kinematic; not a
        MORSE mode): its drive integrated on the ground plane, no rigid-body
        solve. Before start."""
        self._lib.morsim_world_set_kinematic(self.handle, 1 if enabled else 0)

    # -- cluster (doc/cluster.md) -----------------------------------------
    def set_cluster_node(self, node):
        """This process is node ``node`` of a cluster (None or "": not in a
        cluster, the whole scene here). Before start."""
        self._lib.morsim_world_set_cluster_node(self.handle, _b(node or ""))

    def set_cluster_domain(self, domain):
        self._lib.morsim_world_set_cluster_domain(self.handle, int(domain))

    def set_cluster_interfaces(self, interfaces):
        """Network interfaces for DDS: a list or a comma-separated string of
        names or addresses (None: Cyclone DDS's own choice)."""
        if isinstance(interfaces, (list, tuple)):
            interfaces = ",".join(interfaces)
        self._lib.morsim_world_set_cluster_interfaces(self.handle, _b(interfaces or ""))

    def set_cluster_time(self, mode, skew=CLUSTER_DEFAULT_SKEW):
        """``"lockstep"`` or ``"free"`` (then at most ``skew`` ticks ahead of
        the slowest node)."""
        if isinstance(mode, str):
            if mode not in CLUSTER_TIMES:
                raise ValueError("cluster time %r is not 'lockstep' or 'free'" % (mode,))
            mode = CLUSTER_TIMES[mode]
        self._lib.morsim_world_set_cluster_time(self.handle, int(mode), int(skew))

    def set_cluster_lease(self, seconds):
        self._lib.morsim_world_set_cluster_lease(self.handle, float(seconds))

    def set_cluster_rule(self, nodes, rule=None, cell=0.0):
        """The cluster's nodes (a list or "a,b,c") and the rule for robots
        without a node of their own: "hash", "grid" (stripes ``cell`` m wide
        along x) or None."""
        if isinstance(nodes, (list, tuple)):
            nodes = ",".join(nodes)
        self._lib.morsim_world_set_cluster_rule(self.handle, _b(nodes or ""),
                                                _b(rule) if rule else None, float(cell))

    def set_robot_node(self, name, node):
        self._lib.morsim_robot_set_node(self.handle, _b(name), _b(node))

    def robot_node(self, name):
        """The node that owns robot ``name`` once started ("" outside a
        cluster)."""
        node = self._lib.morsim_robot_node(self.handle, _b(name))
        if node is None:
            msg = _lib._decode(self._lib.morsim_world_errmsg(self.handle))
            code = -40003 if msg.startswith("no robot") else -40007  # MORSIM_ENOENT, _ESTATE
            raise self._lib.error(code, "morsim_robot_node", self.handle)
        return node.decode("utf-8")

    def set_max_connections(self, n):
        self._lib.morsim_world_set_max_connections(self.handle, int(n))

    def set_memory_budget(self, nbytes):
        """The most bytes all connections together may hold (queued output and
        partial input); beyond it the biggest holders are dropped. At least
        1 MiB; the default is 256 MiB."""
        self._lib.morsim_world_set_memory_budget(self.handle, int(nbytes))

    def set_log_level(self, level):
        if isinstance(level, str):
            level = LOG_LEVELS[level.lower()]
        self._lib.morsim_world_set_log_level(self.handle, int(level))

    def set_log_callback(self, fn):
        """``fn(level:int, message:str)`` receives every log line (called on
        the thread that runs the world); None restores the default sink."""
        if fn is None:
            cb = _lib.LOG_FN()  # a NULL function pointer: the default sink
        else:
            def trampoline(_ud, level, msg):
                try:
                    fn(level, _lib._decode(msg))
                except Exception:  # never let an exception cross into C
                    pass
            cb = _lib.LOG_FN(trampoline)
        self._lib.morsim_world_set_log_callback(self.handle, cb, None)
        self._log_cb = cb if fn is not None else None

    def set_progress_callback(self, fn, interval=1.0):
        """``fn(sim_time, ticks, real_time_factor, recorded)`` about every
        `interval` wall seconds while the world runs (on its thread); None
        for none. Before start."""
        if fn is None:
            cb = _lib.PROGRESS_FN()
        else:
            def trampoline(_ud, sim_time, ticks, rtf, recorded):
                try:
                    fn(sim_time, ticks, rtf, recorded)
                except Exception:  # never let an exception cross into C
                    pass
            cb = _lib.PROGRESS_FN(trampoline)
        self._lib.morsim_world_set_progress_callback(self.handle, float(interval), cb, None)
        self._progress_cb = cb if fn is not None else None

    # -- scene -----------------------------------------------------------
    def load_scene(self, scene):
        """Load a scene: JSON text, bytes, or a dict (doc/scene-format.md)."""
        if isinstance(scene, dict):
            scene = json.dumps(scene)
        data = _b(scene)
        self._lib.morsim_world_load_scene(self.handle, data, len(data))

    def load_scene_file(self, path):
        with open(path, "rb") as f:
            self.load_scene(f.read())

    def add_robot(self, type_name, name):
        self._lib.morsim_robot_add(self.handle, _b(type_name), _b(name))
        return Entity(self, name)

    def add_component(self, type_name, name):
        self._lib.morsim_component_add(self.handle, _b(type_name), _b(name))
        return Entity(self, name)

    def robot(self, name):
        return Entity(self, name)

    component = robot

    # -- recording (doc/recording.md) ------------------------------------
    def record(self, path, compression=None):
        """Record the run to an MCAP file (morsim_world_record): before start."""
        self._lib.morsim_world_record(self.handle, _b(os.fspath(path)) if path else None,
                                      _b(compression) if compression else None)

    def set_start_time(self, unix_seconds):
        self._lib.morsim_world_set_start_time(self.handle, float(unix_seconds))

    def feed_stream(self, name, line):
        """A stream line for actuator `name`, as a stream writer's."""
        data = _b(line)
        self._lib.morsim_world_feed_stream(self.handle, _b(name), data, len(data))

    def feed_request(self, conn, line):
        """A service request line, as connection `conn`'s (answers go to the recording)."""
        data = _b(line)
        self._lib.morsim_world_feed_request(self.handle, int(conn), data, len(data))

    # -- running ---------------------------------------------------------
    def start(self):
        self._lib.morsim_world_start(self.handle)

    def run(self):
        """Run the world's own loop until `simulation quit` or a stop. Blocks
        (the GIL is released during the call)."""
        self._lib.morsim_world_run(self.handle)

    def step(self, n=1):
        self._lib.morsim_world_step(self.handle, int(n))

    def poll(self):
        return self._lib.morsim_world_poll(self.handle)

    def stop(self):
        self._lib.morsim_world_stop(self.handle)

    def stop_async(self):
        """Thread-safe: ask the running loop to stop. No-op if closed."""
        with self._free_lock:
            h = self._h
            if h:
                self._lib.morsim_world_stop_async(h)

    @property
    def quit_requested(self):
        return bool(self._lib.morsim_world_quit_requested(self.handle))

    # -- queries ---------------------------------------------------------
    @property
    def time(self):
        return self._lib.morsim_world_time(self.handle)

    @property
    def tick_count(self):
        return self._lib.morsim_world_tick_count(self.handle)

    @property
    def service_port(self):
        return self._lib.morsim_world_service_port(self.handle)

    @property
    def sync_port(self):
        return self._lib.morsim_world_sync_port(self.handle)

    @property
    def view_port(self):
        return self._lib.morsim_world_view_port(self.handle)

    def stream_port(self, name):
        return self._lib.morsim_world_stream_port(self.handle, _b(name))

    def get_pose(self, name):
        p = _lib.Pose()
        self._lib.morsim_object_get_pose(self.handle, _b(name), ctypes.byref(p))
        return p

    def _grow(self, call, start=4096, limit=64 << 20):
        size = start
        while True:
            buf = ctypes.create_string_buffer(size)
            try:
                n = call(buf, size)
            except BufferTooSmallError:
                if size >= limit:
                    raise
                size *= 4
                continue
            if n >= size:  # truncated by a library that reports the full length
                size = n + 1
                continue
            return buf.raw[:n].decode("utf-8")

    def request(self, line):
        """Handle one service request line in process; returns the answer
        line (with its newline)."""
        data = _b(line)
        if not data.endswith(b"\n"):
            data += b"\n"
        return self._grow(
            lambda buf, size: self._lib.morsim_world_request(self.handle, data, len(data), buf, size))

    def get_data(self, name):
        """The component's current record, decoded from JSON."""
        text = self._grow(
            lambda buf, size: self._lib.morsim_component_get_data(self.handle, _b(name), buf, size))
        return json.loads(text)


class Entity:
    """A robot or component of a world, addressed by name. Keeps the world
    alive."""

    def __init__(self, world, name):
        self.world = world
        self.name = name

    def __repr__(self):
        return "<morsim entity %s>" % self.name

    @property
    def pose(self):
        return self.world.get_pose(self.name)

    def set_pose(self, x=0.0, y=0.0, z=0.0, roll=0.0, pitch=0.0, yaw=0.0):
        p = _lib.Pose(x, y, z, roll, pitch, yaw)
        self.world._lib.morsim_object_set_pose(self.world.handle, _b(self.name), ctypes.byref(p))

    def set_property(self, prop, value):
        self.world._lib.morsim_object_set_property(
            self.world.handle, _b(self.name), _b(prop), _b(json.dumps(value)))

    def set_game_property(self, prop, value):
        """MORSE's builder properties(): a declared property is checked, any
        other name kept as a free game property (``Obstacle=True``)."""
        self.world._lib.morsim_object_set_game_property(
            self.world.handle, _b(self.name), _b(prop), _b(json.dumps(value)))

    def game_property(self, prop):
        """A free game property's value (NoPropertyError when there is none)."""
        w = self.world
        text = w._grow(lambda buf, size: w._lib.morsim_object_get_game_property(
            w.handle, _b(self.name), _b(prop), buf, size))
        return json.loads(text)

    def set_node(self, node):
        """This robot belongs to cluster node ``node`` (doc/cluster.md)."""
        self.world.set_robot_node(self.name, node)

    @property
    def node(self):
        """The node that owns this robot once started ("" outside a cluster)."""
        return self.world.robot_node(self.name)

    def set_frequency(self, hz):
        self.world._lib.morsim_component_set_frequency(self.world.handle, _b(self.name), float(hz))

    def set_level(self, level):
        self.world._lib.morsim_component_set_level(self.world.handle, _b(self.name), _b(level))

    def add_stream(self, port_hint=0):
        self.world._lib.morsim_component_add_stream(self.world.handle, _b(self.name), int(port_hint))

    def add_service(self):
        self.world._lib.morsim_component_add_service(self.world.handle, _b(self.name))

    def add_modifier(self, modifier, **params):
        """MORSE's ``alter(modifier, **params)`` (morsim_component_add_modifier):
        appended to the component's chain."""
        self.world._lib.morsim_component_add_modifier(
            self.world.handle, _b(self.name), _b(modifier), _b(json.dumps(params)))

    @property
    def stream_port(self):
        return self.world.stream_port(self.name)

    @property
    def data(self):
        return self.world.get_data(self.name)
