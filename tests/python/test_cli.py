"""`morsim` command-line behaviour that needs no library."""

import os
import re
import subprocess
import sys

from morsim_testlib import BINDINGS, EXAMPLES
from morsim import cli


def run(args, env_extra, timeout=60):
    env = dict(os.environ, PYTHONPATH=BINDINGS)
    env.update(env_extra)
    return subprocess.run([sys.executable, "-m", "morsim"] + args, env=env,
                          capture_output=True, text=True, timeout=timeout)


def test_missing_library_is_a_fatal_error_line(tmp_path):
    r = run(["run", os.path.join(EXAMPLES, "scene_atrv.py"), "--port", "0"],
            {"MORSIM_LIBRARY": str(tmp_path / "missing.so")})
    lines = r.stdout.splitlines()
    assert r.returncode == 1
    assert lines[0].startswith("PID: ")
    assert lines[1].startswith("[ERROR][MORSE] ") and "missing.so" in lines[1]
    assert "SCENE INITIALIZED" not in r.stdout


def test_option_parsing_and_script_arguments():
    p = cli.make_parser()
    a = p.parse_args(["run", "s.py", "--fast", "--time-scale", "2", "--port", "0",
                      "--bind", "127.0.0.1", "--log-level", "debug", "--seed", "5"])
    assert (a.fast, a.time_scale, a.port, a.bind, a.log_level, a.seed) == (
        True, 2.0, 0, "127.0.0.1", "debug", 5)
    for bad in (["run", "s.py", "--port", "70000"], ["run", "s.py", "--time-scale", "0"],
                ["run", "s.py", "--log-level", "loud"]):
        try:
            p.parse_args(bad)
        except SystemExit as e:
            assert e.code == 2
        else:
            raise AssertionError(bad)


def test_script_receives_arguments_after_double_dash(tmp_path):
    script = tmp_path / "args.py"
    script.write_text(
        "import sys\n"
        "from morsim.builder import *\n"
        "use_type_registry({'ATRV': 'robot'})\n"
        "robot = ATRV(sys.argv[1])\n"
        "env = Environment('empty')\n")
    out = tmp_path / "s.json"
    r = run(["export", str(script), "-o", str(out), "--", "fromargv"], {})
    assert r.returncode == 0, r.stderr
    assert '"name": "fromargv"' in out.read_text()


def test_export_of_a_broken_script_fails(tmp_path):
    script = tmp_path / "bad.py"
    script.write_text("raise RuntimeError('nope')\n")
    r = run(["export", str(script)], {})
    assert r.returncode == 1 and "[ERROR][MORSE]" in r.stderr and "nope" in r.stderr


def test_pip_install_gives_the_morsim_command(tmp_path):
    """`pip install ./bindings/python` (from a copy, so the source tree stays
    clean) installs the package and the `morsim` entry point."""
    import shutil

    import pytest

    src = tmp_path / "src"
    shutil.copytree(BINDINGS, src, ignore=shutil.ignore_patterns("__pycache__", "build",
                                                                 "*.egg-info"))
    venv = tmp_path / "venv"
    r = subprocess.run([sys.executable, "-m", "venv", str(venv)], capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stderr
    py = str(venv / "bin" / "python")
    # offline build only if the venv can build a wheel by itself
    # (setuptools >= 70.1 has bdist_wheel; older ones need the wheel package)
    probe = ("import setuptools, sys\n"
             "v = tuple(int(x) for x in setuptools.__version__.split('.')[:2])\n"
             "if v < (70, 1): import wheel\n")
    has_setuptools = subprocess.run([py, "-c", probe], capture_output=True).returncode == 0
    cmd = [py, "-m", "pip", "install", "-q", "--disable-pip-version-check", "--no-deps"]
    if has_setuptools:
        cmd.append("--no-build-isolation")  # offline: use the venv's setuptools
    else:
        cmd += ["--retries", "1", "--timeout", "20"]
    r = subprocess.run(cmd + [str(src)], capture_output=True, text=True, timeout=600)
    if r.returncode != 0 and not has_setuptools:
        pytest.skip("cannot fetch setuptools to build the package: %s" % r.stderr[-300:])
    assert r.returncode == 0, r.stderr
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    r = subprocess.run([str(venv / "bin" / "morsim"), "--version"], capture_output=True,
                       text=True, timeout=60, env=env)
    assert r.returncode == 0 and r.stdout.startswith("morsim "), r.stdout + r.stderr
    r = subprocess.run([py, "-c", "import morsim.builder, morsim.client, morsim.world, sys; "
                        "print(morsim.__file__)"], capture_output=True, text=True, timeout=60,
                       env=env, cwd=str(tmp_path))
    assert r.returncode == 0 and str(venv) in r.stdout, r.stdout + r.stderr


def test_fast_and_unthrottled_are_two_exclusive_choices():
    p = cli.make_parser()
    a = p.parse_args(["run", "s.py", "--unthrottled"])
    assert (a.fast, a.unthrottled) == (False, True)
    a = p.parse_args(["run", "s.py", "--fast"])
    assert (a.fast, a.unthrottled) == (True, False)
    try:
        p.parse_args(["run", "s.py", "--fast", "--unthrottled"])
    except SystemExit as e:
        assert e.code == 2
    else:
        raise AssertionError("--fast with --unthrottled accepted")
    r = run(["run", "--help"], {})
    assert r.returncode == 0
    help_text = " ".join(r.stdout.split())
    assert "not a MORSE mode: as fast as the CPU allows, for batch runs and benchmarks" in help_text
    assert "paced to wall time" in help_text


def _section(text, start, end):
    i = text.index(start)
    return text[i:text.index(end, i)]


def test_docs_list_the_exit_statuses_the_code_uses():
    """doc/python.md and the man page give the same statuses as cli.EXIT_*."""
    import signal

    from morsim_testlib import REPO

    statuses = {cli.EXIT_OK, cli.EXIT_FATAL, cli.EXIT_SECOND_SIGNAL,
                cli.EXIT_SIGNAL_BASE + signal.SIGINT, cli.EXIT_SIGNAL_BASE + signal.SIGTERM}
    assert statuses == {0, 1, 130, 143}
    guide = open(os.path.join(REPO, "doc", "python.md"), encoding="utf-8").read()
    table = _section(guide, "| status | when | stdout |", "\n\n")
    man = open(os.path.join(REPO, "doc", "morsim.1"), encoding="utf-8").read()
    exit_status = _section(man, ".SH EXIT STATUS", ".SH EXAMPLES")
    for s in statuses:
        assert re.search(r"\b%d\b" % s, table), s
        assert re.search(r"\b%d\b" % s, exit_status), s
    assert "128 + N" in table and "128 + N" in exit_status
    for doc in (guide, man):
        assert "unthrottled" in doc
