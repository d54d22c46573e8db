"""The JavaScript libraries Foxglove and Lichtblick are built on, for tests
that check morsim against them: @mcap/core and @mcap/support (how both apps
read MCAP) and @foxglove/ws-protocol (the client of Lichtblick's Foxglove
WebSocket player), with `ws` as its WebSocket. Installed from the npm
registry once into /tmp/morsim-test-foxglove-js; the scripts that use them
are in tests/tools/. Tests skip when Node.js or the packages are missing (a
package build has no network)."""

import fcntl
import json
import os
import shutil
import subprocess

import pytest

TOOLS = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "tools")
PACKAGES = ["@mcap/core@2.2.2", "@mcap/support@1.1.0", "@foxglove/ws-protocol@0.8.0",
            "ws@8.23.4"]
PREFIX = "/tmp/morsim-test-foxglove-js"


def node_modules():
    """The node_modules directory holding PACKAGES (installing them once)."""
    node, npm = shutil.which("node"), shutil.which("npm")
    if not node or not npm:
        pytest.skip("Node.js and npm are not installed")
    modules = os.path.join(PREFIX, "node_modules")
    with open(PREFIX + ".lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not all(os.path.isdir(os.path.join(modules, p.rsplit("@", 1)[0])) for p in PACKAGES):
            os.makedirs(PREFIX, exist_ok=True)
            r = subprocess.run([npm, "install", "--silent", "--no-audit", "--no-fund",
                                "--fetch-retries", "1", "--fetch-timeout", "20000",
                                "--prefix", PREFIX, *PACKAGES],
                               capture_output=True, text=True, timeout=600)
            if r.returncode != 0:
                pytest.skip("cannot install %s from the npm registry: %s"
                            % (" ".join(PACKAGES), (r.stderr or r.stdout)[-500:]))
    return modules


def run(script, *args, timeout=120):
    """Runs tests/tools/<script> with node; returns its one JSON line."""
    r = subprocess.run(["node", os.path.join(TOOLS, script), *map(str, args)],
                       capture_output=True, text=True, timeout=timeout,
                       env=dict(os.environ, NODE_PATH=node_modules()))
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)
