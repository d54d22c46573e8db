"""Every ground robot, sensor and actuator of MORSE's catalogue in one
MORSE builder script (the only change from MORSE is the import line), in
``indoors-1/boxes``:

    morsim run examples/scene_ground_catalogue.py

Every component streams on a socket and offers its services. Streams take
the ports MORSE would (from 60000) unless MORSIM_STREAM_PORT_BASE is set,
in which case they take base+1, base+2... in the order of this script (the
tests do that, to stay clear of other servers). ``morsim components`` lists
what each type's record and properties are.

The robots, by what they carry:

* ``atrv`` (ATRV, facing the boxes): the sensors that read the robot's own
  motion (Pose, Odometry, Velocity, Gyroscope, Accelerometer, Battery,
  Clock), the range sensors (Sick, Proximity, RadarAltimeter,
  SearchAndRescue), Collision, and MotionVW to drive it.
* ``b21`` (B21): the other lasers (Hokuyo, SickLDMRS, Infrared, a bare
  LaserScanner) and a Waypoint.
* ``pioneer`` (Pioneer3DX) and ``segway`` (SegwayRMP400): MotionVWDiff.
* ``morsy`` (Morsy): MotionXYW.
* ``patrolbot`` (PatrolBot): Destination.
* ``jido`` (Jido): a PTU with a PTUPosture on it, a KukaLWR arm with its
  ArmaturePose, and a Gripper.
* ``pinned`` (ATRV): Teleport, Orientation, ForceTorque, ExternalForce, Drag,
  and a Pose to see where Teleport holds it.
* ``victim`` (Victim), for SearchAndRescue; ``fake`` (FakeRobot) with a
  stand-alone Pose and Clock.
"""

import math
import os

from morsim.builder import *

_base = int(os.environ.get("MORSIM_STREAM_PORT_BASE", "0"))
_next = [0]


def socket(component):
    """A stream and services for `component` (a port from the base if set)."""
    _next[0] += 1
    component.add_stream('socket', port=_base + _next[0] if _base else None)
    component.add_service('socket')
    return component


def fit(robot, component, name):
    component.name = name
    robot.append(component)
    return socket(component)


# -- the motion and range sensors, and MotionVW, on an ATRV facing the boxes
atrv = ATRV()
atrv.translate(x=2.0, y=0.0)
atrv.rotate(z=math.pi)
for cls, name in ((Pose, 'pose'), (Odometry, 'odometry'), (Velocity, 'velocity'),
                  (Gyroscope, 'gyroscope'), (Accelerometer, 'accelerometer'),
                  (Battery, 'battery'), (Clock, 'clock'), (Sick, 'sick'),
                  (Proximity, 'proximity'), (RadarAltimeter, 'altimeter'),
                  (SearchAndRescue, 'rescue'), (MotionVW, 'motion')):
    fit(atrv, cls(), name)
collision = Collision()
collision.translate(x=0.6, z=0.3)
collision.properties(only_objects_with_property='Object')
fit(atrv, collision, 'collision')

# -- the other lasers and a Waypoint on a B21
b21 = B21()
b21.translate(x=2.0, y=-4.0)
b21.rotate(z=math.pi)
for cls, name in ((Hokuyo, 'hokuyo'), (SickLDMRS, 'ldmrs'), (Infrared, 'infrared'),
                  (LaserScanner, 'laser'), (Waypoint, 'waypoint')):
    fit(b21, cls(), name)

# -- differential drives
pioneer = Pioneer3DX()
pioneer.translate(x=6.0, y=4.0)
fit(pioneer, MotionVWDiff(), 'motion')
fit(pioneer, Pose(), 'pose')

segway = SegwayRMP400()
segway.translate(x=6.0, y=-4.0)
fit(segway, MotionVWDiff(), 'motion')

# -- holonomic motion and a destination
morsy = Morsy()
morsy.translate(x=9.0, y=4.0)
fit(morsy, MotionXYW(), 'motion')
fit(morsy, Pose(), 'pose')

patrolbot = PatrolBot()
patrolbot.translate(x=9.0, y=-4.0)
fit(patrolbot, Destination(), 'destination')

# -- joints: a pan-tilt unit with its posture, an arm with its pose, a gripper
jido = Jido()
jido.translate(x=12.0, y=0.0)
ptu = PTU()
ptu.translate(z=1.4)
fit(jido, ptu, 'ptu')
posture = PTUPosture()
posture.name = 'posture'
ptu.append(posture)
socket(posture)
arm = KukaLWR()
arm.translate(x=0.2, z=0.9)
fit(jido, arm, 'arm')
arm_pose = ArmaturePose()
arm_pose.name = 'arm_pose'
arm.append(arm_pose)
socket(arm_pose)
fit(jido, Gripper(), 'gripper')

# -- the actuators that pin or push a robot, on their own ATRV
pinned = ATRV()
pinned.translate(x=15.0, y=4.0)
for cls, name in ((Teleport, 'teleport'), (Orientation, 'orientation'),
                  (ForceTorque, 'force'), (ExternalForce, 'wind'), (Pose, 'pose')):
    fit(pinned, cls(), name)
drag = Drag()  # unexportable in MORSE: no stream, services only
drag.name = 'drag'
pinned.append(drag)
drag.add_service('socket')

# -- someone to rescue, and a stand-alone sensor parent
victim = Victim()
victim.translate(x=0.0, y=0.0)

fake = FakeRobot()
fake.translate(x=15.0, y=-4.0, z=1.0)
fit(fake, Pose(), 'pose')
fit(fake, Clock(), 'clock')

env = Environment('indoors-1/boxes', fastmode=True)
