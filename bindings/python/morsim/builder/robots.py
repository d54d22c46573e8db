"""MORSE's builder robots (`from morsim.builder.robots import *`)."""

from ._classes import ROBOT_NAMES as _NAMES, export as _export
from ._core import GroundRobot, Robot, WheeledRobot  # noqa: F401

_export(globals(), _NAMES)
__all__ = list(_NAMES) + ["GroundRobot", "Robot", "WheeledRobot"]
