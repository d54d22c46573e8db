"""pytest fixtures for the Python tests (helpers live in morsim_testlib.py,
which documents how the built library, the server and pymorse are found)."""

import os
import sys

import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from morsim_testlib import (MorsimRun, _library_loads, free_port_block,  # noqa: E402
                            library_path)


@pytest.fixture(scope="session")
def libmorsim():
    """The path of a loadable libmorsim (sets MORSIM_LIBRARY for the bindings)."""
    p = library_path()
    if not p:
        pytest.skip("libmorsim.so.0 not found: set MORSIM_LIBRARY (ctest does) or build "
                    "into <repo>/build-*/")
    if not _library_loads(p):
        pytest.skip("%s does not load or lacks morsim_world_* entry points" % p)
    os.environ["MORSIM_LIBRARY"] = os.path.abspath(p)
    from morsim import _lib

    _lib._reset_for_tests()
    return os.path.abspath(p)


@pytest.fixture
def ports():
    """A block of 20 free ports: base = service port, base+1.. for streams
    and the sync port (base+10 in the example scene)."""
    return free_port_block(20)


@pytest.fixture
def morsim_run(libmorsim):
    """Factory: start ``morsim run`` processes; all are stopped at the end of
    the test."""
    procs = []

    def start(scene, args=(), env=None, python=None):
        e = {"MORSIM_LIBRARY": libmorsim}
        e.update(env or {})
        p = MorsimRun(scene, args, e, python)
        procs.append(p)
        return p

    yield start
    for p in procs:
        p.kill()


@pytest.fixture
def fresh_scene():
    """An empty builder scene before and after the test (the builder's
    module-level scene is reset). The test_builder_* files use it for every
    test (pytestmark)."""
    import morsim.builder as B

    B.reset_scene()
    yield
    B.reset_scene()


@pytest.fixture
def world(libmorsim):
    """A morsim.world.World with its service port on 0 (none bound), closed
    at the end. A module that wants relative time overrides it:
    ``def world(world): world.set_relative_time(True); return world``."""
    from morsim.world import World

    w = World()
    w.set_service_port(0)
    yield w
    w.close()
