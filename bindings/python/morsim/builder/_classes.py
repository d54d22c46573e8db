"""The catalogue classes, created once (see morsim.catalogue)."""

from .. import catalogue
from ._core import MESH_HELPERS, _mesh_class, build_catalogue

CLASSES = build_catalogue()
MESHES = {name: _mesh_class(name) for name in MESH_HELPERS}


def export(namespace, names):
    for n in names:
        namespace[n] = CLASSES[n] if n in CLASSES else MESHES[n]


def _named(kind):
    return [n for n, cls in CLASSES.items() if cls._kind == kind]


ROBOT_NAMES = _named(catalogue.ROBOT)
SENSOR_NAMES = _named(catalogue.SENSOR)
ACTUATOR_NAMES = _named(catalogue.ACTUATOR)
