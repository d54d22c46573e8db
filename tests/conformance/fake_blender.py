"""What the vendored MORSE modules need from Blender, and nothing more.

Installed into sys.modules by oracle.py before any MORSE module is imported:

* ``morse.core.blenderapi``: replaced whole (MORSE's own file imports bpy/bge
  and, outside Blender, turns every call into a no-op). Scene, logic tick
  rate, time scale, frame time and the persistent storage come from here.
* ``morse.core.mathutils`` and ``mathutils``: stubs/mathutils.py.
* ``morse.blender.main``: reset_objects, close_all and quit, the three
  functions supervision_services imports (main.py itself is the BGE glue).
* ``bge``: not needed (only MORSE's blenderapi.py imports it).
* ``morse.builder.bpymorse``: its get_material (laserscanner.py's RSSI level),
  which finds no material.

GameObject models a KX_GameObject: name, game properties, parent and
children, world pose, and velocities set by the actuators. What it cannot
model: there is no physics engine. step() moves a body kinematically by the
velocity the actuators last set (no gravity, no contacts, no friction, no
inertia), so positions after motion are not what Bullet (or ODE) gives, and
the oracle's cases compare them with numbers masked. Timing cannot be
modelled either: a tick advances simulated time by exactly 1/60 s whenever
the oracle's loop runs one, at whatever wall-clock pace.
"""

import math
import sys
import types

import mathutils
from mathutils import Euler, Matrix, Quaternion, Vector


def _as_rotation(value):
    """worldOrientation accepts a 3x3 matrix, a quaternion or Euler angles."""
    if isinstance(value, Matrix):
        return value.to_3x3()
    if isinstance(value, (Quaternion, Euler)):
        return value.to_matrix()
    vals = list(value)
    if len(vals) == 3 and all(isinstance(v, (int, float)) for v in vals):
        return Euler(vals).to_matrix()
    if len(vals) == 4 and all(isinstance(v, (int, float)) for v in vals):
        return Quaternion(vals).to_matrix()
    return Matrix([list(r) for r in vals]).to_3x3()


class _LiveVector(Vector):
    """BGE's callback Vector (worldLinearVelocity, localAngularVelocity...):
    it reads the object's current value whenever it is used, so a reference
    kept by a component (Velocity, Accelerometer, Drag) follows the body."""

    def __init__(self, getter):  # noqa: super().__init__ not called: no storage
        self._getter = getter

    @property
    def _v(self):
        return list(self._getter())

    @_v.setter
    def _v(self, value):
        raise AttributeError("a velocity callback vector is read-only here")


class _LiveMatrix(Matrix):
    """BGE's callback Matrix (localOrientation): reads the object's current
    rotation whenever it is used (a PTU keeps its bases' and reads them on
    every tick)."""

    def __init__(self, getter):  # noqa: super().__init__ not called: no storage
        self._getter = getter

    @property
    def _rows(self):
        return self._getter()._rows

    @_rows.setter
    def _rows(self, value):
        raise AttributeError("an orientation callback matrix is read-only here")


class Constraint:
    """A 6DoF rigid body joint (Joint6DoF): its parameters, nothing simulated."""

    def __init__(self, *args):
        self.args = args
        self.params = {}

    def setParam(self, i, a, b):
        self.params[i] = (a, b)

    def getParam(self, i):
        return self.params.get(i, (0.0, 0.0))[0]


class Constraints:
    def createConstraint(self, *args):
        return Constraint(*args)


class ObjectData:
    """bpy.data.objects[name] as far as components read it: `dimensions` (a
    wheel's radius), `data.vertices` (a laser arc's rays, as the builder's
    create_laser_arc() made them)."""

    class _Vertex:
        def __init__(self, index, co):
            self.index = index
            self.co = Vector(co)

    def __init__(self, dimensions=(0.0, 0.0, 0.0), vertices=()):
        self.dimensions = Vector(dimensions)
        self.data = types.SimpleNamespace(
            vertices=[ObjectData._Vertex(i, co) for i, co in enumerate(vertices)])


class Mesh:
    """A KX_MeshProxy as far as MORSE's Zone reads it: getVertex(0, i) for the
    24 vertices of Blender's cube (each corner of the 2 m cube, three times)."""

    def __init__(self):
        corners = [(x, y, z) for x in (-1.0, 1.0) for y in (-1.0, 1.0) for z in (-1.0, 1.0)]
        self._verts = [corners[i % 8] for i in range(24)]

    def getVertex(self, material, index):
        xyz = self._verts[index]
        return types.SimpleNamespace(getXYZ=lambda: Vector(xyz))


class LogicSensor:
    """A BGE logic sensor (SCA_ISensor): a Collision or Radar sensor that
    never fires (no physics: nothing touches, nothing is in the cone)."""

    def __init__(self, name, **attrs):
        self.name = name
        self.positive = False
        self.hitObjectList = []
        self.__dict__.update(attrs)


class SensorList(list):
    """SCA_PythonController.sensors: by index or by name."""

    def __getitem__(self, key):
        if isinstance(key, str):
            for s in self:
                if s.name == key:
                    return s
            raise KeyError('requested item "%s" does not exist' % key)
        return list.__getitem__(self, key)


class Controller:
    """The Python controller whose script is running (blenderapi.controller()),
    with the logic sensors and actuators wired to it (a Gripper's
    `Close_anim`/`Open_anim` animations, which play nothing here)."""

    def __init__(self, owner, sensors=(), actuators=()):
        self.owner = owner
        self.sensors = SensorList(sensors)
        self.actuators = {name: types.SimpleNamespace(name=name) for name in actuators}
        self.activated = []

    def activate(self, actuator):
        self.activated.append(actuator.name)


class GameObject:
    def __init__(self, name, props=None, parent=None, position=(0.0, 0.0, 0.0),
                 rotation=(0.0, 0.0, 0.0), physics=False):
        self.name = name
        self._props = dict(props or {})
        self.parent = parent
        self.children = []
        if parent is not None:
            parent.children.append(self)
        self._local_pos = Vector(position)
        self._local_rot = Euler(rotation).to_matrix()
        self._physics = physics
        self._suspended = False
        self.visible = True
        self.lin_vel = Vector()  # local frame
        self.ang_vel = Vector()  # local frame
        self.color = [1.0, 1.0, 1.0, 1.0]
        self.meshes = []  # no mesh is modelled (a visible laser arc deforms none)
        self.worldScale = Vector((1.0, 1.0, 1.0))
        self.controller = Controller(self)

    def __repr__(self):
        return self.name

    # game properties
    def __contains__(self, key):
        return key in self._props

    def __getitem__(self, key):
        return self._props[key]

    def __setitem__(self, key, value):
        self._props[key] = value

    def get(self, key, default=None):
        return self._props.get(key, default)

    @property
    def childrenRecursive(self):
        out = []
        for c in self.children:
            out.append(c)
            out.extend(c.childrenRecursive)
        return out

    # pose
    @property
    def worldOrientation(self):
        if self.parent is None:
            return self._local_rot.copy()
        return self.parent.worldOrientation * self._local_rot

    @worldOrientation.setter
    def worldOrientation(self, value):
        rot = _as_rotation(value)
        if self.parent is None:
            self._local_rot = rot
        else:
            self._local_rot = self.parent.worldOrientation.transposed() * rot

    @property
    def worldPosition(self):
        if self.parent is None:
            return self._local_pos.copy()
        return self.parent.worldPosition + self.parent.worldOrientation * self._local_pos

    @worldPosition.setter
    def worldPosition(self, value):
        if len(list(value)) != 3:
            raise ValueError("Vector assignment: expected a 3-element sequence")
        pos = Vector(value)
        if self.parent is None:
            self._local_pos = pos
        else:
            self._local_pos = self.parent.worldOrientation.transposed() * (pos - self.parent.worldPosition)

    position = worldPosition  # KX_GameObject's old alias

    @property
    def orientation(self):  # KX_GameObject's old alias: reads the world one
        return self.worldOrientation

    @property
    def localOrientation(self):
        return _LiveMatrix(lambda: self._local_rot)

    @property
    def controllers(self):
        return [self.controller]

    def setParent(self, parent):
        """Keeps the world pose, as BGE's setParent does."""
        pos, rot = self.worldPosition, self.worldOrientation
        if self.parent is not None:
            self.parent.children.remove(self)
        self.parent = parent
        parent.children.append(self)
        self.worldPosition, self.worldOrientation = pos, rot

    def removeParent(self):
        if self.parent is not None:
            pos, rot = self.worldPosition, self.worldOrientation
            self.parent.children.remove(self)
            self.parent = None
            self._local_pos, self._local_rot = pos, rot

    def getDistanceTo(self, other):
        target = other.worldPosition if isinstance(other, GameObject) else Vector(other)
        return (target - self.worldPosition).length

    def rayCast(self, to, frm=None, dist=0.0, *args):
        """Nothing to hit: the scene has no geometry (no ground, no walls).
        The distance is parsed as BGE's PyArg_ParseTuple "f" did."""
        if not isinstance(dist, (int, float)):
            raise TypeError("must be real number, not %s" % type(dist).__name__)
        return (None, None, None) if len(args) < 3 else (None, None, None, None)

    def getVectTo(self, other):
        target = other.worldPosition if isinstance(other, GameObject) else Vector(other)
        d = target - self.worldPosition
        dist = d.length
        glob = d / dist if dist > 0 else Vector()
        return dist, glob, self.worldOrientation.transposed() * glob

    def rayCastTo(self, other, dist=0.0, prop=""):
        """The first object on the way to `other` (communication's
        distance_and_view): the scene has no geometry, and no robot of the
        conformance scene stands between two others, so it is `other`."""
        return other

    # physics, as far as actuators touch it
    def getPhysicsId(self):
        return id(self) if self._physics else 0

    def suspendDynamics(self, *args):
        self._suspended = True

    def restoreDynamics(self):
        self._suspended = False

    def applyForce(self, force, local=False):
        pass  # no dynamics: forces have no effect (documented)

    def applyTorque(self, torque, local=False):
        pass

    def applyImpulse(self, point, impulse, local=False):
        pass

    def setLinearVelocity(self, v, local=False):
        v = Vector(v)
        self.lin_vel = v if local else self.worldOrientation.transposed() * v

    def setAngularVelocity(self, v, local=False):
        v = Vector(v)
        self.ang_vel = v if local else self.worldOrientation.transposed() * v

    @property
    def worldLinearVelocity(self):
        return _LiveVector(lambda: self.worldOrientation * self.lin_vel)

    @worldLinearVelocity.setter
    def worldLinearVelocity(self, v):
        self.setLinearVelocity(v, False)

    @property
    def worldAngularVelocity(self):
        return _LiveVector(lambda: self.worldOrientation * self.ang_vel)

    @worldAngularVelocity.setter
    def worldAngularVelocity(self, v):
        self.setAngularVelocity(v, False)

    # BGE returns callback vectors: they follow the body when kept
    @property
    def localLinearVelocity(self):
        return _LiveVector(lambda: self.lin_vel)

    @property
    def localAngularVelocity(self):
        return _LiveVector(lambda: self.ang_vel)

    def applyMovement(self, dv, local=False):
        dv = Vector(dv)
        step = self.worldOrientation * dv if local else dv
        self._local_pos = self._local_pos + step

    def applyRotation(self, dr, local=False):
        r = Euler(list(dr)).to_matrix()
        self._local_rot = self._local_rot * r if local else r * self._local_rot

    def setVisible(self, visible, recursive=False):
        # BGE parses both with PyArg_ParseTuple "i|i": ints (bools) only
        for arg in (visible, recursive):
            if isinstance(arg, float):
                raise TypeError("integer argument expected, got float")
            if not isinstance(arg, int):
                raise TypeError("an integer is required (got type %s)" % type(arg).__name__)
        self.visible = visible
        if recursive:
            for c in self.children:
                c.setVisible(visible, True)

    def step(self, dt):
        """Kinematic stand-in for the physics engine (see the module doc)."""
        if self.parent is not None or not self._physics or self._suspended:
            return
        self._local_pos = self._local_pos + self.worldOrientation * (self.lin_vel * dt)
        w = self.ang_vel * dt
        if w.length > 0:
            self._local_rot = self._local_rot * Euler(list(w)).to_matrix()


# MORSE's defaults for the CameraFP (src/morse/builder/environment.py) and
# Blender's for what MORSE leaves alone; lib/world/camera.h has the same.
CAMERA_LOCATION = (5.0, -5.0, 5.0)
CAMERA_ROTATION = (0.7854, 0.0, 0.7854)
CAMERA_CLIP = (0.1, 100.0)
CAMERA_LENS = 20.0          # mm
CAMERA_SENSOR_WIDTH = 32.0  # mm, sensor fit AUTO
CAMERA_ASPECT = 800.0 / 600.0  # the render resolution MORSE's Environment sets


class Camera(GameObject):
    """KX_Camera as far as the CameraFP services use it: near, far, the
    projection matrix and the world transform. Nothing is rendered: the
    projection matrix is the game engine's perspective frustum for the lens,
    sensor, clip and aspect (as glFrustum writes it), until one is set; a
    new far clip drops the set one (KX_Camera invalidates it). Blender
    computed in single precision; these are doubles (stubs/mathutils.py)."""

    def __init__(self, name, location=CAMERA_LOCATION, rotation=CAMERA_ROTATION,
                 clip=CAMERA_CLIP, lens=CAMERA_LENS):
        super().__init__(name, position=location, rotation=rotation)
        self.near, self._far = clip
        self.lens = lens
        self._projection = None

    @property
    def far(self):
        return self._far

    @far.setter
    def far(self, value):
        self._far = float(value)
        self._projection = None

    @staticmethod
    def _check_4x4(m):
        # What MORSE's supervision_services says Blender did with another size.
        if len(m) != 4 or any(len(row) != 4 for row in m):
            raise SystemError("the matrix must be 4x4")

    @property
    def projection_matrix(self):
        if self._projection is not None:
            return self._projection.copy()
        half = (CAMERA_SENSOR_WIDTH / 2.0) * self.near / self.lens
        right, left = half, -half
        top = half / CAMERA_ASPECT
        bottom = -top
        n, f = self.near, self._far
        return Matrix([[2.0 * n / (right - left), 0.0, (right + left) / (right - left), 0.0],
                       [0.0, 2.0 * n / (top - bottom), (top + bottom) / (top - bottom), 0.0],
                       [0.0, 0.0, -(f + n) / (f - n), -2.0 * f * n / (f - n)],
                       [0.0, 0.0, -1.0, 0.0]])

    @projection_matrix.setter
    def projection_matrix(self, m):
        self._check_4x4(m)
        self._projection = Matrix([list(row) for row in m])

    @property
    def worldTransform(self):
        R, p = self.worldOrientation, self.worldPosition
        return Matrix([list(R[i]) + [p[i]] for i in range(3)] + [[0.0, 0.0, 0.0, 1.0]])

    @worldTransform.setter
    def worldTransform(self, m):
        self._check_4x4(m)
        self._local_rot = Matrix([list(m[i])[:3] for i in range(3)])
        self._local_pos = Vector([m[i][3] for i in range(3)])


class ObjectList:
    """bge's CListValue: iterable, indexable by name, `name in`."""

    def __init__(self):
        self._objs = []
        self._unlisted = []

    def append(self, obj):
        self._objs.append(obj)

    def add_unlisted(self, obj):
        """An object found by name but not iterated: a robot's wheels, parts
        of its model that MORSE's .blend files hold (no other model part is
        modelled at all; README "What the oracle cannot model")."""
        self._unlisted.append(obj)

    def __iter__(self):
        return iter(list(self._objs))

    def __len__(self):
        return len(self._objs)

    def __contains__(self, name):
        return any(o.name == name for o in self._objs)

    def __getitem__(self, name):
        for o in self._objs + self._unlisted:
            if o.name == name:
                return o
        raise KeyError('requested item "%s" does not exist' % name)


class Scene:
    def __init__(self):
        self.objects = ObjectList()
        self.gravity = Vector((0.0, 0.0, -9.81))


class PersistantStorage(dict):  # MORSE's own (blenderapi.py)
    __getattr__ = dict.__getitem__
    __setattr__ = dict.__setitem__
    __delattr__ = dict.__delitem__


class BlenderState:
    """The state behind the blenderapi stub."""

    def __init__(self):
        self.scene = Scene()
        self.storage = PersistantStorage()
        self.tick_rate = 60.0
        self.time_scale = 1.0
        self.frame_time = 0.0
        self.quit_requested = False
        self.objectdata = {}
        self.controller = None  # the running component's (oracle.py sets it)


def make_blenderapi(state):
    api = types.ModuleType("morse.core.blenderapi")
    api.__doc__ = "morse.core.blenderapi for the conformance oracle (fake_blender.py)"
    api.fake = False  # "inside Blender": services register for real
    api.mathutils = mathutils
    api.PersistantStorage = PersistantStorage
    api.persistantstorage = lambda: state.storage
    api.scene = lambda: state.scene
    api.controller = lambda: state.controller
    api.objectdata = lambda name: state.objectdata[name]
    _constraints = Constraints()
    api.constraints = lambda: _constraints
    api.getssr = lambda: state.scene.objects["Scene_Script_Holder"]
    api.getalwayssensors = lambda obj: []
    api.getfrequency = lambda: state.tick_rate
    api.setfrequency = lambda v: setattr(state, "tick_rate", v)
    api.frame_time = lambda: state.frame_time
    api.clock_time = lambda: state.frame_time
    api.gravity = lambda: state.scene.gravity
    api.version = lambda: (2, 79, 0)

    def set_time_scale(value):
        state.time_scale = value  # Blender >= 2.77 has setTimeScale
        return True

    api.set_time_scale = set_time_scale
    return api


def make_main(state):
    """morse.blender.main's three functions that supervision_services uses."""
    main = types.ModuleType("morse.blender.main")

    def reset_objects(contr):
        for b_obj, (pos, rot) in state.storage.blender_objects.items():
            b_obj.setLinearVelocity([0.0, 0.0, 0.0], True)
            b_obj.setAngularVelocity([0.0, 0.0, 0.0], True)
            b_obj.suspendDynamics()
            b_obj.worldPosition = pos
            b_obj.worldOrientation = rot
            b_obj.restoreDynamics()

    def close_all(contr):
        pass  # the oracle finalises its sockets when its loop ends

    def quit(contr):
        state.quit_requested = True

    main.reset_objects = reset_objects
    main.close_all = close_all
    main.quit = quit
    return main


def install(state):
    """Puts the stubs in sys.modules; call before importing any MORSE module."""
    sys.modules["morse.core.blenderapi"] = make_blenderapi(state)
    sys.modules["morse.core.mathutils"] = mathutils
    import morse  # noqa: F401  (the vendored package)
    import morse.core
    morse.core.blenderapi = sys.modules["morse.core.blenderapi"]
    morse.core.mathutils = mathutils
    # laserscanner.py imports the builder's bpymorse for RSSILaserScanner's
    # material lookup (a hit's specular intensity): no materials here
    builder_pkg = types.ModuleType("morse.builder")
    builder_pkg.__path__ = []
    bpymorse = types.ModuleType("morse.builder.bpymorse")
    bpymorse.get_material = lambda name: None
    builder_pkg.bpymorse = bpymorse
    sys.modules["morse.builder"] = builder_pkg
    sys.modules["morse.builder.bpymorse"] = bpymorse
    blender_pkg = types.ModuleType("morse.blender")
    blender_pkg.__path__ = []
    sys.modules["morse.blender"] = blender_pkg
    sys.modules["morse.blender.main"] = make_main(state)
    blender_pkg.main = sys.modules["morse.blender.main"]
