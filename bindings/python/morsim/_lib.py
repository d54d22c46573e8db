"""ctypes access to libmorsim: where the library is found, one declarative
table of prototypes, and the single place where negative return codes become
Python exceptions.

Search order for the shared library (the first that loads wins):

1. ``$MORSIM_LIBRARY`` (a path to the .so); if set and it does not load,
   that is an error, no fallback, so a wrong path is noticed;
2. next to the package: ``morsim/libmorsim.so.0`` and the directory that
   contains the ``morsim`` package (a wheel or an in-tree layout);
3. the system loader, by SONAME ``libmorsim.so.0`` (an installed package,
   or ``LD_LIBRARY_PATH``).

Nothing here is compiled: the bindings are plain Python over libmorsim.so.
"""

import ctypes
import json
import os
import threading

from . import errors

SONAME = "libmorsim.so.0"

# The header version these bindings were written against (MORSIM_VERSION_*).
BINDINGS_VERSION = (0, 1, 0)


class Pose(ctypes.Structure):
    """``morsim_pose``: world-frame position (m) and Euler angles (rad),
    MORSE's convention (roll about X, pitch about Y, yaw about Z)."""

    _fields_ = [
        ("x", ctypes.c_double),
        ("y", ctypes.c_double),
        ("z", ctypes.c_double),
        ("roll", ctypes.c_double),
        ("pitch", ctypes.c_double),
        ("yaw", ctypes.c_double),
    ]

    def as_dict(self):
        return {f: getattr(self, f) for f, _ in self._fields_}

    def __repr__(self):
        return "Pose(%s)" % ", ".join("%s=%r" % (f, getattr(self, f)) for f, _ in self._fields_)


LOG_FN = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_int, ctypes.c_char_p)
PROGRESS_FN = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_double, ctypes.c_uint64,
                               ctypes.c_double, ctypes.c_uint64)

_w = ctypes.c_void_p  # morsim_world *
_s = ctypes.c_char_p  # const char * (input, copied by the library)
_i = ctypes.c_int
_d = ctypes.c_double
_z = ctypes.c_size_t
_buf = ctypes.c_char_p  # char * output buffer (a create_string_buffer)

# How a function's return value is checked:
#   "err"  : 0 or a negative error (raise on < 0, return None)
#   "len"  : a non-negative value or a negative error (raise on < 0, return it)
#   None   : not an error code (returned as is)
# "w" in the flags means the first argument is the world, whose errmsg is
# attached to the exception.
PROTOTYPES = {
    # name: (restype, argtypes, check)
    "morsim_version": (ctypes.c_uint, [], None),
    "morsim_version_string": (_s, [], None),
    "morsim_strerror": (_s, [_i], None),
    "morsim_err_name": (_s, [_i], None),
    # world
    "morsim_world_new": (_i, [ctypes.POINTER(_w)], "err"),
    "morsim_world_free": (None, [_w], None),
    "morsim_world_errmsg": (_s, [_w], None),
    "morsim_world_set_tick_rate": (_i, [_w, _d], "err"),
    "morsim_world_set_time_strategy": (_i, [_w, _i], "err"),
    "morsim_world_set_time_scale": (_i, [_w, _d], "err"),
    "morsim_world_set_bind_address": (_i, [_w, _s], "err"),
    "morsim_world_set_service_port": (_i, [_w, _i], "err"),
    "morsim_world_set_time_sync": (_i, [_w, _i, _i], "err"),
    "morsim_world_set_view_port": (_i, [_w, _i], "err"),
    "morsim_world_set_relative_time": (_i, [_w, _i], "err"),
    "morsim_world_set_environment": (_i, [_w, _s], "err"),
    "morsim_environment_json": (_s, [_s], None),
    "morsim_world_set_gravity": (_i, [_w, _d], "err"),
    "morsim_world_set_seed": (_i, [_w, ctypes.c_uint64], "err"),
    "morsim_world_set_kinematic": (_i, [_w, _i], "err"),
    # cluster (doc/cluster.md)
    "morsim_world_set_cluster_node": (_i, [_w, _s], "err"),
    "morsim_world_set_cluster_domain": (_i, [_w, _i], "err"),
    "morsim_world_set_cluster_interfaces": (_i, [_w, _s], "err"),
    "morsim_world_set_cluster_time": (_i, [_w, _i, _i], "err"),
    "morsim_world_set_cluster_lease": (_i, [_w, _d], "err"),
    "morsim_world_set_cluster_rule": (_i, [_w, _s, _s, _d], "err"),
    "morsim_world_set_max_connections": (_i, [_w, _i], "err"),
    "morsim_world_set_memory_budget": (_i, [_w, _z], "err"),
    "morsim_world_set_log_level": (_i, [_w, _i], "err"),
    "morsim_world_set_log_callback": (_i, [_w, LOG_FN, ctypes.c_void_p], "err"),
    "morsim_world_set_progress_callback": (_i, [_w, _d, PROGRESS_FN, ctypes.c_void_p], "err"),
    # robots, components
    "morsim_robot_add": (_i, [_w, _s, _s], "err"),
    "morsim_robot_set_kinematic": (_i, [_w, _s, _i], "err"),
    "morsim_robot_set_node": (_i, [_w, _s, _s], "err"),
    "morsim_robot_node": (_s, [_w, _s], None),  # NULL: see the world's message
    "morsim_component_add": (_i, [_w, _s, _s], "err"),
    "morsim_object_set_pose": (_i, [_w, _s, ctypes.POINTER(Pose)], "err"),
    "morsim_object_set_property": (_i, [_w, _s, _s, _s], "err"),
    "morsim_object_set_game_property": (_i, [_w, _s, _s, _s], "err"),
    "morsim_component_set_frequency": (_i, [_w, _s, _d], "err"),
    "morsim_component_set_level": (_i, [_w, _s, _s], "err"),
    "morsim_component_add_stream": (_i, [_w, _s, _i], "err"),
    "morsim_component_add_service": (_i, [_w, _s], "err"),
    "morsim_component_add_modifier": (_i, [_w, _s, _s, _s], "err"),
    "morsim_world_load_scene": (_i, [_w, _s, _z], "err"),
    # run
    "morsim_world_start": (_i, [_w], "err"),
    "morsim_world_run": (_i, [_w], "err"),
    "morsim_world_step": (_i, [_w, _i], "err"),
    "morsim_world_poll": (_i, [_w], "len"),
    "morsim_world_stop": (_i, [_w], "err"),
    "morsim_world_stop_async": (_i, [_w], "err"),
    "morsim_world_quit_requested": (_i, [_w], None),
    # queries
    "morsim_world_time": (_d, [_w], None),
    "morsim_world_tick_count": (ctypes.c_uint64, [_w], None),
    "morsim_world_service_port": (_i, [_w], "len"),
    "morsim_world_sync_port": (_i, [_w], "len"),
    "morsim_world_view_port": (_i, [_w], "len"),
    "morsim_world_stream_port": (_i, [_w, _s], "len"),
    "morsim_object_get_pose": (_i, [_w, _s, ctypes.POINTER(Pose)], "err"),
    "morsim_world_request": (_i, [_w, _s, _z, _buf, _z], "len"),
    # recording (doc/recording.md)
    "morsim_world_record": (_i, [_w, _s, _s], "err"),
    "morsim_world_set_start_time": (_i, [_w, _d], "err"),
    "morsim_world_feed_stream": (_i, [_w, _s, _s, _z], "err"),
    "morsim_world_feed_request": (_i, [_w, ctypes.c_uint64, _s, _z], "err"),
    "morsim_component_get_data": (_i, [_w, _s, _buf, _z], "len"),
    "morsim_object_get_game_property": (_i, [_w, _s, _s, _buf, _z], "len"),
    # catalogue
    "morsim_type_count": (_i, [], None),
    "morsim_type_name": (_s, [_i], None),
    "morsim_type_kind": (_i, [_i], None),
    "morsim_types_json": (_s, [], None),
    "morsim_type_describe": (_i, [_i, _buf, _z], "len"),
}

# Functions whose first argument is a world (their errors carry its errmsg).
_TAKES_WORLD = {name for name, (_, args, _c) in PROTOTYPES.items() if args[:1] == [_w]}


def _decode(b):
    return b.decode("utf-8", "replace") if b is not None else ""


class Library:
    """The loaded library with every prototype of :data:`PROTOTYPES` applied.

    Attribute access gives the ctypes function, e.g. ``lib.morsim_world_new``.
    """

    def __init__(self, cdll, path):
        self.cdll = cdll
        self.path = path
        missing = []
        for name, (restype, argtypes, check) in PROTOTYPES.items():
            try:
                fn = getattr(cdll, name)
            except AttributeError:
                missing.append(name)
                continue
            fn.restype = restype
            fn.argtypes = argtypes
            if check is not None:
                fn.errcheck = self._make_check(name, check)
            setattr(self, name, fn)
        self.missing = missing

    def __getattr__(self, name):
        # Only reached for functions the library does not export.
        if name.startswith("morsim_") and name in PROTOTYPES:
            raise AttributeError("%s does not export %s (older library?)" % (self.path, name))
        raise AttributeError(name)

    def _make_check(self, fname, kind):
        takes_world = fname in _TAKES_WORLD

        def check(result, func, args):
            if result < 0:
                raise self.error(result, fname, args[0] if takes_world else None)
            if kind == "err":
                return None
            return result

        return check

    def error(self, code, function="", world=None):
        """Build the exception for negative return ``code`` of ``function``
        (the one place where codes become exceptions)."""
        name = _decode(self.morsim_err_name(code)) if "morsim_err_name" in self.__dict__ else ""
        text = _decode(self.morsim_strerror(code)) if "morsim_strerror" in self.__dict__ else ""
        detail = ""
        if world:
            detail = _decode(self.morsim_world_errmsg(world))
        cls = errors.error_class(name)
        return cls(code, name=name, strerror=text, function=function, detail=detail)

    def version(self):
        v = self.morsim_version()
        return ((v >> 16) & 0xFF, (v >> 8) & 0xFF, v & 0xFF)

    def types_catalogue(self):
        """The library's description of its types (``morsim_types_json``,
        documented in morsim.h), parsed: ``{"version": ..., "types": [...]}``."""
        text = self.morsim_types_json()
        if text is None:
            raise MemoryError("morsim_types_json: the library is out of memory")
        return json.loads(text.decode("utf-8"))

    def registered_types(self):
        """[(name, kind)] with kind in {"robot", "sensor", "actuator"}."""
        kinds = {0: "robot", 1: "sensor", 2: "actuator"}
        out = []
        for i in range(self.morsim_type_count()):
            name = self.morsim_type_name(i)
            if name is None:
                break
            out.append((_decode(name), kinds.get(self.morsim_type_kind(i), "unknown")))
        return out


def _candidates():
    env = os.environ.get("MORSIM_LIBRARY")
    if env:
        return [env], True
    here = os.path.dirname(os.path.abspath(__file__))
    return [
        os.path.join(here, SONAME),
        os.path.join(os.path.dirname(here), SONAME),
        SONAME,
    ], False


_lock = threading.Lock()
_library = None


def load():
    """Load libmorsim once (see the module docstring for the search order)
    and return the :class:`Library`. Raises LibraryNotFoundError."""
    global _library
    with _lock:
        if _library is not None:
            return _library
        paths, explicit = _candidates()
        tried = []
        for p in paths:
            if os.sep in p and not os.path.exists(p):
                tried.append("%s (no such file)" % p)
                continue
            try:
                cdll = ctypes.CDLL(p)
            except OSError as e:
                tried.append("%s (%s)" % (p, e))
                continue
            _library = Library(cdll, p)
            if _library.missing and len(_library.missing) == len(PROTOTYPES):
                _library = None
                tried.append("%s (exports no morsim_* function)" % p)
                continue
            return _library
        hint = "" if explicit else "; set MORSIM_LIBRARY to the path of libmorsim.so.0"
        raise errors.LibraryNotFoundError(
            "cannot load libmorsim: tried %s%s" % (", ".join(tried), hint))


def available():
    """True if the library can be loaded (without raising)."""
    try:
        load()
        return True
    except errors.LibraryNotFoundError:
        return False


def _reset_for_tests():
    global _library
    with _lock:
        _library = None
