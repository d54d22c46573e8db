"""The component model behind ``morsim.builder`` (MORSE reference §5.2, §5.3).

Nothing here talks to the library except through ``morsim.catalogue``: the
support check at construction (``require_supported``) and the types'
descriptions the classes, their docstrings and property checks come from. Components are collected in a
module-level list, as MORSE's ``AbstractComponent.components`` is, and the
:class:`~morsim.builder.environment.Environment` turns them into one scene
document (doc/scene-format.md).
"""

import json
import logging
import math
import os
import re
import sys

from .. import catalogue
from ..errors import MorseBuilderError, MorseBuilderUnexportableError, NotSupportedError

logger = logging.getLogger("morsim.builder")

_PKG_DIR = os.path.dirname(os.path.abspath(__file__))

# A cluster node's name (doc/cluster.md; morsim__node_name_valid).
_NODE_NAME = re.compile(r"[A-Za-z0-9_-]{1,31}\Z")


class _State:
    def __init__(self):
        self.components = []  # every component created, in creation order
        self.others = []  # passive objects, zones, meshes (not simulated yet)
        self.environment = None
        self.raw_names = {}  # class name -> count, for Blender-like raw names
        self.logged = set()  # one log line per ignored option
        self.fleets = []  # morsim.builder.fleet.Fleet (not MORSE), in creation order


_state = _State()


def reset_scene():
    """Forget every component and the environment (a fresh builder script).
    Not part of MORSE's API; used by ``morsim run`` and tests."""
    global _state
    _state = _State()


def current_environment():
    """The last Environment constructed since the last reset, or None."""
    return _state.environment


def _log_once(key, msg, *args):
    if key not in _state.logged:
        _state.logged.add(key)
        logger.info(msg, *args)


def _raw_name(base):
    n = _state.raw_names.get(base, 0)
    _state.raw_names[base] = n + 1
    return base if n == 0 else "%s.%03d" % (base, n)


def _check_name(value):
    if not isinstance(value, str):
        raise TypeError("component name must be a string, not %r" % (value,))
    if "." in value:
        raise SyntaxError("Invalid component name: <%s>. Dots are not allowed." % value)


def _in_builder(frame):
    return os.path.abspath(frame.f_code.co_filename).startswith(_PKG_DIR + os.sep)


def _frame_namespace(frame):
    """The caller's locals, plus ``self.__dict__`` when the caller is a method,
    the attributes first (MORSE's ``append``: "some silly guy decided to write
    a class to describe a robot")."""
    names = dict(frame.f_locals)
    me = names.get("self")
    if me is not None and hasattr(me, "__dict__"):
        merged = dict(vars(me))
        merged.update(names)
        names = merged
    return names


def _name_from(namespace, only=None, among=None):
    """Give every unnamed component bound in ``namespace`` (or only ``only``,
    or only those in ``among``) its variable name, the first binding winning."""
    for var, value in namespace.items():
        if isinstance(value, AbstractComponent) and not value.basename:
            if only is not None and value is not only:
                continue
            if among is not None and value not in among:
                continue
            if var.startswith("__") or "." in var:
                continue
            value.basename = var


def _close(namespace):
    """MORSE's ``close_context``: every builder object bound in ``namespace``
    that was never appended to another and has no name yet is named after
    its variable, as ``obj.name = var`` would (so a second robot bound to
    ``m`` is ``m.001`` until the Environment makes it ``m_001``). Passive
    objects and zones too: MORSE's gripper test grabs ``tape1 =
    PassiveObject(prefix='BlackVideotape')`` as ``'tape1'``. Appended
    components are left alone: ``append`` named them, or nothing will."""
    for var, value in namespace.items():
        if not isinstance(value, AbstractComponent):
            continue
        if value.parent is not None or value.basename:
            continue
        if var.startswith("__"):
            continue
        value.name = var


# MORSE's middlewares with a service manager (builder/data.py,
# MORSE_SERVICE_DICT); morsim has the socket one.
SERVICE_MIDDLEWARES = ("socket", "ros", "yarp", "yarp_json", "pocolibs")


def check_service_middleware(call, interface):
    """MORSE looked ``interface`` up in its table and failed with a KeyError
    on a name it did not know; say which names it knows instead."""
    if interface not in SERVICE_MIDDLEWARES:
        raise MorseBuilderError("%s(%r): MORSE has no service middleware %r (it has: %s)"
                                % (call, interface, interface, ", ".join(SERVICE_MIDDLEWARES)))


# ------------------------------------------------------------------ poses

def euler_to_matrix(rx, ry, rz):
    """R = Rz * Ry * Rx (Blender's XYZ Euler order)."""
    cx, sx = math.cos(rx), math.sin(rx)
    cy, sy = math.cos(ry), math.sin(ry)
    cz, sz = math.cos(rz), math.sin(rz)
    return [
        [cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx],
        [sz * cy, sz * sy * sx + cz * cx, sz * sy * cx - cz * sx],
        [-sy, cy * sx, cy * cx],
    ]


def matrix_to_euler(m):
    """Inverse of euler_to_matrix (XYZ order), angles in radians."""
    sy = -m[2][0]
    sy = max(-1.0, min(1.0, sy))
    ry = math.asin(sy)
    if abs(sy) < 1.0 - 1e-12:
        rx = math.atan2(m[2][1], m[2][2])
        rz = math.atan2(m[1][0], m[0][0])
    else:  # gimbal lock: put everything on z
        rx = 0.0
        rz = math.atan2(-m[0][1], m[1][1])
    return [rx, ry, rz]


def _matmul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def _matvec(a, v):
    return [sum(a[i][k] * v[k] for k in range(3)) for i in range(3)]


def _clean(v):
    return [0.0 if abs(x) < 1e-15 else float(x) for x in v]


# -------------------------------------------------------------- components

class AbstractComponent:
    """What every builder object shares: a name, a place in the tree, a pose
    relative to its parent, Blender-style game properties and middleware
    configuration."""

    _kind = None  # catalogue.ROBOT / SENSOR / ACTUATOR; None: not simulated
    _morsim_type = None  # the library's type name
    _exportable = True

    # MORSE's class attribute, kept for scripts that look at it.
    @classmethod
    def _all(cls):
        return list(_state.components)

    def __init__(self, name=None, raw_name=None):
        self.basename = None
        self.parent = None
        self.children = []
        self._name = _raw_name(raw_name or type(self).__name__)
        self._location = [0.0, 0.0, 0.0]
        self._rotation = [0.0, 0.0, 0.0]
        self._scale = [1.0, 1.0, 1.0]
        self._properties = {}
        self._frequency = None
        self._level = None
        self._stream = None
        self._services = False
        self._modifiers = []  # alter(...): [{"name", "properties"}], in order
        if self._kind is not None:
            _state.components.append(self)
        else:
            _state.others.append(self)
        if name:
            self.name = name

    # -- names -----------------------------------------------------------
    @property
    def name(self):
        return self._name

    @name.setter
    def name(self, value):
        if value:
            _check_name(value)
            self.basename = value
            # Blender keeps object names unique: a taken name gets ".001".
            taken = {c._name for c in _state.components + _state.others if c is not self}
            name, i = value, 1
            while name in taken:
                name = "%s.%03d" % (value, i)
                i += 1
            self._name = name

    def __str__(self):
        return self._name

    def __repr__(self):
        return "<%s %s>" % (type(self).__name__, self._name)

    @staticmethod
    def close_context(level=1):
        """Name every component of the frame ``level`` levels up (1: the
        caller) that is bound to one of its local variables, was never
        appended and has no name yet, after that variable (MORSE's rule:
        locals only, not ``self``'s attributes)."""
        frame = sys._getframe(level)
        try:
            _close(dict(frame.f_locals))
        finally:
            del frame

    # -- tree --------------------------------------------------------------
    def append(self, obj, child=None, level=1):
        """Make ``obj`` a child of this component. If the caller (``level``
        frames up) has a variable bound to ``obj`` and ``obj`` has no name yet,
        the variable name becomes its name."""
        if not isinstance(obj, AbstractComponent):
            raise TypeError("append() expects a builder component, not %r" % (obj,))
        if obj is self:
            raise MorseBuilderError("cannot append %s to itself" % self._name)
        if child is not None:
            logger.warning("%s.append(%s, child=%r): morsim models have no sub-objects; "
                           "appended to %s itself", self._name, obj._name, child, self._name)
        if obj.parent is not None and obj in obj.parent.children:
            obj.parent.children.remove(obj)
        obj.parent = self
        self.children.append(obj)
        frame = sys._getframe(level)
        try:
            _name_from(_frame_namespace(frame), only=obj)
        finally:
            del frame

    def get_child(self, name, *args, **kwargs):
        for c in self.children:
            if c.name == name or c.basename == name:
                return c
        return None

    def _descendants(self):
        for c in self.children:
            yield c
            yield from c._descendants()

    def robot_parent(self):
        p = self.parent
        while p is not None and not isinstance(p, Robot):
            p = p.parent
        return p

    # -- pose --------------------------------------------------------------
    @property
    def location(self):
        return list(self._location)

    @location.setter
    def location(self, xyz):
        self._location = [float(v) for v in xyz]

    @property
    def rotation_euler(self):
        return list(self._rotation)

    @rotation_euler.setter
    def rotation_euler(self, xyz):
        self._rotation = [float(v) for v in xyz]

    @property
    def scale(self):
        return list(self._scale)

    @scale.setter
    def scale(self, xyz):
        self._scale = [float(v) for v in xyz]

    def translate(self, x=0.0, y=0.0, z=0.0):
        """Add (x, y, z) metres to the location, in the parent frame."""
        self._location = [self._location[0] + x, self._location[1] + y, self._location[2] + z]

    def rotate(self, x=0.0, y=0.0, z=0.0):
        """Add (x, y, z) radians to the Euler (XYZ) rotation."""
        self._rotation = [self._rotation[0] + x, self._rotation[1] + y, self._rotation[2] + z]

    # -- properties --------------------------------------------------------
    def properties(self, **kwargs):
        """Create or set game properties (by their Blender names, e.g.
        ``ControlType='Position'``). The properties the library describes
        for this type are checked here (type, range, length), as the library
        checks them when the scene loads."""
        desc = catalogue.description(self._morsim_type) if self._morsim_type else None
        for k, v in kwargs.items():
            if not isinstance(v, (bool, int, float, str)) and v is not None:
                if isinstance(v, (list, tuple, dict)):
                    pass  # JSON-representable; the library decides
                else:
                    raise TypeError("property %s=%r: only bool, int, float, str (or JSON "
                                    "lists/objects) can be stored" % (k, v))
            if desc is not None:
                catalogue.check_property(type(self).__name__, desc, k, v)
            self._properties[k] = v

    def property_value(self, name):
        return self._properties.get(name)

    def frequency(self, frequency=None, delay=0):
        """Run the component at ``frequency`` Hz."""
        if frequency:
            if frequency <= 0:
                raise ValueError("frequency must be positive")
            self._frequency = float(frequency) if not float(frequency).is_integer() else int(frequency)

    def level(self, level):
        """Set the abstraction level (e.g. ``'integrated'``)."""
        self._level = str(level)

    # -- middleware ----------------------------------------------------------
    def add_stream(self, datastream, method=None, path=None, classpath=None, direction=None,
                   **kwargs):
        """``add_stream('socket', port=N)``: a socket stream; ``port`` is a
        hint (the next free port above it is used if it is taken)."""
        if datastream != "socket":
            logger.warning("%s: '%s' streams are not supported by morsim (socket only); "
                           "stream ignored", self._name, datastream)
            return
        if not self._exportable:
            raise MorseBuilderUnexportableError(
                "%s (%s) cannot be exported through a datastream" % (self._name, type(self).__name__))
        if self._kind not in (catalogue.SENSOR, catalogue.ACTUATOR):
            raise MorseBuilderError("%s: only sensors and actuators have streams" % self._name)
        if method or path or classpath:
            logger.warning("%s: add_stream(method=..., path=..., classpath=...) is ignored; "
                           "morsim uses the component's own serialiser", self._name)
        port = kwargs.pop("port", None)
        if kwargs:
            logger.debug("%s: add_stream options ignored by the socket middleware: %s",
                         self._name, ", ".join(sorted(kwargs)))
        if port is not None:
            port = int(port)
            if not 0 <= port <= 65535:
                raise ValueError("%s: stream port %d out of range" % (self._name, port))
        self._stream = {"port": port or 0}

    def configure_mw(self, datastream, method=None, path=None, component=None):
        return self.add_stream(datastream, method, path)

    def add_service(self, interface, component=None, config=None):
        """``add_service('socket')``: expose the component's services."""
        target = component if isinstance(component, AbstractComponent) else self
        if config is None:
            check_service_middleware("%s.add_service" % type(self).__name__, interface)
        if interface != "socket":
            logger.warning("%s: '%s' services are not supported by morsim (socket only); "
                           "ignored", target._name, interface)
            return
        target._services = True

    configure_service = add_service

    def add_interface(self, interface, **kwargs):
        """add_service() plus add_stream() (the stream only if exportable)."""
        self.add_service(interface)
        if self._exportable and self._kind in (catalogue.SENSOR, catalogue.ACTUATOR):
            self.add_stream(interface, **kwargs)

    def alter(self, modifier_name=None, classpath=None, direction=None, **kwargs):
        """``alter('Noise', pos_std=0.1, rot_std=0.05)``: add a modifier (MORSE's
        name) with its parameters; modifiers run in the order they were added.
        The library checks the parameters (names, types, ranges) when the
        scene loads. A modifier morsim does not have for this component, a
        custom ``classpath`` and a ``direction`` the component does not have
        raise NotSupportedError."""
        cls = type(self).__name__
        by_class = (catalogue.modifier_for_classpath(self._morsim_type, classpath)
                    if classpath and self._morsim_type else None)
        if by_class:  # alter(classpath='morse.modifiers.odometry_noise.OdometryNoiseModifier')
            modifier_name, classpath = by_class, None
        if classpath:
            raise NotSupportedError(
                "%s.alter(%r, classpath=%r): custom modifier classes are not supported by "
                "morsim; use a modifier name such as 'Noise'" % (cls, modifier_name, classpath))
        if not modifier_name:
            raise NotSupportedError("%s.alter(): give the modifier's name (e.g. 'Noise')" % cls)
        own = {catalogue.SENSOR: "OUT", catalogue.ACTUATOR: "IN"}.get(self._kind)
        if own is None:
            raise NotSupportedError("%s.alter(%r): only sensors and actuators have modifiers"
                                    % (cls, modifier_name))
        if direction and direction != own:
            raise NotSupportedError("%s.alter(%r, direction=%r): a %s's modifiers are %s"
                                    % (cls, modifier_name, direction,
                                       "sensor" if own == "OUT" else "actuator", own))
        desc = catalogue.description(self._morsim_type) if self._morsim_type else None
        known = desc.get("modifiers") if desc else None
        if known is not None and modifier_name not in known:
            raise NotSupportedError(
                "%s.alter(%r): morsim has no %r modifier for %s (%s)"
                % (cls, modifier_name, modifier_name, self._morsim_type,
                   "it has: " + ", ".join(known) if known else "it has none yet"))
        for k, v in kwargs.items():
            try:
                json.dumps(v)
            except (TypeError, ValueError):
                raise TypeError("%s.alter(%r, %s=%r): parameters must be numbers, strings, "
                                "booleans or dictionaries of them" % (cls, modifier_name, k, v))
        entry = {"name": modifier_name}
        if kwargs:
            entry["properties"] = dict(kwargs)
        self._modifiers.append(entry)

    configure_modifier = alter

    def add_overlay(self, datastream, overlay, config=None, **kwargs):
        raise NotSupportedError("%s.add_overlay(): service overlays are not supported yet by morsim"
                                % type(self).__name__)

    # -- accepted, no effect (no renderer, no Blender) -----------------------
    def _ignored(self, what):
        _log_once(what, "%s is a Blender/viewer option: accepted, no effect in morsim", what)

    def set_color(self, r=0.1, g=0.1, b=0.1):
        self._ignored("set_color()")

    def profile(self):
        self._ignored("profile()")

    def morseable(self, calling_module=None):
        pass

    def is_morseable(self):
        return self._kind in (catalogue.SENSOR, catalogue.ACTUATOR)

    def select(self):
        pass

    def append_meshes(self, *args, **kwargs):
        self._ignored("append_meshes()")
        return []

    def append_collada(self, *args, **kwargs):
        self._ignored("append_collada()")
        return []

    # -- scene document ------------------------------------------------------
    def _pose_in_robot(self):
        """(translate, rotate) of this component relative to its robot,
        composing the poses of intermediate components."""
        chain = []
        c = self
        while c is not None and not isinstance(c, Robot):
            chain.append(c)
            c = c.parent
        if len(chain) == 1:
            return _clean(self._location), _clean(self._rotation)
        rot = euler_to_matrix(0.0, 0.0, 0.0)
        pos = [0.0, 0.0, 0.0]
        for node in reversed(chain):  # from the robot's child down to self
            r = euler_to_matrix(*node._rotation)
            t = _matvec(rot, node._location)
            pos = [pos[i] + t[i] for i in range(3)]
            rot = _matmul(rot, r)
        return _clean(pos), _clean(matrix_to_euler(rot))

    def _component_entry(self):
        t, r = self._pose_in_robot()
        entry = {"name": self._name, "type": self._morsim_type, "translate": t, "rotate": r}
        if self.parent is not None and not isinstance(self.parent, Robot):
            # mounted on another component (ptu.append(camera)): moves with its joints
            entry["parent"] = self.parent._name
        if self._frequency is not None:
            entry["frequency"] = self._frequency
        if self._level is not None:
            entry["level"] = self._level
        if self._properties:
            entry["properties"] = dict(self._properties)
        if self._stream is not None:
            entry["stream"] = dict(self._stream)
        entry["services"] = bool(self._services)
        if self._modifiers:
            entry["modifiers"] = [dict(m) for m in self._modifiers]
        return entry


class _Catalogued(AbstractComponent):
    """A class of MORSE's catalogue: checked against the library's registry
    when constructed."""

    def __init__(self, name=None, *args, **kwargs):
        cls = type(self)
        catalogue.require_supported(cls._catalogue_name, cls._morsim_type, cls._kind)
        if args or kwargs:
            logger.debug("%s(%s): extra constructor arguments ignored", cls.__name__,
                         ", ".join([repr(a) for a in args] + sorted(kwargs)))
        AbstractComponent.__init__(self, name, raw_name=cls._catalogue_name)


class Robot(AbstractComponent):
    """A robot (MORSE's ``Robot(filename, name=None, blender_object_name=None)``).
    Use the catalogue classes (``ATRV()``...); a bare ``Robot('model.blend')``
    has no morsim type."""

    _kind = catalogue.ROBOT

    def __init__(self, filename=None, name=None, blender_object_name=None):
        if type(self)._morsim_type is None:
            raise NotSupportedError(
                "Robot(%r): morsim has no Blender models; use a catalogue robot class "
                "such as ATRV()" % (filename,))
        AbstractComponent.__init__(self, name)
        self.default_interface = None

    def add_default_interface(self, stream):
        """Every sensor and actuator of this robot gets ``stream`` streams and
        services when the Environment is constructed (unless configured)."""
        self.default_interface = stream

    def set_friction(self, friction):
        self._properties["friction"] = self._body_setting("friction", friction)

    def set_mass(self, mass):
        self._properties["mass"] = self._body_setting("mass", mass)

    def set_kinematic(self, kinematic=True):
        """morsim's kinematic ground mode (not a MORSE call): no rigid-body
        solve; the commanded velocities are integrated on the ground plane,
        the robot collides as a disc with other kinematic robots and with
        its shape against static geometry, and every sensor and actuator
        works as usual (the scene's ``"kinematic": true``)."""
        self._kinematic = bool(kinematic)

    def set_node(self, node):
        """The cluster node that simulates this robot (not a MORSE call;
        doc/cluster.md): the scene's ``"node": "a"`` on the robot. Every
        node loads the same scene; a world that is not a node runs it all."""
        node = str(node)
        if not _NODE_NAME.match(node):
            raise ValueError("%s.set_node(%r): a node name is 1 to 31 bytes of A-Z, a-z, 0-9, "
                             "'_' and '-'" % (type(self).__name__, node))
        self._node = node

    def _body_setting(self, name, value):
        """``value`` as a float, checked against the range the library
        describes for robot bodies (ValueError outside it)."""
        value = float(value)
        desc = catalogue.description(self._morsim_type) if self._morsim_type else None
        if desc is not None:
            catalogue.check_body(type(self).__name__, desc, name, value)
        return value

    def _physics_hint(self, what):
        _log_once(what, "%s: physics hint accepted, no effect in morsim", what)

    def make_ghost(self, alpha=0.3):
        """MORSE makes the robot and its parts transparent with no collision:
        it passes through everything and range sensors do not see it.
        morsim's robots always collide and are seen, so a ghost would push
        the robot it shadows: refused rather than ignored."""
        raise NotSupportedError(
            "%s.make_ghost(): morsim cannot simulate a ghost robot yet (MORSE's ghost has no "
            "collisions and is invisible to range sensors; morsim's %s would still collide and "
            "be seen)" % (type(self).__name__, self._name))

    def set_rigid_body(self):
        self._physics_hint("set_rigid_body()")

    def set_dynamic(self):
        self._physics_hint("set_dynamic()")

    def set_no_collision(self):
        self._physics_hint("set_no_collision()")

    def set_static(self):
        self._physics_hint("set_static()")

    def set_physics_type(self, physics_type="RIGID_BODY"):
        self._physics_hint("set_physics_type()")

    def set_collision_bounds(self):
        self._physics_hint("set_collision_bounds()")

    def set_use_record_animation(self):
        self._physics_hint("set_use_record_animation()")

    def make_grasper(self, obj_name):
        raise NotSupportedError("Robot.make_grasper(): grasping is not supported yet by morsim")

    def make_external(self):
        """MORSE hands an external robot to another simulation node (its
        ``Robot_Tag`` becomes ``External_Robot_Tag``: no streams of its own,
        its pose set by the node that simulates it). morsim has one node."""
        raise NotSupportedError(
            "%s.make_external(): multi-node simulation is not supported by morsim: no other "
            "node would move %s (remove the call to simulate the robot here)"
            % (type(self).__name__, self._name))

    def _robot_entry(self):
        entry = {
            "name": self._name,
            "type": self._morsim_type,
            "translate": _clean(self._location),
            "rotate": _clean(self._rotation),
        }
        if self._properties:
            entry["properties"] = dict(self._properties)
        entry["services"] = bool(self._services)
        if getattr(self, "_kinematic", False):
            entry["kinematic"] = True
        if getattr(self, "_node", None):
            entry["node"] = self._node
        comps = []
        for c in self._descendants():
            if c._kind in (catalogue.SENSOR, catalogue.ACTUATOR):
                comps.append(c._component_entry())
            else:
                logger.warning("%s: %s under robot %s is not simulated (only sensors and "
                               "actuators can be children of a robot)", c._name,
                               type(c).__name__, self._name)
        entry["components"] = comps
        return entry


class GroundRobot(Robot):
    """A robot that stays on the ground (MORSE sets ``GroundRobot=True``; the
    library's robot type carries that itself)."""


class WheeledRobot(GroundRobot):
    """A robot with physical wheels (Pioneer3DX, SegwayRMP400)."""


class SensorCreator(AbstractComponent):
    _kind = catalogue.SENSOR

    def __init__(self, name=None, *args, **kwargs):
        if type(self)._morsim_type is None:
            raise NotSupportedError("%s: custom sensor classes are not supported by morsim"
                                    % type(self).__name__)
        AbstractComponent.__init__(self, name)


class ActuatorCreator(AbstractComponent):
    _kind = catalogue.ACTUATOR

    def __init__(self, name=None, *args, **kwargs):
        if type(self)._morsim_type is None:
            raise NotSupportedError("%s: custom actuator classes are not supported by morsim"
                                    % type(self).__name__)
        AbstractComponent.__init__(self, name)


class _CameraRotate:
    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        # MORSE's VideoCamera pre-rotates its Empty (rotate(x=pi/2, z=pi/2),
        # then the permuted rotate(z=pi)): its frame is x right, y down,
        # z forward, looking along the parent's +X.
        self._rotation = [math.pi / 2, math.pi, math.pi / 2]

    def rotate(self, x=0.0, y=0.0, z=0.0):
        """MORSE's cameras permute rotate(): x -> z, y -> x, z -> y."""
        AbstractComponent.rotate(self, y, z, x)


class _LaserArc:
    """MORSE's LaserSensorWithArc (Sick, Hokuyo, SickLDMRS, Infrared, VelodyneRayCast)."""

    def create_laser_arc(self):
        """MORSE made the arc of rays, a child mesh ``Arc_<window>``, from the
        scanner's properties (resolution, scan_window and, when all three are
        set, layers, layer_separation and layer_offset). morsim builds the same
        rays from the same properties when the scene starts, so this does
        nothing and may be called any number of times, before or after
        ``properties(...)``. Returns None (MORSE returned the arc's Blender
        object)."""
        return None


def _is_laser(name):
    """A builder class of the library's LaserScanner family (its type
    reports MORSE's class LaserScanner)."""
    d = catalogue.description(catalogue.ALIASES.get(name, name))
    return d is not None and d.get("morse_class") in ("LaserScanner", "LaserScannerRotationZ")


def _make_class(name, base_cls, kind, extra_bases=()):
    type_name = catalogue.ALIASES.get(name, name)
    attrs = {
        "__doc__": catalogue.docstring(name, kind, catalogue.description(type_name)),
        "__module__": "morsim.builder",
        "_catalogue_name": name,
        "_morsim_type": type_name,
        "_kind": kind,
        "_exportable": name not in catalogue.UNEXPORTABLE,
    }
    bases = tuple(extra_bases) + (_Catalogued, base_cls)
    return type(name, bases, attrs)


def _robot_class(name, base):
    base_cls = {"ground": GroundRobot, "wheeled": WheeledRobot}.get(base, Robot)
    cls = _make_class(name, base_cls, catalogue.ROBOT)

    def __init__(self, name=None, *args, **kwargs):
        _Catalogued.__init__(self, name, *args, **kwargs)
        self.default_interface = None

    cls.__init__ = __init__
    return cls


class _ArmatureModel:
    """MORSE's ``Armature(name=None, armature_name=None, model_name=None)``.

    morsim has no Blender models and one armature, MORSE's ``kuka_lwr``
    (what ``KukaLWR()`` builds), so ``Armature(model_name="kuka_lwr")`` is a
    KukaLWR and any other armature is not supported."""

    def __init__(self, name=None, armature_name=None, model_name=None):
        if not armature_name and not model_name:
            raise MorseBuilderError("You need to specify either the name of an armature or a "
                                    "Blender model in order to create an armature actuator.")
        if model_name != "kuka_lwr" or armature_name:
            raise NotSupportedError(
                "Armature(armature_name=%r, model_name=%r): morsim has no Blender models; the "
                "one armature it simulates is MORSE's kuka_lwr (KukaLWR(), or "
                "Armature(model_name='kuka_lwr'))" % (armature_name, model_name))
        catalogue.require_supported("KukaLWR", "KukaLWR", catalogue.ACTUATOR)
        self._morsim_type = "KukaLWR"
        AbstractComponent.__init__(self, name, raw_name="Armature")


def build_catalogue():
    """{name: class} for every class of MORSE's catalogue and every type the
    library implements; kinds, robot bases and docstrings come from the
    library where it implements the type (morsim.catalogue)."""
    out = {}
    for name in catalogue.class_names():
        kind = catalogue.kind_of(name)
        if kind == catalogue.ROBOT:
            out[name] = _robot_class(name, catalogue.robot_base(name))
        elif kind == catalogue.SENSOR:
            extra = (_CameraRotate,) if name in catalogue.CAMERAS else ()
            if _is_laser(name):
                extra += (_LaserArc,)
            out[name] = _make_class(name, SensorCreator, kind, extra)
        elif kind == catalogue.ACTUATOR:
            extra = (_ArmatureModel,) if name == "Armature" else ()
            out[name] = _make_class(name, ActuatorCreator, kind, extra)
    return out


# ------------------------------------------------------- not simulated yet

class _NotSimulated(AbstractComponent):
    """Scene objects the scene format has no place for yet: accepted (so a
    script runs), logged, and left out of the scene."""

    def __init__(self, name=None):
        AbstractComponent.__init__(self, name)
        _log_once(type(self).__name__,
                  "%s objects are not simulated yet by morsim: accepted and left out "
                  "of the scene", type(self).__name__)


class Component(_NotSimulated):
    """MORSE's generic ``Component(category, filename)``."""

    def __init__(self, category="", filename="", *args, **kwargs):
        _NotSimulated.__init__(self)
        self.category = category
        self.filename = filename


SHAPES = ("box", "sphere", "cylinder", "plane", "mesh", "none")


class PassiveObject(AbstractComponent):
    """``PassiveObject(filename="props/objects", prefix=None, keep_pose=False)``.

    MORSE imports the objects of a .blend file; morsim cannot read Blender
    files, so a passive object is a marker (a pose and free properties,
    listed by ``get_scene_objects`` and moved by ``set_object_position``)
    until :meth:`geometry` gives it a shape. It keeps its Blender name (the
    prefix), as in MORSE, and ``translate``/``rotate`` place it in the world.
    """

    def __init__(self, filename="props/objects", prefix=None, keep_pose=False):
        AbstractComponent.__init__(self, raw_name=prefix or "PassiveObject")
        self.filename = filename
        self.prefix = prefix
        self.keep_pose = keep_pose
        self._geometry = {"shape": "none"}
        if prefix and str(filename).startswith("environments/"):
            self._from_environment(str(filename)[len("environments/"):], prefix, keep_pose)

    def _from_environment(self, environment, name, keep_pose):
        """MORSE's tests take objects out of an environment's .blend
        (``PassiveObject('environments/indoors-1/boxes', 'GreenBox')``):
        where the library has that environment as data, the object gets its
        shape, mass and properties (and, with ``keep_pose``, its pose)."""
        if environment.endswith(".blend"):
            environment = environment[:-len(".blend")]
        import json

        from .. import _lib
        from ..errors import LibraryNotFoundError

        try:
            text = _lib.load().morsim_environment_json(environment.encode("utf-8"))
        except (LibraryNotFoundError, AttributeError) as e:  # no library, or an older one
            logger.debug("PassiveObject(%r): no environment data (%s)", environment, e)
            return
        if not text:
            return
        for entry in json.loads(text.decode("utf-8")).get("objects", []):
            if entry.get("name") != name:
                continue
            entry = dict(entry)
            for key in ("name", "pose"):
                entry.pop(key, None)
            translate = entry.pop("translate", None)
            rotate = entry.pop("rotate", None)
            props = entry.pop("properties", None)
            self._geometry = entry
            if props:
                self.properties(**props)
            if keep_pose:
                self._location = [float(v) for v in (translate or [0, 0, 0])]
                self._rotation = [float(v) for v in (rotate or [0, 0, 0])]
            return

    def geometry(self, shape="box", size=None, radius=None, length=None, mass=0.0,
                 friction=None, file=None):
        """Not in MORSE: the object's shape (``box`` with ``size=[x, y, z]``,
        ``sphere`` with ``radius``, ``cylinder`` with ``radius`` and ``length``
        along its z, ``plane``, ``mesh`` with the Wavefront OBJ ``file``
        (static), or ``none``), in metres before ``scale``; a ``mass`` in kg
        makes it a dynamic body that robots push, 0 keeps it static. Returns
        self."""
        if shape not in SHAPES:
            raise ValueError("geometry: shape %r is not one of %s" % (shape, ", ".join(SHAPES)))
        if (shape == "mesh") != (file is not None):
            raise ValueError("geometry: a mesh needs a file, and only a mesh takes one")
        g = {"shape": shape}
        if file is not None:
            g["file"] = os.path.abspath(os.fspath(file))  # the server may run elsewhere
        if size is not None:
            g["size"] = [float(v) for v in size]
        if radius is not None:
            g["radius"] = float(radius)
        if length is not None:
            g["length"] = float(length)
        if mass:
            g["mass"] = float(mass)
        if friction is not None:
            g["friction"] = float(friction)
        self._geometry = g
        return self

    def setgraspable(self):
        """MORSE's: an active object (``Object``) that can be grasped, labelled
        with its name unless it has a ``Label``."""
        if "Label" not in self._properties:
            self.properties(Object=True, Graspable=True, Label=self._name)
        else:
            self.properties(Object=True, Graspable=True)

    def _passive_entry(self):
        """(section, entry) of the scene document."""
        entry = {"name": self._name}
        g = dict(self._geometry)
        sx, sy, sz = self._scale
        if "size" in g:
            g["size"] = _clean([g["size"][0] * sx, g["size"][1] * sy, g["size"][2] * sz])
        if "radius" in g:
            g["radius"] = g["radius"] * max(sx, sy)
        if "length" in g:
            g["length"] = g["length"] * sz
        if g["shape"] == "mesh" and self._scale != [1.0, 1.0, 1.0]:
            g["scale"] = _clean(self._scale)
        entry.update(g)
        entry["translate"] = _clean(self._location)
        entry["rotate"] = _clean(self._rotation)
        if self._properties:
            entry["properties"] = dict(self._properties)
        return "objects", entry


class Zone(AbstractComponent):
    """``Zone(type)``: MORSE's transparent 2 m cube with the game properties
    ``Zone_Tag`` and ``Type``; ``size`` is its scale (a size of 1 is a 2 m
    cube). A volume sensors ask about; nothing collides with it."""

    def __init__(self, type="Charging"):
        AbstractComponent.__init__(self, raw_name="xxx")  # MORSE's Cube('xxx')
        self._properties["Zone_Tag"] = True
        self._properties["Type"] = type

    @property
    def size(self):
        return self.scale

    @size.setter
    def size(self, xyz):
        self.scale = xyz

    def rotate(self, x=0.0, y=0.0, z=0.0):
        logger.warning("rotate is not supported for Zone")

    def _passive_entry(self):
        props = {k: v for k, v in self._properties.items() if k not in ("Zone_Tag", "Type")}
        entry = {"name": self._name, "type": str(self._properties.get("Type", "")),
                 "size": _clean([2.0 * v for v in self._scale]),
                 "translate": _clean(self._location)}
        if props:
            entry["properties"] = props
        return "zones", entry


def _mesh_class(name):
    def __init__(self, name=None, *args, **kwargs):
        _NotSimulated.__init__(self, name)

    return type(name, (_NotSimulated,), {"__init__": __init__, "__module__": "morsim.builder",
                                          "__doc__": "Blender mesh helper %s." % name})


MESH_HELPERS = ["Cube", "Sphere", "Cylinder", "Plane", "Cone", "Torus", "IcoSphere", "Empty",
                "Camera", "Spot", "Coordsys"]
