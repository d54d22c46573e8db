"""pymorse 1.4 (from PyPI) drives one scene with every ground type of
MORSE's catalogue in it (examples/scene_ground_catalogue.py, served by
``morsim run``): catalogue_scenario.py says what it checks."""

import os
import subprocess
import sys

from morsim_testlib import BINDINGS, EXAMPLES, HERE, pymorse_python

SCENE = os.path.join(EXAMPLES, "scene_ground_catalogue.py")


def test_every_ground_type_with_pymorse(morsim_run, ports, tmp_path, libmorsim):
    env = dict(os.environ, PYTHONPATH=BINDINGS)
    types = tmp_path / "types.json"
    r = subprocess.run([sys.executable, "-m", "morsim", "components", "--json"], env=env,
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    types.write_text(r.stdout)
    pm = pymorse_python()
    p = morsim_run(SCENE, ["--port", str(ports), "--fast"],
                   env={"MORSIM_STREAM_PORT_BASE": str(ports + 100)})
    p.started(timeout=60)
    env.pop("PYENV_VERSION", None)
    r = subprocess.run([pm, os.path.join(HERE, "catalogue_scenario.py"), "--port", str(ports),
                        "--types", str(types)], env=env, capture_output=True, text=True,
                       timeout=240)
    assert r.returncode == 0 and "CATALOGUE OK" in r.stdout, r.stdout[-4000:] + r.stderr[-4000:]
    assert p.wait(30) == 0, p.output()
