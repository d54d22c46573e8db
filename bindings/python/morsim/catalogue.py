"""MORSE's component catalogue (reference §5.1) and the library's own.

What a type *is* comes from the library: ``morsim_types_json()`` describes
every type libmorsim implements (kind, fields, properties with defaults and
ranges, services, robot body), and the builder derives from it the classes'
kinds, robot bases, docstrings and property checks. Only MORSE facts the
library cannot know are written here: the names of MORSE's classes (so that
every builder script finds the names it imports, implemented or not), the
kind and base of the ones morsim does not implement yet, which cameras
permute ``rotate()``, which classes cannot be exported, and builder aliases.

A class whose type is not registered raises
:class:`morsim.errors.NotSupportedError` when it is constructed.
"""

import json
import math
import threading

from . import _lib
from .errors import LibraryNotFoundError, NotSupportedError

ROBOT, SENSOR, ACTUATOR = "robot", "sensor", "actuator"

# MORSE's robot classes -> base ("robot" | "ground" | "wheeled"). For the
# ones the library implements the base comes from the library (its
# ground_robot flag), except that "wheeled" (physical wheels) refines it.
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
    "PatrolBot": "wheeled",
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
_described = None  # {type_name: description}, once read from the library


def use_type_registry(mapping):
    """Replace the library's registry by ``{type_name: kind}`` (kind one of
    "robot", "sensor", "actuator"); None goes back to the library. Meant for
    tests and tools that build scenes without loading libmorsim."""
    global _override
    with _lock:
        _override = dict(mapping) if mapping is not None else None


def described_types():
    """``{type_name: description}`` of the types the library implements, each
    description one entry of ``morsim_types_json()`` (see morsim.h). Read
    once; raises LibraryNotFoundError when libmorsim cannot be loaded."""
    global _described
    with _lock:
        if _described is None:
            cat = _lib.load().types_catalogue()
            _described = {t["name"]: t for t in cat["types"]}
        return dict(_described)


def library_descriptions():
    """:func:`described_types`, or ``{}`` when the library cannot be loaded
    (the builder then knows MORSE's names only)."""
    try:
        return described_types()
    except LibraryNotFoundError:
        return {}


def description(type_name):
    """The library's description of ``type_name``, or None."""
    return library_descriptions().get(type_name)


def modifier_for_classpath(type_name, classpath):
    """The name of the library's modifier for ``type_name`` whose MORSE class
    is ``classpath`` (MORSE's ``alter(classpath=...)``: OdometryNoise has no
    builder name in MORSE), or None."""
    try:
        mods = _lib.load().types_catalogue().get("modifiers", [])
    except LibraryNotFoundError:
        return None
    for m in mods:
        if m.get("morse_class") == classpath and type_name in m.get("types", []):
            return m["name"]
    return None


def registered_types():
    """``{type_name: kind}`` of the types the library implements."""
    with _lock:
        if _override is not None:
            return dict(_override)
    return {name: d["kind"] for name, d in described_types().items()}


def kind_of(class_name):
    """The kind of a builder class: the library's for the types it
    implements, MORSE's catalogue's for the others; None if unknown."""
    d = description(ALIASES.get(class_name, class_name))
    if d is not None:
        return d["kind"]
    if class_name in ROBOTS:
        return ROBOT
    if class_name in SENSORS:
        return SENSOR
    if class_name in ACTUATORS:
        return ACTUATOR
    return None


def robot_base(class_name):
    """"robot", "ground" or "wheeled": the builder base class of a robot."""
    hand = ROBOTS.get(class_name, "robot")
    d = description(ALIASES.get(class_name, class_name))
    if d is None or "robot" not in d:
        return hand
    if d["robot"].get("wheeled"):  # MORSE's WheeledRobot: a GroundRobot class, no GroundRobot flag
        return "wheeled"
    if not d["robot"].get("ground_robot"):
        return "robot"
    return "wheeled" if hand == "wheeled" else "ground"


def class_names():
    """Every builder class name: MORSE's catalogue, then the library's
    types MORSE's catalogue does not name (a new type needs no Python)."""
    names = list(ROBOTS) + SENSORS + ACTUATORS
    known = set(names) | {ALIASES.get(n, n) for n in names}
    names += sorted(n for n in library_descriptions() if n not in known)
    return names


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


# ------------------------------------------------------------ properties

def check_property(class_name, desc, name, value):
    """Check a builder property against the type's description, as the
    library will when the scene loads: the value's type, a numeric range, a
    string's length. Names the type does not describe are left to the
    library. Raises TypeError or ValueError naming the class and property."""
    prop = next((p for p in desc.get("properties", ()) if p["name"] == name), None)
    if prop is None:
        return
    t = prop["type"]
    where = "%s property %s" % (class_name, name)
    if t == "float":
        ok = isinstance(value, (int, float)) and not isinstance(value, bool) and (
            math.isfinite(value) or (prop.get("infinite") and value == math.inf))
    elif t == "int":
        ok = ((isinstance(value, int) and not isinstance(value, bool)) or (
            isinstance(value, float) and value.is_integer())) and abs(value) <= 2 ** 53
    elif t == "bool":
        ok = isinstance(value, (bool, int, float)) and math.isfinite(value)
    elif t == "string":
        ok = isinstance(value, str)
    elif t == "list":
        ok = isinstance(value, (list, tuple))
    elif t == "dict":
        ok = isinstance(value, dict)
    else:
        return  # a type these bindings do not know yet: the library decides
    if not ok:
        raise TypeError("%s must be a %s, not %r" % (where, t, value))
    rng = prop.get("range")
    if rng is not None and not rng[0] <= value <= rng[1]:
        raise ValueError("%s must be from %s to %s, not %r" % (where, _num(rng[0]),
                                                               _num(rng[1]), value))
    limit = prop.get("max_length")
    if limit is not None and len(value.encode("utf-8")) > limit:
        raise ValueError("%s is at most %d bytes long, not %d" % (where, limit,
                                                                  len(value.encode("utf-8"))))


def check_body(class_name, desc, name, value):
    """Check a robot's ``mass`` or ``friction`` against the range the library
    describes for its body ("mass_range", "friction_range"). Raises
    ValueError naming the class."""
    rng = desc.get("robot", {}).get(name + "_range")
    if rng is not None and not (math.isfinite(value) and rng[0] <= value <= rng[1]):
        raise ValueError("%s %s must be from %s to %s, not %r" % (class_name, name, _num(rng[0]),
                                                                  _num(rng[1]), value))


def _num(x):
    return "%d" % x if float(x).is_integer() else repr(x)


# ---------------------------------------------------------- documentation

def docstring(class_name, kind, desc):
    """A builder class's docstring, from the library's description (or
    MORSE's name alone when the library does not implement it)."""
    head = "MORSE's %s %s." % (class_name, kind)
    if desc is None:
        return head + "\n\nNot implemented by morsim yet: constructing it raises NotSupportedError."
    lines = [head, ""]
    if "robot" in desc:
        r = desc["robot"]
        lines.append("Body: %s kg, friction %s, %s m, origin %s m above the ground at rest%s."
                     % (_num(r["mass"]), _num(r["friction"]),
                        " x ".join(_num(v) for v in r["size"]), _num(r["rest_height"]),
                        ", ground robot" if r.get("ground_robot") else ""))
    if "frequency" in desc:
        lines.append("Default frequency: %s Hz." % _num(desc["frequency"]))
    if desc.get("levels"):
        lines.append("Levels: %s (default %s)." % (", ".join(desc["levels"]), desc["default_level"]))
    for title, key in (("Data fields", "fields"), ("Properties", "properties")):
        entries = desc.get(key) or []
        if entries:
            lines += ["", title + ":"]
            lines += ["    %s (%s, default %r): %s" % (e["name"], e["type"], e["default"], e["doc"])
                      for e in entries]
    if desc.get("services"):
        lines += ["", "Services:"]
        lines += ["    " + service_signature(s) for s in desc["services"]]
    if desc.get("modifiers"):
        lines += ["", "Modifiers (alter): %s." % ", ".join(desc["modifiers"])]
    return "\n".join(lines)


def service_signature(s):
    """``goto(x: float, ..., speed: float = 1.0) [async, interruptible]``."""
    params = []
    for p in s["params"]:
        text = "%s: %s" % (p["name"], p["type"])
        if not p["required"]:
            text += " = %r" % (p["default"],)
        params.append(text)
    sig = "%s(%s)" % (s["name"], ", ".join(params))
    if s["async"]:
        sig += " [async, %s]" % s["policy"]
    return sig


def _cell(value):
    text = value if isinstance(value, str) else json.dumps(value)
    return text.replace("|", "\\|").replace("\n", " ")


def _table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(_cell(c) for c in row) + " |" for row in rows]
    return out


def markdown(catalogue_doc):
    """doc/components.md: the library's catalogue (``morsim_types_json()``,
    parsed) as Markdown, then MORSE's classes morsim does not implement."""
    types = catalogue_doc["types"]
    out = ["# Components", "",
           "<!-- Generated by `morsim components --markdown` from libmorsim %s "
           "(morsim_types_json); do not edit. tests/python/test_components_doc.py "
           "fails when this file is not current. -->" % catalogue_doc["version"], "",
           "What libmorsim implements, from the tables it runs on. Every sensor and actuator "
           "also has the services `get_local_data`, `get_properties`, `set_property` and "
           "`get_configurations`; sensors' records start with `timestamp`.", ""]
    for kind, title in ((ROBOT, "Robots"), (SENSOR, "Sensors"), (ACTUATOR, "Actuators")):
        of_kind = [t for t in types if t["kind"] == kind]
        if not of_kind:
            continue
        out += ["## " + title, ""]
        for t in of_kind:
            out += _markdown_type(t)
    if catalogue_doc.get("modifiers"):
        out += ["## Modifiers", "",
                "Chosen with the builder's `alter(name, **parameters)` or a scene file's "
                "`modifiers`.", ""]
        for m in catalogue_doc["modifiers"]:
            out += _markdown_modifier(m)
    implemented = {t["name"] for t in types}
    out += ["## MORSE classes not implemented yet", "",
            "The builder has a class for each; constructing one raises `NotSupportedError`.", ""]
    for kind, names in ((ROBOT, list(ROBOTS)), (SENSOR, SENSORS), (ACTUATOR, ACTUATORS)):
        missing = [n for n in names if ALIASES.get(n, n) not in implemented]
        if missing:
            out.append("* %ss: %s" % (kind.capitalize(), ", ".join(missing)))
    out.append("")
    return "\n".join(out)


def _markdown_type(t):
    out = ["### %s" % t["name"], ""]
    facts = []
    if "frequency" in t:
        facts.append("default frequency %s Hz" % _num(t["frequency"]))
    if t.get("levels"):
        facts.append("levels %s (default `%s`)" % (", ".join("`%s`" % l for l in t["levels"]),
                                                    t["default_level"]))
    if "robot" in t:
        r = t["robot"]
        facts.append("mass %s kg%s, friction %s%s, box %s m, origin %s m above the ground at rest"
                     % (_num(r["mass"]), _settable("set_mass", r.get("mass_range")),
                        _num(r["friction"]), _settable("set_friction", r.get("friction_range")),
                        " x ".join(_num(v) for v in r["size"]), _num(r["rest_height"])))
        if r.get("ground_robot"):
            facts.append("ground robot")
        if r.get("no_gravity"):
            facts.append("no gravity")
    if facts:
        out += [t["kind"].capitalize() + ": " + "; ".join(facts) + ".", ""]
    if t["fields"]:
        out += ["Data fields:", ""]
        out += _table(["name", "type", "unit", "default", "level", "description"],
                      [[f["name"], f["type"], f.get("unit") or "", json.dumps(f["default"]),
                        f["level"] or "all", f["doc"]]
                       for f in t["fields"]])
        out.append("")
    if t["properties"]:
        out += ["Properties:", ""]
        out += _table(["name", "type", "unit", "default", "accepts", "MORSE attribute",
                       "description"],
                      [[p["name"], p["type"], p.get("unit") or "", json.dumps(p["default"]),
                        _accepts(p), p["attribute"], p["doc"]]
                       for p in t["properties"]])
        out.append("")
    if t["services"]:
        out += ["Services:", ""]
        out += ["* `%s`" % service_signature(s) for s in t["services"]]
        out.append("")
    if t.get("modifiers"):
        out += ["Modifiers: %s." % ", ".join("`%s`" % m for m in t["modifiers"]), ""]
    return out


def _markdown_modifier(m):
    out = ["### %s (%s)" % (m["name"], ", ".join(m["types"])), "",
           ("%s (MORSE's `%s`)." % (m["doc"].rstrip("."), m["morse_class"])
            if m["morse_class"] else "%s." % m["doc"].rstrip(".")), ""]
    if m["params"]:
        out += _table(["parameter", "type", "unit", "default", "accepts", "MORSE attribute",
                       "description"],
                      [[p["name"], p["type"], p.get("unit") or "", json.dumps(p["default"]),
                        _accepts(p), p["attribute"], p["doc"]] for p in m["params"]])
        out.append("")
    return out


def _settable(setter, rng):
    return " (`%s`: %s to %s)" % (setter, _num(rng[0]), _num(rng[1])) if rng else ""


def _accepts(p):
    if "range" in p:
        return "%s to %s" % (_num(p["range"][0]), _num(p["range"][1]))
    if "max_length" in p:
        return "up to %d bytes" % p["max_length"]
    if p.get("infinite"):
        return "any %s or Infinity" % p["type"]
    return "any %s" % p["type"]


def summary(catalogue_doc):
    """One line per type: kind, name, and the names of what it has."""
    lines = []
    for t in catalogue_doc["types"]:
        parts = []
        for key in ("fields", "properties", "services"):
            if t[key]:
                parts.append("%s: %s" % (key, ", ".join(e["name"] for e in t[key])))
        lines.append(("%-8s %-10s %s" % (t["kind"], t["name"], "; ".join(parts))).rstrip())
    return "\n".join(lines) + "\n"
