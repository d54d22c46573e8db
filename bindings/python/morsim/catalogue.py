"""MORSE's component catalogue (reference §5.1) and the library's registry.

The builder creates one class per entry below, so that every MORSE builder
script finds the names it imports. Whether a class can actually be used is
decided by the library's registry (``morsim_type_count/name/kind``): a class
whose type is not registered raises :class:`morsim.errors.NotSupportedError`
when it is constructed.
"""

import threading

from . import _lib
from .errors import NotSupportedError

ROBOT, SENSOR, ACTUATOR = "robot", "sensor", "actuator"

# name -> base ("robot" | "ground" | "wheeled")
ROBOTS = {
    "ATRV": "ground",
    "B21": "ground",
    "FakeRobot": "robot",
    "Hummer": "ground",
    "Jido": "ground",
    "Morsy": "ground",
    "Pioneer3DX": "wheeled",
    "QUAD2012": "robot",
    "Quadrotor": "robot",
    "RMax": "robot",
    "SegwayRMP400": "wheeled",
    "Submarine": "robot",
    "Victim": "ground",
    "PatrolBot": "robot",
    "Human": "robot",
    "BarePR2": "robot",
    "BasePR2": "robot",
    "LocalizedPR2": "robot",
    "NavPR2": "robot",
}

SENSORS = [
    "Accelerometer", "ArmaturePose", "Attitude", "Barometer", "Battery", "CompoundSensor",
    "GPS", "Gyroscope", "IMU", "Magnetometer", "Odometry", "Pose", "Proximity", "PTUPosture",
    "SearchAndRescue", "StereoUnit", "Thermometer", "Hokuyo", "Sick", "SickLDMRS", "Infrared",
    "Velocity", "VideoCamera", "DepthCamera", "DepthCameraAggregator", "Velodyne", "VelodyneZB",
    "VLP16_180", "SemanticCamera", "VelodyneRayCast", "Clock", "Kinect", "Collision",
    "RadarAltimeter", "Airspeed",
]

# Builder classes whose rotate() permutes its arguments (reference §5.2).
CAMERAS = {"VideoCamera", "DepthCamera", "SemanticCamera"}

ACTUATORS = [
    "Arucomarker", "Destination", "ForceTorque", "MocapControl", "Gripper", "Keyboard",
    "Joystick", "Orientation", "PA10", "PTU", "RotorcraftAttitude", "RotorcraftVelocity",
    "RotorcraftWaypoint", "StabilizedQuadrotor", "SteerForce", "Teleport", "MotionVW",
    "MotionVWDiff", "Waypoint", "MotionXYW", "Light", "Sound", "Armature", "KukaLWR", "Drag",
    "ExternalForce", "QuadrotorDynamicControl",
]

# add_stream() on these aborts the builder in MORSE.
UNEXPORTABLE = {"Keyboard", "Drag", "Joystick"}

# Builder aliases: the builder class name -> the type name it instantiates.
ALIASES = {"Velodyne": "VelodyneZB"}

_lock = threading.Lock()
_override = None
_cached = None


def use_type_registry(mapping):
    """Replace the library's registry by ``{type_name: kind}`` (kind one of
    "robot", "sensor", "actuator"); None goes back to the library. Meant for
    tests and tools that build scenes without loading libmorsim."""
    global _override
    with _lock:
        _override = dict(mapping) if mapping is not None else None


def registered_types():
    """``{type_name: kind}`` of the types the library implements."""
    global _cached
    with _lock:
        if _override is not None:
            return dict(_override)
        if _cached is None:
            _cached = dict(_lib.load().registered_types())
        return dict(_cached)


def kind_of(class_name):
    if class_name in ROBOTS:
        return ROBOT
    if class_name in SENSORS:
        return SENSOR
    if class_name in ACTUATORS:
        return ACTUATOR
    return None


def require_supported(class_name, type_name, kind):
    """Raise NotSupportedError unless ``type_name`` is registered as ``kind``."""
    reg = registered_types()
    got = reg.get(type_name)
    if got == kind:
        return
    same_kind = sorted(n for n, k in reg.items() if k == kind)
    if got is None:
        raise NotSupportedError(
            "%s is not supported yet by morsim: libmorsim has no %s type %r "
            "(the %ss it implements: %s)"
            % (class_name, kind, type_name, kind, ", ".join(same_kind) or "none"))
    raise NotSupportedError(
        "%s: libmorsim registers %r as a %s, not a %s" % (class_name, type_name, got, kind))
