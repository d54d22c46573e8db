"""MORSE's aerial robots and vehicles in one MORSE builder script (the only
change from MORSE is the import line), in ``empty``:

    morsim run examples/scene_aerial.py

Every actuator streams on a socket and offers its services; each robot
has a Pose. Streams take the ports MORSE would (from 60000) unless
MORSIM_STREAM_PORT_BASE is set. ``morsim components`` lists what each
type's record and properties are.

* ``quad`` (Quadrotor, 2 m up): RotorcraftWaypoint, which holds it where it
  starts; ``quad.motion goto [10, 5, 10, 1.0]`` flies it there.
* ``vquad`` (Quadrotor): RotorcraftVelocity (``setvel``).
* ``aquad`` (Quadrotor): RotorcraftAttitude; thrust 0.4905 holds its 2 kg.
* ``dquad`` (Quadrotor): QuadrotorDynamicControl, four motor speeds (731.4
  rad/s each hover).
* ``quad2012`` (QUAD2012): StabilizedQuadrotor (``set_cons``, ``stop``).
* ``rmax`` (RMax, 10 m up): MotionVW; an RMax nothing drives falls, as in
  MORSE.
* ``submarine`` (Submarine, 20 m up): Destination.
* ``hummer`` (Hummer): SteerForce (negative force = forward).
"""

from morsim.builder import *

quad = Quadrotor('quad')
quad.translate(x=0.0, y=0.0, z=2.0)
quad_pose = Pose()
quad.append(quad_pose)
quad_pose.add_stream('socket')
quad_motion = RotorcraftWaypoint('motion')
quad.append(quad_motion)
quad_motion.add_stream('socket')
quad_motion.add_service('socket')

vquad = Quadrotor('vquad')
vquad.translate(x=5.0, y=-5.0, z=2.0)
vquad_pose = Pose()
vquad.append(vquad_pose)
vquad_pose.add_stream('socket')
vquad_motion = RotorcraftVelocity('motion')
vquad.append(vquad_motion)
vquad_motion.add_stream('socket')
vquad_motion.add_service('socket')

aquad = Quadrotor('aquad')
aquad.translate(x=-5.0, y=-5.0, z=2.0)
aquad_pose = Pose()
aquad.append(aquad_pose)
aquad_pose.add_stream('socket')
aquad_motion = RotorcraftAttitude('motion')
aquad.append(aquad_motion)
aquad_motion.add_stream('socket')
aquad_motion.add_service('socket')

dquad = Quadrotor('dquad')
dquad.translate(x=-5.0, y=5.0, z=0.0)
dquad_pose = Pose()
dquad.append(dquad_pose)
dquad_pose.add_stream('socket')
dquad_motors = QuadrotorDynamicControl('motors')
dquad.append(dquad_motors)
dquad_motors.add_stream('socket')
dquad_motors.add_service('socket')

quad2012 = QUAD2012('quad2012')
quad2012.translate(x=5.0, y=5.0)
quad2012_pose = Pose()
quad2012.append(quad2012_pose)
quad2012_pose.add_stream('socket')
quad2012_motion = StabilizedQuadrotor('motion')
quad2012.append(quad2012_motion)
quad2012_motion.add_stream('socket')
quad2012_motion.add_service('socket')

rmax = RMax('rmax')
rmax.translate(x=0.0, y=10.0, z=10.0)
rmax_pose = Pose()
rmax.append(rmax_pose)
rmax_pose.add_stream('socket')
rmax_motion = MotionVW('motion')
rmax.append(rmax_motion)
rmax_motion.add_stream('socket')
rmax_motion.add_service('socket')

submarine = Submarine('submarine')
submarine.translate(x=0.0, y=-15.0, z=20.0)
submarine_pose = Pose()
submarine.append(submarine_pose)
submarine_pose.add_stream('socket')
submarine_destination = Destination('destination')
submarine.append(submarine_destination)
submarine_destination.add_stream('socket')
submarine_destination.add_service('socket')
submarine_destination.properties(Speed=2.0, Tolerance=0.3, RemainAtDestination=True)

hummer = Hummer('hummer')
hummer.translate(x=0.0, y=-30.0)
hummer_pose = Pose()
hummer.append(hummer_pose)
hummer_pose.add_stream('socket')
steer_force = SteerForce('steer_force')
hummer.append(steer_force)
steer_force.add_stream('socket')

env = Environment('empty', fastmode=True)
env.add_service('socket')
