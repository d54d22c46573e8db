"""Exceptions raised by the morsim bindings.

Every negative return code of the C library becomes one of these, in one
place (:func:`morsim._lib._check`), carrying the world's detailed message
(``morsim_world_errmsg``) when the failing call had a world.
"""

__all__ = [
    "MorsimError",
    "InvalidArgumentError",
    "OutOfMemoryError",
    "NotFoundError",
    "NameInUseError",
    "UnknownTypeError",
    "InvalidNameError",
    "StateError",
    "PortError",
    "ParseError",
    "RangeError",
    "NoPropertyError",
    "LimitError",
    "BufferTooSmallError",
    "LibraryNotFoundError",
    "NotSupportedError",
    "MorseBuilderError",
    "MorseBuilderUnexportableError",
    "error_class",
]


class MorsimError(Exception):
    """A call into libmorsim failed.

    Attributes: ``code`` (the negative return value), ``name`` (its symbolic
    name, e.g. ``"MORSIM_EPORT"`` or ``"EADDRINUSE"``), ``function`` (the C
    function), ``detail`` (the world's error message, may be empty).
    """

    def __init__(self, code, name="", strerror="", function="", detail=""):
        self.code = code
        self.name = name
        self.strerror = strerror
        self.function = function
        self.detail = detail
        text = detail or strerror or name or ("error %d" % code)
        if function:
            text = "%s: %s" % (function, text)
        if name and name not in text:
            text = "%s [%s]" % (text, name)
        super().__init__(text)


class InvalidArgumentError(MorsimError, ValueError):
    """MORSIM_EINVAL"""


class OutOfMemoryError(MorsimError, MemoryError):
    """MORSIM_ENOMEM"""


class NotFoundError(MorsimError, LookupError):
    """MORSIM_ENOENT: no such robot, component or object"""


class NameInUseError(MorsimError, ValueError):
    """MORSIM_EEXIST"""


class UnknownTypeError(MorsimError, ValueError):
    """MORSIM_ETYPE: the component type is not registered"""


class InvalidNameError(MorsimError, ValueError):
    """MORSIM_ENAME"""


class StateError(MorsimError):
    """MORSIM_ESTATE: not allowed in the world's current state"""


class PortError(MorsimError):
    """MORSIM_EPORT: no free port in the allowed range"""


class ParseError(MorsimError, ValueError):
    """MORSIM_EPARSE: malformed input (e.g. a scene document)"""


class RangeError(MorsimError, ValueError):
    """MORSIM_ERANGE"""


class NoPropertyError(MorsimError, LookupError):
    """MORSIM_ENOPROP"""


class LimitError(MorsimError):
    """MORSIM_ELIMIT"""


class BufferTooSmallError(MorsimError):
    """MORSIM_ESHORT (handled inside the bindings; rarely seen by users)"""


# Keyed by the symbolic name so that this module needs no numeric constants:
# the codes themselves come from the library (morsim_err_name).
_BY_NAME = {
    "MORSIM_EINVAL": InvalidArgumentError,
    "MORSIM_ENOMEM": OutOfMemoryError,
    "MORSIM_ENOENT": NotFoundError,
    "MORSIM_EEXIST": NameInUseError,
    "MORSIM_ETYPE": UnknownTypeError,
    "MORSIM_ENAME": InvalidNameError,
    "MORSIM_ESTATE": StateError,
    "MORSIM_EPORT": PortError,
    "MORSIM_EPARSE": ParseError,
    "MORSIM_ERANGE": RangeError,
    "MORSIM_ENOPROP": NoPropertyError,
    "MORSIM_ELIMIT": LimitError,
    "MORSIM_ESHORT": BufferTooSmallError,
}


def error_class(name):
    """The exception class for a symbolic error name (MorsimError if none)."""
    return _BY_NAME.get(name, MorsimError)


class LibraryNotFoundError(OSError):
    """libmorsim.so.0 could not be loaded (see morsim._lib for the search order)."""


class NotSupportedError(NotImplementedError):
    """A MORSE builder feature or component class that morsim does not
    implement yet. The message names the class or method."""


class MorseBuilderError(Exception):
    """An error in a builder script (bad name, bad option...)."""


class MorseBuilderUnexportableError(MorseBuilderError):
    """add_stream() on a component that cannot be exported (Keyboard, Drag,
    Joystick), as in MORSE."""
