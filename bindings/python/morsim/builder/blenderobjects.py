"""MORSE's mesh helpers (``Cube``, ``Sphere``...): accepted, not simulated yet."""

from ._classes import export as _export
from ._core import MESH_HELPERS as _NAMES

_export(globals(), _NAMES)
__all__ = list(_NAMES)
