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


def aerial_robot(robot, actuator, services=True, **where):
    """Puts `robot` at `where`, gives it a streamed Pose (`<robot>_pose`)
    and mounts `actuator` on it, streamed (and with its services unless
    `services` is False). Returns the actuator."""
    robot.translate(**where)
    pose = Pose(robot.name + '_pose')
    robot.append(pose)
    pose.add_stream('socket')
    robot.append(actuator)
    actuator.add_stream('socket')
    if services:
        actuator.add_service('socket')
    return actuator


aerial_robot(Quadrotor('quad'), RotorcraftWaypoint('motion'), x=0.0, y=0.0, z=2.0)
aerial_robot(Quadrotor('vquad'), RotorcraftVelocity('motion'), x=5.0, y=-5.0, z=2.0)
aerial_robot(Quadrotor('aquad'), RotorcraftAttitude('motion'), x=-5.0, y=-5.0, z=2.0)
aerial_robot(Quadrotor('dquad'), QuadrotorDynamicControl('motors'), x=-5.0, y=5.0, z=0.0)
aerial_robot(QUAD2012('quad2012'), StabilizedQuadrotor('motion'), x=5.0, y=5.0)
aerial_robot(RMax('rmax'), MotionVW('motion'), x=0.0, y=10.0, z=10.0)
destination = aerial_robot(Submarine('submarine'), Destination('destination'),
                           x=0.0, y=-15.0, z=20.0)
destination.properties(Speed=2.0, Tolerance=0.3, RemainAtDestination=True)
aerial_robot(Hummer('hummer'), SteerForce('steer_force'), services=False, x=0.0, y=-30.0)

env = Environment('empty', fastmode=True)
env.add_service('socket')
