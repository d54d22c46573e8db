"""MORSE's builder API on morsim: ``from morsim.builder import *`` replaces
``from morse.builder import *`` and the rest of a MORSE scene script runs
unchanged under ``morsim run scene.py``.

    from morsim.builder import *

    robot = ATRV()
    pose = Pose()
    pose.add_stream('socket')
    robot.append(pose)            # named robot.pose
    motion = MotionVW()
    motion.add_interface('socket')
    robot.append(motion)          # named robot.motion
    env = Environment('empty', fastmode=True)

Every class of MORSE's catalogue exists; the ones libmorsim does not
implement yet raise :class:`morsim.errors.NotSupportedError` naming the class
when they are constructed. As in MORSE, the module has no ``__all__``, so the
star import also brings ``math`` and the submodules.
"""

import math  # noqa: F401  (MORSE's star import exports it; scripts use it)

from ..errors import (MorseBuilderError, MorseBuilderUnexportableError,  # noqa: F401
                      NotSupportedError)
from ..catalogue import use_type_registry  # noqa: F401
from ._core import (AbstractComponent, ActuatorCreator, Component, GroundRobot,  # noqa: F401
                    PassiveObject, Robot, SensorCreator, WheeledRobot, Zone, current_environment,
                    reset_scene)
from .environment import Environment, TimeStrategies, load_scene_file  # noqa: F401
from .fleet import Fleet  # noqa: F401  (not MORSE: doc/fleet-streams.md)
from .robots import *  # noqa: F401,F403
from .sensors import *  # noqa: F401,F403
from .actuators import *  # noqa: F401,F403
from .blenderobjects import *  # noqa: F401,F403
