#!/usr/bin/env python3
"""MORSE's own request handling, outside Blender: the conformance oracle.

    python3 tests/conformance/oracle.py --scene SCENE.json --port N [--stream-base P]

It imports the vendored MORSE modules (tests/conformance/morse/, pinned
commit in its README) with Blender stubbed (fake_blender.py), builds the
robots and components a morsim scene file names from MORSE's own classes
(ATRV, Pose, MotionVW, Waypoint), and then runs MORSE's tick: stream
managers, clock, components, the `simulation` and `time` objects'
action(), then MorseServices.process(), which is SocketRequestManager.main()
reading requests and writing answers on the service port. It prints
`Socket service manager now listening on port N.` (MORSE's own log line)
when it is ready.

The tick order inside a BGE frame is not pinned down by MORSE (reference
§0); here components run before simulation_main's services, each tick
advances simulated time by exactly 1/60 s, and ticks follow each other
every 2 ms of wall time, sooner when a request comes in (the oracle is not
paced: timing is not modelled).

Where MORSE would exit (an uncaught exception: "MORSE crashed"), the
oracle writes one line `!MORSE-CRASHED <exception>` to every service
client and exits with status 70 (MORSE's excepthook called os._exit); the
harness starts a fresh one for the next case. Everything else is MORSE's code as it is; the few patches the
Python 3.11 port needs are applied here at run time and listed in
morse/README.md.
"""

import argparse
import inspect
import json
import logging
import math
import os
import select
import signal
import socket as _socket
import sys
import time
import traceback
import types

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path[:0] = [os.path.join(HERE, "stubs"), os.path.join(HERE, "morse"), HERE]

import fake_blender  # noqa: E402

STATE = fake_blender.BlenderState()
fake_blender.install(STATE)

# Python 3.11 removed inspect.getargspec, which request_manager.py calls to
# count a service's parameters. getfullargspec's first item is the same list.
if not hasattr(inspect, "getargspec"):
    inspect.getargspec = lambda f: inspect.getfullargspec(f)

import re  # noqa: E402

# helpers/components.py finds the class being defined (add_data, add_property,
# add_level) with inspect.getouterframes(frame, 3), which reads three lines of
# source for every frame of the stack: most of the oracle's start-up time. The
# copy it sees returns the same frames without the source lines (it only uses
# the frame objects).
import morse.helpers.components as _morse_components  # noqa: E402


def _outer_frames(frame, context=1):
    out = []
    while frame is not None:
        out.append((frame,))
        frame = frame.f_back
    return out


_inspect_fast = types.ModuleType("inspect")
_inspect_fast.__dict__.update(inspect.__dict__)
_inspect_fast.getouterframes = _outer_frames
_morse_components.inspect = _inspect_fast

from morse.core import exceptions as morse_exceptions  # noqa: E402
from morse.core import request_manager as morse_request_manager  # noqa: E402
from morse.core import services as morse_services_mod  # noqa: E402
from morse.core.morse_time import TimeStrategies  # noqa: E402
from morse.helpers.loading import create_instance, create_instance_level, get_class  # noqa: E402
from morse.core.zone import ZoneManager  # noqa: E402
import morse.middleware.socket_request_manager as srm  # noqa: E402
import morse.middleware.socket_datastream as sds  # noqa: E402

TICK = 1.0 / 60.0
WALL_PERIOD = 0.002
HOST = "127.0.0.1"

CLASSES = {
    # robots
    "ATRV": "morse.robots.atrv.ATRV",
    "B21": "morse.robots.b21.B21",
    "FakeRobot": "morse.robots.fakerobot.FakeRobot",
    "Jido": "morse.robots.jido.Jido",
    "Morsy": "morse.robots.morsy.Morsy",
    "PatrolBot": "morse.robots.patrolbot.PatrolBot",
    "Pioneer3DX": "morse.robots.pioneer3dx.Pioneer3DX",
    "SegwayRMP400": "morse.robots.segwayrmp400.SegwayRMP400",
    "Victim": "morse.robots.victim.Victim",
    # sensors
    "Accelerometer": "morse.sensors.accelerometer.Accelerometer",
    "Airspeed": "morse.sensors.airspeed.Airspeed",
    "Barometer": "morse.sensors.barometer.Barometer",
    "Battery": "morse.sensors.battery.Battery",
    "Clock": "morse.sensors.clock.Clock",
    "Collision": "morse.sensors.collision.Collision",
    "Gyroscope": "morse.sensors.gyroscope.Gyroscope",
    "Hokuyo": "morse.sensors.laserscanner.LaserScanner",
    "Infrared": "morse.sensors.laserscanner.LaserScanner",
    "LaserScanner": "morse.sensors.laserscanner.LaserScanner",
    "Odometry": "morse.sensors.odometry.Odometry",
    "Pose": "morse.sensors.pose.Pose",
    "PTUPosture": "morse.sensors.ptu_posture.PTUPosture",
    "Proximity": "morse.sensors.proximity.Proximity",
    "RadarAltimeter": "morse.sensors.radar_altimeter.RadarAltimeter",
    "SearchAndRescue": "morse.sensors.search_and_rescue.SearchAndRescue",
    "Sick": "morse.sensors.laserscanner.LaserScanner",
    "SickLDMRS": "morse.sensors.laserscanner.LaserScanner",
    "Thermometer": "morse.sensors.thermometer.Thermometer",
    "Velocity": "morse.sensors.velocity.Velocity",
    # actuators
    "Destination": "morse.actuators.destination.Destination",
    "Drag": "morse.actuators.drag.Drag",
    "ExternalForce": "morse.actuators.external_force.ExternalForce",
    "ForceTorque": "morse.actuators.force_torque.ForceTorque",
    "MotionVW": "morse.actuators.v_omega.MotionVW",
    "MotionVWDiff": "morse.actuators.v_omega_diff_drive.MotionVWDiff",
    "MotionXYW": "morse.actuators.xy_omega.MotionXYW",
    "Gripper": "morse.actuators.gripper.Gripper",
    "Orientation": "morse.actuators.orientation.Orientation",
    "PTU": "morse.actuators.ptu.PTU",
    "Teleport": "morse.actuators.teleport.Teleport",
    "Waypoint": "morse.actuators.waypoint.Waypoint",
}
# What the builder class sets on the Blender object (builder/morsebuilder.py,
# robots/morserobots.py, sensors.py, actuators.py): GroundRobot (and
# WheeledRobot) sets GroundRobot = True; every component gets its builder
# class's properties and frequency (60 unless the class sets another).
# (WheeledRobot's __init__ calls Robot's, not GroundRobot's: no GroundRobot.)
_WHEELED = {"HasSuspension": False, "Influence": 0.1, "Friction": 0.8}
ROBOT_PROPS = {
    "ATRV": {"GroundRobot": True},
    "B21": {"GroundRobot": True},
    "Jido": {"GroundRobot": True},
    "Morsy": {"GroundRobot": True},
    "Pioneer3DX": dict(_WHEELED, WheelFLName="Wheel_L", WheelFRName="Wheel_R",
                       WheelRLName="None", WheelRRName="None", CasterWheelName="CasterWheel",
                       FixTurningSpeed=0.52),
    "PatrolBot": dict(_WHEELED, WheelFLName="Wheel_L", WheelFRName="Wheel_R",
                      WheelRLName="None", WheelRRName="None", CasterWheelName="CasterWheel"),
    "SegwayRMP400": dict(_WHEELED, FixTurningSpeed=1.16, WheelFLName="wheel1",
                         WheelFRName="wheel2", WheelRLName="wheel3", WheelRRName="wheel4"),
    "Victim": {"GroundRobot": True, "Victim_Tag": True, "Requirements": "1,2,3",
               "Injured": True, "Severity": 10},
}
NO_PHYSICS = {"FakeRobot"}  # the builder's set_no_collision(): no physics id
# The wheels of a wheeled robot's .blend (name: position in the robot, x, y,
# z dimensions). Only the track width and the radius matter to the class
# (PhysicsDifferentialRobot); they are morsim's (lib/components/<robot>.c),
# approximations of MORSE's models.
WHEELS = {
    "Pioneer3DX": {"Wheel_L": ((0.0, 0.165, 0.0), (0.19, 0.19, 0.05)),
                   "Wheel_R": ((0.0, -0.165, 0.0), (0.19, 0.19, 0.05)),
                   "CasterWheel": ((-0.2, 0.0, -0.04), (0.07, 0.07, 0.03))},
    "PatrolBot": {"Wheel_L": ((0.0, 0.2, 0.0), (0.25, 0.25, 0.07)),
                  "Wheel_R": ((0.0, -0.2, 0.0), (0.25, 0.25, 0.07)),
                  "CasterWheel": ((-0.25, 0.0, -0.05), (0.1, 0.1, 0.05))},
    "SegwayRMP400": {"wheel1": ((0.3, 0.35, 0.0), (0.53, 0.53, 0.2)),
                     "wheel2": ((0.3, -0.35, 0.0), (0.53, 0.53, 0.2)),
                     "wheel3": ((-0.3, 0.35, 0.0), (0.53, 0.53, 0.2)),
                     "wheel4": ((-0.3, -0.35, 0.0), (0.53, 0.53, 0.2))},
}
COMPONENT_PROPS = {
    "Battery": {"DischargingRate": 0.05},
    "PTU": {"Speed": 1.0, "Manual": False, "Tolerance": 0.01},
    "Gripper": {"Angle": 60.0, "Distance": 0.5},
    "Sick": {"Visible_arc": False, "laser_range": 30.0, "scan_window": 180.0, "resolution": 1.0},
    "Hokuyo": {"Visible_arc": False, "laser_range": 30.0, "scan_window": 270.0,
               "resolution": 0.25},
    "SickLDMRS": {"Visible_arc": False, "laser_range": 30.0, "scan_window": 100.0,
                  "resolution": 0.25, "layers": 4, "layer_separation": 0.8, "layer_offset": 0.125},
    "Infrared": {"Visible_arc": True, "laser_range": 2.0, "scan_window": 20.0, "resolution": 1.0},
    "Proximity": {"Range": 30.0, "Track": "Robot_Tag"},
    "SearchAndRescue": {"Heal_range": 2.0, "Abilities": "1,2"},
}
FREQUENCY = {"Proximity": 12, "SearchAndRescue": 6, "Sick": 10, "Hokuyo": 10, "SickLDMRS": 4,
             "Infrared": 10}
LASERS = {"LaserScanner", "Sick", "Hokuyo", "SickLDMRS", "Infrared"}


def laser_arc(props):
    """The vertices of the arc the builder's create_laser_arc() makes from the
    laser's properties (builder/sensors.py, LaserSensorWithArc): the centre,
    then per layer the rays from -window/2 (+ offset on even layers) every
    `resolution` degrees, the layers from the top down."""
    resolution, window = props.get("resolution", 1.0), props.get("scan_window", 180.0)
    if "layers" in props:
        layers, sep, offset = props["layers"], props["layer_separation"], props["layer_offset"]
    else:
        layers, sep, offset = 1, 0.0, 0.0
    verts = [[0.0, 0.0, 0.0]]
    v_angle = sep * (layers - 1) / 2.0 if layers > 1 else 0.0
    for layer in range(layers):
        start, end = -window / 2.0, window / 2.0
        if layer % 2 == 0:
            start += offset
            end += offset
        angle = start
        while angle <= end:
            verts.append([math.cos(math.radians(angle)), math.sin(math.radians(angle)),
                          math.sin(math.radians(v_angle))])
            angle = angle + resolution
        v_angle -= sep
    return verts
# The logic sensors a builder class puts on the component's object (the
# controller's sensors, blenderapi.controller() in the component's action):
# Collision replaces the Always sensor by a Collision sensor; SearchAndRescue
# adds a Radar (60 degrees, 10 m). Neither ever fires here (no physics).
LOGIC_SENSORS = {
    "Collision": lambda: [fake_blender.LogicSensor("Collision")],
    "SearchAndRescue": lambda: [fake_blender.LogicSensor("Always"),
                                fake_blender.LogicSensor("Radar", angle=60.0, distance=10.0)],
    # gripper.blend's bricks: a Radar (Angle, Distance; property Graspable) and
    # the two animation actuators
    "Gripper": lambda: [fake_blender.LogicSensor("Always"),
                        fake_blender.LogicSensor("Radar", angle=60.0, distance=0.5,
                                                 triggered=False)],
}
LOGIC_ACTUATORS = {"Gripper": ["Close_anim", "Open_anim"]}
# ptu.blend's meshes, the PTU's children the class turns: PanBase, and
# TiltBase on it (model parts: not listed once the class has them)
PTU_BASES = {"PanBase": (None, (0.0, 0.0, 0.0)), "TiltBase": ("PanBase", (0.0, 0.0, 0.1))}
# Components whose Python controller only the builder's own logic sensor
# triggers (not an Always sensor): their action() runs when that sensor
# fires, which nothing makes it do here. So a Collision keeps its initial
# record (timestamp 0.0) while nothing touches it, as in MORSE.
TRIGGERED = {"Collision"}
# The root's z at rest in MORSE's .blend files (reference §4.4; morsim's
# rest_z in lib/components/<robot>.c)
REST_Z = {"ATRV": 0.10, "Pioneer3DX": 0.10, "SegwayRMP400": 0.20, "PatrolBot": 0.17}
SOCKET_RM = "morse.middleware.socket_request_manager.SocketRequestManager"
SOCKET_DSM = "morse.middleware.socket_datastream.SocketDatastreamManager"


def _loopback_socket_module():
    """The `socket` module MORSE's files see, except that binding '' (all
    interfaces, MORSE's choice) binds 127.0.0.1: tests stay on loopback."""

    class LoopbackSocket(_socket.socket):
        def bind(self, address):
            host, port = address
            super().bind((HOST if host == "" else host, port))

        def accept(self):
            fd, addr = self._accept()
            sock = _socket.socket(self.family, self.type, self.proto, fileno=fd)
            return sock, addr

    mod = types.ModuleType("socket")
    mod.__dict__.update(_socket.__dict__)
    mod.socket = LoopbackSocket
    return mod


# MORSE ran on the Python its Blender bundled (3.5 for Blender 2.79).
# Python 3.10 changed two texts that MORSE's error answers embed: a
# TypeError names the method qualified (`MotionVW.set_speed() missing ...`,
# was `set_speed() missing ...`), and float() of a non-number says "a real
# number" (was "a number"). The oracle puts the old wording back.
_PY_TEXT = [(re.compile(r"\b[A-Za-z_]\w*\.(\w+\(\))"), r"\1"),
            (re.compile(r"must be a string or a real number"), "must be a string or a number")]
_on_incoming_request = morse_request_manager.RequestManager.on_incoming_request


def _on_incoming_request_py35(self, component, service, params):
    try:
        return _on_incoming_request(self, component, service, params)
    except morse_exceptions.MorseWrongArgsError as e:
        for pattern, repl in _PY_TEXT:
            e.value = pattern.sub(repl, e.value)
        raise


morse_request_manager.RequestManager.on_incoming_request = _on_incoming_request_py35

srm.socket = _loopback_socket_module()
sds.socket = srm.socket
srm.SERVER_HOST = ""


class Oracle:
    def __init__(self, scene, port, stream_base):
        self.scene = scene
        st = STATE.storage
        env = scene.get("environment", {})
        # Objects every MORSE scene has besides the robots (builder): the
        # script holder with the environment settings, the dt analyser
        # BestEffort needs; get_scene_objects leaves both out.
        ssr = fake_blender.GameObject("Scene_Script_Holder", {
            "environment_file": env.get("name", "empty"),
            "time_management": 0,
            "use_relative_time": env.get("relative_time", False)})
        STATE.scene.objects.append(ssr)
        STATE.scene.objects.append(fake_blender.GameObject("__morse_dt_analyser"))
        # The viewer's camera, as the builder's Environment placed it.
        cam = env.get("camera", {})
        self.camera = fake_blender.Camera(
            "CameraFP", location=cam.get("location", fake_blender.CAMERA_LOCATION),
            rotation=cam.get("rotation", fake_blender.CAMERA_ROTATION),
            clip=(cam.get("clip_start", fake_blender.CAMERA_CLIP[0]),
                  cam.get("clip_end", fake_blender.CAMERA_CLIP[1])),
            lens=cam.get("focal_length", fake_blender.CAMERA_LENS))
        STATE.scene.objects.append(self.camera)

        st.morse_initialised = False
        st.time = TimeStrategies.make(ssr["time_management"], ssr["use_relative_time"])
        st.componentDict = {}
        st.robotDict = {}
        st.overlayDict = {}
        st.datastreams = {}
        st.stream_managers = {}
        st.serviceObjectDict = {}
        st.blender_objects = {}
        st.internal_syncer = None
        st.morse_services = morse_services_mod.MorseServices()
        st.zone_manager = ZoneManager()

        # create_dictionaries(): every object without a parent is reset by
        # reset_objects (the robots are added below)
        st.blender_objects[self.camera] = (self.camera.worldPosition, self.camera.worldOrientation)
        # create_dictionaries(): robots, then their components
        self.robots, self.components = [], []
        for r in scene.get("robots", []):
            pos = list(r.get("translate", [0.0, 0.0, 0.0]))
            pos[2] += REST_Z.get(r["type"], 0.0)
            props = {"Robot_Tag": True, "classpath": CLASSES[r["type"]]}
            props.update(ROBOT_PROPS.get(r["type"], {}))
            props.update(r.get("properties", {}))
            obj = fake_blender.GameObject(r["name"], props, position=pos,
                                          rotation=r.get("rotate", [0.0, 0.0, 0.0]),
                                          physics=r["type"] not in NO_PHYSICS)
            STATE.scene.objects.append(obj)
            st.blender_objects[obj] = (obj.worldPosition, obj.worldOrientation)
            wheels = []
            for wname, (wpos, dims) in WHEELS.get(r["type"], {}).items():
                name, n = wname, 0  # a second robot's wheels: Blender's .001 names
                while name in STATE.objectdata:
                    n += 1
                    name = "%s.%03d" % (wname, n)
                for key in ["WheelFLName", "WheelFRName", "WheelRLName", "WheelRRName",
                            "CasterWheelName"]:
                    if obj.get(key) == wname:
                        obj[key] = name
                wheel = fake_blender.GameObject(name, parent=obj, position=wpos, physics=True)
                STATE.scene.objects.add_unlisted(wheel)
                STATE.objectdata[name] = fake_blender.ObjectData(dimensions=dims)
                wheels.append(wheel)
            for c in r.get("components", []):
                cprops = {"Component_Tag": True, "classpath": CLASSES[c["type"]],
                          "frequency": c.get("frequency", FREQUENCY.get(c["type"], 60))}
                cprops.update(COMPONENT_PROPS.get(c["type"], {}))
                level = c.get("level")
                klass = get_class(CLASSES[c["type"]])
                if level is None and c.get("stream") is not None and hasattr(klass, "_levels"):
                    # the builder's add_stream() sets the class's default level
                    level = [k for k, v in klass._levels.items() if v[2]][0]
                if level is not None:
                    cprops["abstraction_level"] = level
                cprops.update(c.get("properties", {}))
                cobj = fake_blender.GameObject(c["name"], cprops, parent=obj,
                                               position=c.get("translate", [0.0, 0.0, 0.0]),
                                               rotation=c.get("rotate", [0.0, 0.0, 0.0]))
                if c["type"] in LASERS:
                    # its arc (a mesh child), named as Blender names a second one
                    name = "Arc_%d" % cprops.get("scan_window", 180.0)
                    base, n = name, 0
                    while name in STATE.objectdata:
                        n += 1
                        name = "%s.%03d" % (base, n)
                    arc = fake_blender.GameObject(name, parent=cobj)
                    STATE.objectdata[name] = fake_blender.ObjectData(vertices=laser_arc(cprops))
                if c["type"] == "PTU":
                    made = {}
                    for bname, (bparent, bpos) in PTU_BASES.items():
                        made[bname] = fake_blender.GameObject(
                            bname, parent=made[bparent] if bparent else cobj, position=bpos)
                if c["type"] in LOGIC_SENSORS:
                    cobj.controller = fake_blender.Controller(
                        cobj, LOGIC_SENSORS[c["type"]](), LOGIC_ACTUATORS.get(c["type"], ()))
                cobj.controller.triggered = c["type"] in TRIGGERED
                STATE.scene.objects.append(cobj)
                if c.get("parent") not in (None, r["name"]):
                    # mounted on another component (ptu.append(sensor)): its
                    # pose given in the robot's frame, kept
                    cobj.setParent(STATE.scene.objects[c["parent"]])
            STATE.controller = obj.controller
            robot = create_instance(props["classpath"], obj, None)
            st.robotDict[obj] = robot
            for wheel in wheels:  # the builder's unparent_wheels() (the caster too)
                wheel.removeParent()
            robot.components = []
            for cobj in obj.childrenRecursive:
                if "Component_Tag" not in cobj:
                    continue
                robot.components.append(cobj)
                STATE.controller = cobj.controller
                inst = create_instance_level(cobj["classpath"], cobj.get("abstraction_level"),
                                             cobj, robot)
                for child in list(cobj.children):
                    if child.name.startswith("Arc_"):  # a model part: not listed
                        child.removeParent()
                        STATE.scene.objects.add_unlisted(child)
                st.componentDict[cobj.name] = inst
                self.components.append(inst)
            for inst in self.components:
                base = getattr(inst, "_pan_base", None)
                if base is not None and base.parent is inst.bge_object:
                    # a PTU's bases are model parts, not listed; what it carries
                    # (put on its TiltBase by its init) is listed under it
                    tilt = inst._tilt_base
                    base.removeParent()
                    for child in list(tilt.children):
                        child.setParent(inst.bge_object)
            self.robots.append(robot)

        # Zones (the builder's Zone: a 2 m cube scaled by size / 2; main.py adds
        # every object with Zone_Tag to the zone manager)
        for z in scene.get("zones", []):
            zprops = {"Zone_Tag": True, "Type": z["type"]}
            zprops.update(z.get("properties", {}))
            zobj = fake_blender.GameObject(z["name"], zprops,
                                           position=z.get("translate", [0.0, 0.0, 0.0]),
                                           rotation=z.get("rotate", [0.0, 0.0, 0.0]))
            zobj.worldScale = fake_blender.Vector([v / 2.0 for v in z.get("size", [2.0, 2.0, 2.0])])
            zobj.meshes = [fake_blender.Mesh()]
            STATE.scene.objects.append(zobj)
            st.blender_objects[zobj] = (zobj.worldPosition, zobj.worldOrientation)
            st.zone_manager.add(zobj)

        # init_supervision_services(): the socket manager binds the port
        srm.SERVER_PORT = port
        from morse.services.communication_services import Communication
        from morse.services.supervision_services import Supervision
        from morse.services.time_services import TimeServices
        for svc in (Supervision(), TimeServices(), Communication()):
            st.serviceObjectDict[svc.name()] = svc
            if not st.morse_services.add_request_manager(SOCKET_RM):
                raise SystemExit("the socket request manager did not start")
            st.morse_services.register_request_manager_mapping(svc.name(), SOCKET_RM)
            svc.register_services()
        self.request_manager = st.morse_services.request_managers()[SOCKET_RM]

        # link_services(): components and robots asking for services
        for r in scene.get("robots", []):
            named = [(r["name"], r.get("services", False))]
            named += [(c["name"], c.get("services", False)) for c in r.get("components", [])]
            for name, wanted in named:
                if not wanted:
                    continue
                inst = st.componentDict.get(name) or st.robotDict[STATE.scene.objects[name]]
                st.morse_services.register_request_manager_mapping(name, SOCKET_RM)
                inst.register_services()

        # link_datastreams(): one SocketDatastreamManager, a port per stream
        streamed = [c for r in scene.get("robots", []) for c in r.get("components", [])
                    if c.get("stream") is not None]
        self.stream_ports = {}
        if streamed:
            dsm = create_instance(SOCKET_DSM, [], {})
            st.stream_managers[SOCKET_DSM] = dsm
            for i, c in enumerate(sorted(streamed, key=lambda c: c["name"])):
                inst = st.componentDict[c["name"]]
                out = isinstance(inst, sys.modules["morse.core.sensor"].Sensor)
                mw = [SOCKET_DSM,
                      "morse.middleware.socket_datastream.Socket" + ("Publisher" if out else "Reader"),
                      "OUT" if out else "IN", {"port": stream_base + i}]
                st.datastreams[c["name"]] = [mw]
                dsm.register_component(c["name"], inst, mw)
                self.stream_ports[c["name"]] = mw[3]["port"]
        st.morse_initialised = True

    def tick(self):
        st = STATE.storage
        for m in st.stream_managers.values():
            m.action()
        STATE.frame_time += TICK
        st.time.update()
        for r in self.robots:
            STATE.controller = r.bge_object.controller
            r.action()
        for c in self.components:
            contr = c.bge_object.controller
            if getattr(contr, "triggered", False) and not contr.sensors[-1].positive:
                continue  # its logic sensor did not fire
            STATE.controller = contr
            c.action()
        STATE.controller = None
        for obj in STATE.scene.objects:
            obj.step(TICK)
        for svc in st.serviceObjectDict.values():
            svc.action()
        st.morse_services.process()

    def crashed(self, exc):
        """MORSE would exit here: tell every service client first."""
        text = "".join(traceback.format_exception_only(type(exc), exc)).strip().replace("\n", " ")
        rm = self.request_manager
        for s in list(rm._client_sockets):
            try:
                s.sendall(("!MORSE-CRASHED %s\n" % text).encode("utf-8", "backslashreplace"))
            except OSError:
                pass
            s.close()
            rm._client_sockets.remove(s)
            rm._results_to_output.pop(s, None)
        logging.getLogger("morse.oracle").warning("MORSE crashed: %s\n%s", text,
                                                  "".join(traceback.format_exception(exc)))

    def wait(self):
        """Up to WALL_PERIOD between ticks, less when a request comes in (the
        next tick reads it at once); never less than a tenth of it."""
        rm = self.request_manager
        socks = [x for x in rm._client_sockets + [rm._server] if x is not None]
        t0 = time.monotonic()
        try:
            select.select(socks, [], [], WALL_PERIOD)
        except (OSError, ValueError):  # a socket closed meanwhile
            pass
        left = WALL_PERIOD / 10 - (time.monotonic() - t0)
        if left > 0:
            time.sleep(left)

    def run(self, standby=False):
        if standby:  # a spare (harness.py): listening, not ticking until woken
            signal.sigwait([signal.SIGUSR1])
        while not STATE.quit_requested:
            try:
                self.tick()
            except Exception as exc:  # noqa: BLE001 (MORSE's excepthook exits)
                self.crashed(exc)
                sys.stderr.flush()
                os._exit(70)  # as MORSE's excepthook did (and at once)
            self.wait()
        # the answer to `quit` went out in the last process(); finalise
        self.request_manager.finalization()


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scene", required=True, help="a morsim scene file (doc/scene-format.md)")
    ap.add_argument("--port", type=int, required=True, help="service port")
    ap.add_argument("--stream-base", type=int, default=0,
                    help="first stream port (one per streamed component, in sorted-name order)")
    ap.add_argument("--log-level", default="WARNING")
    ap.add_argument("--standby", action="store_true",
                    help="once ready, wait for SIGUSR1 before the first tick (a spare MORSE)")
    args = ap.parse_args(argv)
    logging.basicConfig(stream=sys.stderr, level=getattr(logging, args.log_level.upper()),
                        format="[%(levelname)s] %(name)s: %(message)s")
    logging.getLogger("morse").setLevel(getattr(logging, args.log_level.upper()))
    with open(args.scene) as f:
        scene = json.load(f)
    if args.standby:  # SIGUSR1 must wait for sigwait, not kill the process
        signal.pthread_sigmask(signal.SIG_BLOCK, [signal.SIGUSR1])
    oracle = Oracle(scene, args.port, args.stream_base)
    # The ready line (MORSE logs it at INFO, which the oracle keeps quiet).
    print("Socket service manager now listening on port %d." % srm.SERVER_PORT, file=sys.stderr)
    for name, port in sorted(oracle.stream_ports.items()):
        print("stream %s on port %d" % (name, port), file=sys.stderr)
    sys.stderr.flush()
    oracle.run(standby=args.standby)


if __name__ == "__main__":
    main()
