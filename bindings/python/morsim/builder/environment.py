"""MORSE's ``Environment`` (reference §5.4) for morsim: the object that names
the components (§5.3) and turns the script into one scene document
(doc/scene-format.md) that ``morsim_world_load_scene`` loads."""

import enum
import json
import logging
import sys

from ..errors import MorseBuilderError
from . import _core
from ._core import Robot, _close, _in_builder, _log_once, _name_from

logger = logging.getLogger("morsim.builder")

SCENE_VERSION = 1


class TimeStrategies(enum.IntEnum):
    """MORSE's time strategies (the value is MORSE's ``time_management``)."""

    BestEffort = 0
    FixedSimulationStep = 1


_STRATEGY_NAMES = {TimeStrategies.BestEffort: "realtime",
                   TimeStrategies.FixedSimulationStep: "fast"}


class Environment:
    """``Environment(filename, main_scene=None, fastmode=False,
    component_renaming=True, auto_tune_time=True)``.

    Constructing it names every component after its variable and builds the
    fully qualified names (``robot.pose``), exactly once, as MORSE does: so
    build the robots first, then the Environment.
    """

    def __init__(self, filename="empty", main_scene=None, fastmode=False,
                 component_renaming=True, auto_tune_time=True):
        if _core._state.environment is not None:
            logger.warning("a second Environment replaces the first one")
        _core._state.environment = self
        self._filename = str(filename)
        self.fastmode = bool(fastmode)
        self._auto_tune_time = bool(auto_tune_time)
        self._component_renaming = bool(component_renaming)
        self._created = False
        self._env = {}  # scene "environment" keys explicitly set
        self._properties = {}
        if main_scene is not None:
            _log_once("main_scene", "Environment(main_scene=...) accepted, no effect in morsim")

        # What exists now is named here; the runner names later objects.
        self._created_before = len(_core._state.components)
        self._handle_default_interface()
        if component_renaming:
            frame = _naming_frame(sys._getframe(0))
            try:
                if frame is not None:
                    _close(dict(frame.f_locals))
            finally:
                del frame
            self._rename_components()

    # ---------------------------------------------------------------- naming
    @staticmethod
    def _handle_default_interface():
        for robot in list(_core._state.components):
            if isinstance(robot, Robot) and getattr(robot, "default_interface", None):
                iface = robot.default_interface
                for child in robot._descendants():
                    if not child.is_morseable():
                        continue
                    if child._exportable and child._stream is None:
                        child.add_stream(iface)
                    if not child._services:
                        child.add_service(iface)

    @staticmethod
    def _rename_components():
        """robot.child.grandchild names from the basenames; a clash with any
        other component's current name gets ``_001``, ``_002``... on its last
        segment. A subtree without basename keeps its raw names. Passive
        objects' names are taken too (Blender names are unique)."""
        comps = _core._state.components
        others = _core._state.others

        def rename(cmpt, prefix):
            if not cmpt.basename:
                return
            taken = {c._name for c in comps if c is not cmpt}
            taken.update(o._name for o in others)
            fqn = prefix + [cmpt.basename]
            new = ".".join(fqn)
            i = 1
            while new in taken:
                fqn[-1] = "%s_%03d" % (cmpt.basename, i)
                new = ".".join(fqn)
                i += 1
            cmpt._name = new
            for child in cmpt.children:
                rename(child, fqn)

        for c in comps:
            if isinstance(c, Robot):
                rename(c, [])

    def name_from_namespace(self, namespace):
        """Name the unnamed components created after the Environment that
        are bound in ``namespace`` (e.g. a script's globals) and rebuild the
        names. ``morsim run`` calls it with the script's globals. Components
        created before are named as MORSE names them, by the Environment
        alone."""
        _name_from(namespace, among=_core._state.components[self._created_before:])
        if self._component_renaming:
            self._rename_components()

    # -------------------------------------------------------------- creation
    def create(self, name=None):
        """Finish the scene (MORSE calls it at the end of the script). Safe to
        call more than once."""
        for c in _core._state.components:
            hook = getattr(c, "after_renaming", None)
            if callable(hook):
                hook()
        if self._component_renaming:
            self._rename_components()
        self._created = True

    def scene(self):
        """The scene document (a dict, doc/scene-format.md)."""
        if not self._created:
            self.create()
        robots = []
        names = {}
        for c in _core._state.components:
            if c.name in names and names[c.name] is not c:
                raise MorseBuilderError("two components are both named %r" % c.name)
            names[c.name] = c
        late = set(map(id, _core._state.components[self._created_before:]))
        for c in _core._state.components:
            if isinstance(c, Robot):
                if not c.basename and id(c) in late and "." not in c.name:
                    # Created after the Environment and never named: MORSE
                    # kept its Blender name (MORSE's search-and-rescue test
                    # finds `victim = Victim()` as "Victim").
                    c.basename = c.name
                if not c.basename:
                    raise MorseBuilderError(
                        "the %s robot %r has no name: assign it to a local variable of the "
                        "function or script that creates the Environment, before creating it "
                        "(MORSE does not look at attributes or other functions), or give it "
                        "one (%s('name'))"
                        % (type(c).__name__, c.name, type(c).__name__))
                robots.append(c._robot_entry())
            elif c.robot_parent() is None:
                raise MorseBuilderError(
                    "%s %r is not attached to any robot: append it to one"
                    % (type(c).__name__, c.name))
            elif not c.basename or c.name.count(".") < 1 or not _named_path(c):
                raise MorseBuilderError(
                    "%s %r of robot %r has no name: assign it to a variable before "
                    "appending it, or give it one (%s('name'))"
                    % (type(c).__name__, c.name, c.robot_parent().name, type(c).__name__))
        placed = {"objects": [], "zones": []}
        for other in _core._state.others:
            place = getattr(other, "_passive_entry", None)
            if place is None:
                _log_once(("dropped", id(other)), "%s %s is not simulated yet: left out of the "
                          "scene", type(other).__name__, other.name)
            elif other.parent is None:  # under a robot: _robot_entry said it is left out
                if other.name in names:
                    raise MorseBuilderError("two objects are both named %r" % other.name)
                names[other.name] = other
                section, entry = place()
                placed[section].append(entry)
        env = {"name": self._filename}
        env.update(self._env)
        if self._auto_tune_time and "tick_rate" not in env:
            freqs = [c._frequency for c in _core._state.components if c._frequency]
            if freqs and max(freqs) > 60:
                env["tick_rate"] = max(freqs)
        if self._properties:
            env["properties"] = dict(self._properties)
        doc = {"morsim_scene": SCENE_VERSION, "environment": env, "robots": robots}
        doc.update({k: v for k, v in placed.items() if v})
        fleets = [f._entry() for f in _core._state.fleets]  # not MORSE (doc/fleet-streams.md)
        if fleets:
            doc["fleets"] = fleets
        if getattr(self, "_cluster", None):  # not MORSE (doc/cluster.md)
            doc["cluster"] = dict(self._cluster)
        for node, names in getattr(self, "_distribution", {}).items():  # configure_multinode
            by_name = {r["name"]: r for r in robots}
            for name in names:
                if name not in by_name:
                    raise MorseBuilderError("configure_multinode: node %r lists %r, which is not "
                                            "a robot of the scene (robots: %s)"
                                            % (node, name, ", ".join(sorted(by_name)) or "none"))
                by_name[name].setdefault("node", node)  # set_node() wins
        return doc

    def to_json(self, indent=2):
        return json.dumps(self.scene(), indent=indent)

    def save_scene(self, path):
        """Write the scene document to ``path`` (``morsim run path`` runs it)."""
        with open(path, "w", encoding="utf-8") as f:
            f.write(self.to_json())
            f.write("\n")

    def save(self, save_path=None):
        """MORSE saves a .blend; morsim writes the scene document instead."""
        if save_path:
            self.save_scene(save_path)
        else:
            _log_once("save", "Environment.save() without a path: nothing to write")

    # ------------------------------------------------------------------ time
    def set_time_strategy(self, strategy):
        try:
            strategy = TimeStrategies(strategy)
        except ValueError:
            raise ValueError("unknown time strategy %r (use TimeStrategies.BestEffort or "
                             "TimeStrategies.FixedSimulationStep)" % (strategy,)) from None
        self._env["time_strategy"] = _STRATEGY_NAMES[strategy]
        if strategy == TimeStrategies.FixedSimulationStep:
            self._auto_tune_time = False

    def simulator_frequency(self, base_frequency=60, logic_step_max=20, physics_step_max=20):
        if base_frequency <= 0:
            raise ValueError("base_frequency must be positive")
        self._env["tick_rate"] = base_frequency
        self._auto_tune_time = False

    def set_time_scale(self, slowdown_by=None, accelerate_by=None):
        if (slowdown_by is None) == (accelerate_by is None):
            raise ValueError("set_time_scale: give exactly one of slowdown_by, accelerate_by")
        scale = 1.0 / float(slowdown_by) if slowdown_by is not None else float(accelerate_by)
        if scale <= 0:
            raise ValueError("set_time_scale: the factor must be positive")
        self._env["time_scale"] = scale

    def use_relative_time(self, relative_time=True):
        self._env["relative_time"] = bool(relative_time)

    def use_internal_syncer(self):
        _log_once("use_internal_syncer", "use_internal_syncer(): morsim paces ticks itself; "
                  "no external syncer is started")

    def use_vsync(self, vsync="OFF"):
        _log_once("use_vsync", "use_vsync() accepted, no effect in morsim")

    def set_physics_step_sub(self, step_sub=2):
        _log_once("set_physics_step_sub", "set_physics_step_sub() accepted, no effect in morsim")

    # ------------------------------------------------------------ middleware
    def configure_stream_manager(self, datastream, **kwargs):
        if datastream != "socket":
            logger.warning("configure_stream_manager(%r): only 'socket' is supported; ignored",
                           datastream)
            return
        if "time_sync" in kwargs:
            self._env["time_sync"] = bool(kwargs.pop("time_sync"))
        if "sync_port" in kwargs:
            self._env["sync_port"] = int(kwargs.pop("sync_port"))
        if kwargs:
            logger.warning("configure_stream_manager: options ignored: %s",
                           ", ".join(sorted(kwargs)))

    def add_service(self, interface, *args, **kwargs):
        """Expose the simulator's own services (``simulation``, ``time``)
        through ``interface``. They are always on the socket, in MORSE and in
        morsim; another MORSE middleware is ignored with a warning (the
        scene runs as it would, without that way in), and a name MORSE does
        not know is an error, as it was in MORSE."""
        _core.check_service_middleware("Environment.add_service", interface)
        if interface != "socket":
            logger.warning("Environment.add_service(%r): morsim serves the simulator's services "
                           "on the socket only; %r ignored", interface, interface)

    configure_service = add_service

    def add_interface(self, interface, **kwargs):
        """MORSE's ``AbstractComponent.add_interface`` on the Environment:
        ``add_service(interface)`` (the simulator's services), then a stream,
        which the Environment does not have (MORSE logs that it has no
        classpath and carries on); stream options are ignored."""
        _core.check_service_middleware("Environment.add_interface", interface)
        self.add_service(interface)
        if kwargs:
            logger.debug("Environment.add_interface(%r): the environment has no stream; "
                         "options ignored: %s", interface, ", ".join(sorted(kwargs)))

    def configure_multinode(self, protocol="socket", server_address="localhost",
                            server_port="65000", distribution=None):
        """MORSE's multi-node setup: ``distribution`` ({node: [robot names]})
        becomes morsim's cluster (doc/cluster.md): the nodes, and each listed
        robot's node (as ``set_node``). MORSE's multinode server (protocol,
        address, port) is not used: morsim's nodes meet over DDS, each started
        with ``--node`` (or all at once with ``morsim cluster``)."""
        _log_once("configure_multinode", "configure_multinode(): the nodes meet over DDS, not "
                  "through a %s server at %s:%s (doc/cluster.md)", protocol, server_address,
                  server_port)
        if distribution is None:
            return
        nodes = [str(n) for n in distribution]
        block = dict(getattr(self, "_cluster", None) or {})
        self.set_cluster(nodes=nodes)  # checks the names
        block["nodes"] = nodes
        self._cluster = block
        self._distribution = {str(n): [str(r) for r in robots]
                              for n, robots in distribution.items()}

    # --------------------------------------------------------------- cluster
    def set_cluster(self, nodes=None, rule=None, cell=None, time=None, skew=None, lease=None,
                    domain=None):
        """One scene over several processes (not a MORSE call; doc/cluster.md):
        the scene's ``"cluster"`` block. ``nodes`` (a list, or "a,b") and
        ``rule`` ("hash": a hash of the robot's name, or "grid": stripes
        ``cell`` m wide along x) give robots without ``set_node()`` their
        node; ``time`` is "lockstep" or "free" (at most ``skew`` ticks
        ahead); ``lease`` (s) and ``domain`` (DDS) as the server's
        --cluster-lease and --cluster-domain. Each call replaces the block;
        arguments left None are left out (the library's defaults)."""
        if isinstance(nodes, str):
            nodes = [n for n in nodes.split(",")]
        block = {}
        if nodes is not None:
            nodes = [str(n) for n in nodes]
            for n in nodes:
                if not _core._NODE_NAME.match(n):
                    raise ValueError("set_cluster: invalid node name %r (1 to 31 bytes of A-Z, "
                                     "a-z, 0-9, '_' and '-')" % (n,))
            if len(set(nodes)) != len(nodes):
                raise ValueError("set_cluster: a node is given twice in %r" % (nodes,))
            block["nodes"] = nodes
        if rule is not None:
            if rule not in ("hash", "grid"):
                raise ValueError("set_cluster: rule %r is not 'hash' or 'grid'" % (rule,))
            if not nodes:
                raise ValueError("set_cluster: rule %r needs nodes to choose from" % (rule,))
            block["rule"] = rule
        if cell is not None:
            if rule != "grid":
                raise ValueError("set_cluster: cell is for rule='grid' only")
            block["cell"] = float(cell)
        elif rule == "grid":
            raise ValueError("set_cluster: rule='grid' needs cell (the stripe width, m)")
        if time is not None:
            if time not in ("lockstep", "free"):
                raise ValueError("set_cluster: time %r is not 'lockstep' or 'free'" % (time,))
            block["time"] = time
        if skew is not None:
            if time != "free":
                raise ValueError("set_cluster: skew is for time='free' only")
            block["skew"] = int(skew)
        if lease is not None:
            block["lease"] = float(lease)
        if domain is not None:
            block["domain"] = int(domain)
        self._cluster = block

    # ----------------------------------------------------------- environment
    def properties(self, **kwargs):
        """Environment properties (``longitude``, ``latitude``, ``altitude``,
        ``angle_against_north``, ``UTMXOffset``...)."""
        self._properties.update(kwargs)

    def property_value(self, name):
        return self._properties.get(name)

    def set_gravity(self, gravity=9.81):
        if isinstance(gravity, bool) or not isinstance(gravity, (int, float)):
            raise TypeError("set_gravity expects a number, got %r" % (gravity,))
        self._env["gravity"] = float(gravity)

    def set_log_level(self, component, level):
        logging.getLogger("morsim.builder").debug("set_log_level(%r, %r) ignored", component, level)
        _log_once("set_log_level", "Environment.set_log_level() accepted, no effect (use "
                  "morsim run --log-level)")

    # ------------------------------------------------------------ CameraFP
    # MORSE's viewer camera: nothing is drawn, but the `simulation`
    # camarafp services read and write it (scene "environment.camera").
    def _camera(self, key, value):
        self._env.setdefault("camera", {})[key] = value

    @staticmethod
    def _camera_vec(name, value):
        try:
            vals = [float(v) for v in value]
        except (TypeError, ValueError):
            vals = None
        if vals is None or len(vals) != 3:
            raise TypeError("%s expects a list of 3 numbers, got %r" % (name, value))
        return vals

    def set_camera_location(self, location):
        """Where the CameraFP is, [x, y, z] (MORSE's default [5, -5, 5])."""
        self._camera("location", self._camera_vec("set_camera_location", location))

    def set_camera_rotation(self, rotation):
        """The CameraFP's Euler XYZ rotation in radians (default [0.7854, 0, 0.7854])."""
        self._camera("rotation", self._camera_vec("set_camera_rotation", rotation))

    def set_camera_clip(self, clip_start=0.1, clip_end=100):
        """The CameraFP's near and far clip distances, in metres."""
        self._camera("clip_start", float(clip_start))
        self._camera("clip_end", float(clip_end))

    def set_camera_focal_length(self, focal_length=20.0):
        """The CameraFP's focal length in mm (its projection matrix)."""
        self._camera("focal_length", float(focal_length))

    def place_camera(self, location):
        logger.warning("`place_camera` is deprecated, use `set_camera_location` instead")
        self.set_camera_location(location)

    def aim_camera(self, rotation):
        logger.warning("`aim_camera` is deprecated, use `set_camera_rotation` instead")
        self.set_camera_rotation(rotation)

    # Viewer and Blender options: accepted, one log line each, no effect.
    def _viewer(self, name):
        _log_once(name, "%s() is a viewer option: accepted, no effect (morsim is headless)", name)


_VIEWER_OPTIONS = [
    "set_camera_speed", "show_framerate", "show_physics",
    "show_debug_properties", "set_horizon_color", "set_ambient_color", "enable_mist",
    "set_mist_settings", "set_material_mode", "set_viewport", "fullscreen", "set_stereo",
    "set_animation_record", "select_display_camera", "set_background_scene", "set_auto_start",
    "set_debug", "set_viewport_shading", "set_rendering_resolution",
]


def _viewer_method(name):
    def method(self, *args, **kwargs):
        self._viewer(name)

    method.__name__ = name
    method.__doc__ = "Viewer option: accepted, no effect in morsim."
    return method


for _n in _VIEWER_OPTIONS:
    setattr(Environment, _n, _viewer_method(_n))
del _n


def _naming_frame(frame):
    """The frame whose local variables name the robots, found as MORSE's
    ``Environment._rename_components`` finds it: the caller of the outermost
    ``__init__`` on the stack, which is ``Environment.__init__`` itself unless
    a subclass's ``__init__`` (or any other) encloses the call. The search
    ends at the script's top level, where MORSE's stack ended; ``frame`` is
    ``Environment.__init__``'s."""
    frames = []
    while frame is not None:
        frames.append(frame)
        if frame.f_code.co_name == "<module>" and not _in_builder(frame):
            break
        frame = frame.f_back
    outermost = max(i for i, f in enumerate(frames) if f.f_code.co_name == "__init__")
    return frames[outermost + 1] if outermost + 1 < len(frames) else None


def _named_path(c):
    """True if every component from ``c`` up to its robot has a basename
    (otherwise the name was not rebuilt)."""
    while c is not None:
        if not c.basename:
            return False
        if isinstance(c, Robot):
            return True
        c = c.parent
    return False


def load_scene_file(path):
    """Read a scene document written by save_scene()."""
    with open(path, encoding="utf-8") as f:
        scene = json.load(f)
    if not isinstance(scene, dict) or "morsim_scene" not in scene:
        raise MorseBuilderError("%s is not a morsim scene document" % path)
    return scene
