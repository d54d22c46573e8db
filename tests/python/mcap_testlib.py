"""The `mcap` package (PyPI) for the recording tests: imported as installed,
or installed once with pip into /tmp/morsim-test-mcap-<python version> and
put on sys.path (and on the PYTHONPATH of the `morsim replay` processes the
tests start). The tests are skipped only if it can be neither imported nor
installed (no network)."""

import fcntl
import os
import subprocess
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
REQ = os.path.join(HERE, "requirements-record.txt")
TARGET = "/tmp/morsim-test-mcap-%d.%d" % sys.version_info[:2]


def _importable():
    try:
        import mcap.reader  # noqa: F401
        return True
    except ImportError:
        return False


def ensure_mcap():
    """Makes `import mcap` work; returns the directory to add to
    PYTHONPATH for child processes ("" when it was installed already)."""
    if _importable():
        return ""
    with open(TARGET + ".lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if TARGET not in sys.path:
            sys.path.insert(0, TARGET)
        if _importable():
            return TARGET
        r = subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--disable-pip-version-check",
                            "--retries", "1", "--timeout", "20", "--target", TARGET, "-r", REQ],
                           capture_output=True, text=True, timeout=600)
        if r.returncode != 0 or not _importable():
            # called at import by the test modules: skip the module (a package
            # build has no network)
            pytest.skip("the `mcap` package is not installed and cannot be installed from PyPI: %s"
                        % r.stderr[-500:], allow_module_level=True)
    return TARGET
