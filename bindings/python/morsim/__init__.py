"""morsim: Python bindings for libmorsim, a headless re-implementation of the
MORSE robotics simulator's socket middleware.

* :mod:`morsim.builder`: MORSE's scene-building API (``from morsim.builder import *``);
* :mod:`morsim.client`: a pymorse-compatible client (threads and plain sockets);
* :mod:`morsim.world`: the ctypes objects over the C library;
* ``morsim run scene.py`` / ``python3 -m morsim run scene.py``: serve a scene.
"""

__version__ = "0.1.0"
