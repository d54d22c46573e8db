"""A MORSE builder script for morsim: the only change from MORSE is the
import line (``from morse.builder import *`` -> ``from morsim.builder import *``).

Run it with:

    morsim run examples/scene_atrv.py            # or: python3 -m morsim run ...

then drive it with ``examples/drive_client.py`` (morsim.client or pymorse),
or step it with ``examples/lockstep_loop.py``.

``robot`` is an ATRV with a Pose sensor and a MotionVW actuator; ``robot2``
is an ATRV with a Pose sensor and a Waypoint actuator. Both expose socket
streams and services. The optional environment variables
MORSIM_STREAM_PORT_BASE and MORSIM_SYNC_PORT move the stream ports (hints
base+1..base+4) and the time-sync port, so that several copies can run side
by side (the tests do that); without them MORSE's defaults apply (streams
from 60000, sync port 6000).
"""

import os

from morsim.builder import *

base = int(os.environ.get("MORSIM_STREAM_PORT_BASE", "0"))


def port(i):
    return base + i if base else None


# The first robot: a pose sensor and a (v, w) motion controller.
robot = ATRV()

pose = Pose()
pose.add_stream('socket', port=port(1))
pose.add_service('socket')
robot.append(pose)

motion = MotionVW()
motion.add_stream('socket', port=port(2))
motion.add_service('socket')
robot.append(motion)

# The second robot, 5 m behind and 3 m to the left, goes to waypoints.
robot2 = ATRV()
robot2.translate(x=-5.0, y=3.0)

pose2 = Pose()
pose2.name = 'pose'
pose2.add_stream('socket', port=port(3))
robot2.append(pose2)

waypoint = Waypoint()
waypoint.add_interface('socket', port=port(4))
robot2.append(waypoint)

env = Environment('empty', fastmode=True)
# A sync port for examples/lockstep_loop.py: with no sync client connected
# the simulation runs free, as in MORSE.
env.configure_stream_manager('socket', time_sync=True,
                             sync_port=int(os.environ.get("MORSIM_SYNC_PORT", "6000")))
env.set_camera_location([10.0, -10.0, 10.0])  # the CameraFP (simulation get_camarafp_position)
