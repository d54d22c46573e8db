"""MORSE's builder actuators (`from morsim.builder.actuators import *`)."""

from ._classes import ACTUATOR_NAMES as _NAMES, export as _export
from ._core import ActuatorCreator  # noqa: F401

_export(globals(), _NAMES)
__all__ = list(_NAMES) + ["ActuatorCreator"]
