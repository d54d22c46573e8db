"""MORSE's builder sensors (`from morsim.builder.sensors import *`)."""

from ._classes import SENSOR_NAMES as _NAMES, export as _export
from ._core import SensorCreator  # noqa: F401

_export(globals(), _NAMES)
__all__ = list(_NAMES) + ["SensorCreator"]
