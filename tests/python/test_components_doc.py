"""The catalogue the library gives of itself, as Python uses it:
``morsim components``, doc/components.md (generated, checked here to be
current: this is the CI check), and the builder classes, docstrings, kinds,
robot bases and property checks derived from ``morsim_types_json()``."""

import json
import os
import subprocess
import sys

import pytest

from morsim_testlib import BINDINGS, REPO
from morsim import _lib, catalogue

DOC = os.path.join(REPO, "doc", "components.md")
REGENERATE = ("PYTHONPATH=bindings/python MORSIM_LIBRARY=<build>/lib/libmorsim.so.0 "
              "python3 -m morsim components --markdown > doc/components.md")


def morsim_cli(libmorsim, *args):
    env = dict(os.environ, MORSIM_LIBRARY=libmorsim,
               PYTHONPATH=os.pathsep.join([BINDINGS, os.environ.get("PYTHONPATH", "")]))
    return subprocess.run([sys.executable, "-m", "morsim"] + list(args), env=env,
                          capture_output=True, text=True, timeout=60)


@pytest.fixture
def lib(libmorsim):
    return _lib.load()


@pytest.fixture
def library_catalogue(lib, monkeypatch):
    """The real library's descriptions (not a cache from another library)."""
    monkeypatch.setattr(catalogue, "_described", None)
    return lib.types_catalogue()


# ------------------------------------------------------ morsim components

def test_checked_in_doc_is_current(libmorsim):
    r = morsim_cli(libmorsim, "components", "--markdown")
    assert r.returncode == 0, r.stderr
    with open(DOC, encoding="utf-8") as f:
        checked_in = f.read()
    assert r.stdout == checked_in, (
        "doc/components.md is not what the library describes; regenerate it: " + REGENERATE)


def test_components_json_is_the_library_catalogue(libmorsim, lib):
    r = morsim_cli(libmorsim, "components", "--json")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout) == json.loads(lib.morsim_types_json().decode())


def test_components_summary_names_every_type(libmorsim, lib):
    r = morsim_cli(libmorsim, "components")
    assert r.returncode == 0, r.stderr
    rows = [line.split()[:2] for line in r.stdout.splitlines()]
    assert rows == [[kind, name] for name, kind in lib.registered_types()]
    motion = next(line for line in r.stdout.splitlines() if " MotionVW " in line)
    assert "properties: ControlType" in motion and "set_speed" in motion


def test_markdown_documents_a_type_from_its_description():
    desc = {"name": "Gadget", "kind": "sensor", "frequency": 10.0, "levels": ["raw", "cooked"],
            "default_level": "raw",
            "fields": [{"name": "reading", "type": "float", "default": 0.5, "doc": "a | b",
                        "unit": "m/s", "level": "cooked"}],
            "properties": [{"name": "Gain", "type": "int", "default": 3, "doc": "gain",
                            "attribute": "_gain", "range": [1, 5]}],
            "services": [{"name": "poke", "async": True, "policy": "interruptible",
                          "params": [{"name": "n", "type": "int", "required": False,
                                      "default": 2}]}],
            "modifiers": ["Blur"]}
    blur = {"name": "Blur", "morse_class": "morse.modifiers.blur.Blur", "doc": "blurs.",
            "types": ["Gadget"],
            "params": [{"name": "sigma", "type": "float", "default": 1.0, "doc": "width",
                        "attribute": "_sigma", "range": [0, 3]}]}
    text = catalogue.markdown({"version": "9.9.9", "types": [desc], "modifiers": [blur]})
    assert "### Gadget" in text
    assert "| reading | float | m/s | 0.5 | cooked | a \\| b |" in text
    assert "| Gain | int |  | 3 | 1 to 5 | _gain | gain |" in text
    assert "* `poke(n: int = 2) [async, interruptible]`" in text
    assert "levels `raw`, `cooked` (default `raw`)" in text
    assert "Modifiers: `Blur`." in text
    assert "### Blur (Gadget)" in text and "MORSE's `morse.modifiers.blur.Blur`" in text
    assert "| sigma | float |  | 1.0 | 0 to 3 | _sigma | width |" in text
    assert "9.9.9" in text


# ------------------------------------------------- builder classes derived

def test_every_library_type_has_a_builder_class_of_its_kind(library_catalogue):
    from morsim.builder._core import build_catalogue

    classes = build_catalogue()
    for t in library_catalogue["types"]:
        assert classes[t["name"]]._kind == t["kind"], t["name"]
        assert catalogue.kind_of(t["name"]) == t["kind"]


def test_docstrings_come_from_the_library(library_catalogue):
    from morsim.builder._core import build_catalogue

    classes = build_catalogue()
    doc = classes["Waypoint"].__doc__
    assert "goto(x: float, y: float, z: float, tolerance: float = 0.5, speed: float = 1.0) " \
           "[async, interruptible]" in doc
    assert "ObstacleAvoidance (bool, default True)" in doc
    assert "tolerance (float, default 0.5)" in doc
    assert "20 kg" in classes["ATRV"].__doc__
    assert "Not implemented by morsim yet" in classes["VideoCamera"].__doc__
    pose = next(t for t in library_catalogue["types"] if t["name"] == "Pose")
    for name in pose["modifiers"]:
        assert name in classes["Pose"].__doc__.split("Modifiers (alter): ")[1]


def _with_descriptions(monkeypatch, library_catalogue, change):
    described = {t["name"]: json.loads(json.dumps(t)) for t in library_catalogue["types"]}
    change(described)
    monkeypatch.setattr(catalogue, "_described", described)


def test_a_new_library_type_needs_no_python(monkeypatch, library_catalogue):
    from morsim.builder import _core

    def add(d):
        d["Thermistor"] = {"name": "Thermistor", "kind": "sensor", "frequency": 5.0, "levels": [],
                           "default_level": None, "services": [], "properties": [],
                           "fields": [{"name": "timestamp", "type": "float", "default": 0.0,
                                       "doc": "number of seconds in simulated time",
                                       "level": None},
                                      {"name": "celsius", "type": "float", "default": 20.0,
                                       "doc": "temperature", "level": None}]}

    _with_descriptions(monkeypatch, library_catalogue, add)
    cls = _core.build_catalogue()["Thermistor"]
    assert issubclass(cls, _core.SensorCreator)
    assert "celsius (float, default 20.0): temperature" in cls.__doc__
    assert cls._morsim_type == "Thermistor"


def test_robot_base_follows_the_library(monkeypatch, library_catalogue):
    from morsim.builder import _core

    assert issubclass(_core.build_catalogue()["ATRV"], _core.GroundRobot)

    def not_ground(d):
        d["ATRV"]["robot"]["ground_robot"] = False

    _with_descriptions(monkeypatch, library_catalogue, not_ground)
    atrv = _core.build_catalogue()["ATRV"]
    assert issubclass(atrv, _core.Robot) and not issubclass(atrv, _core.GroundRobot)


@pytest.fixture
def builder(library_catalogue):
    import morsim.builder as B

    B.reset_scene()
    yield B
    B.reset_scene()


def test_property_checks_come_from_the_library(builder):
    motion = builder.MotionVW()
    motion.properties(ControlType="Position", Obstacle=True)  # unknown names: the library's call
    with pytest.raises(TypeError, match=r"MotionVW property ControlType must be a string, not 3"):
        motion.properties(ControlType=3)
    with pytest.raises(ValueError, match=r"at most 15 bytes"):
        motion.properties(ControlType="P" * 16)
    wp = builder.Waypoint()
    wp.properties(Speed=2, FreeZ=True)
    with pytest.raises(TypeError, match=r"Waypoint property Speed must be a float"):
        wp.properties(Speed="fast")
    assert wp.property_value("Speed") == 2


def test_robot_body_ranges_come_from_the_library(builder, library_catalogue):
    atrv = next(t for t in library_catalogue["types"] if t["name"] == "ATRV")["robot"]
    robot = builder.ATRV()
    robot.set_mass(atrv["mass_range"][1])
    robot.set_friction(atrv["friction_range"][0])
    with pytest.raises(ValueError, match=r"ATRV mass must be from 0\.001 to 1000000, not 0\.0"):
        robot.set_mass(0)
    with pytest.raises(ValueError, match=r"ATRV friction must be from 0 to 1000, not -0\.5"):
        robot.set_friction(-0.5)
    assert robot.property_value("mass") == atrv["mass_range"][1]


def test_property_ranges_come_from_the_library(monkeypatch, library_catalogue, builder):
    def ranged(d):
        speed = next(p for p in d["Waypoint"]["properties"] if p["name"] == "Speed")
        speed["range"] = [0.0, 5.0]

    _with_descriptions(monkeypatch, library_catalogue, ranged)
    wp = builder.Waypoint()
    wp.properties(Speed=5)
    with pytest.raises(ValueError, match=r"Waypoint property Speed must be from 0 to 5, not 5.5"):
        wp.properties(Speed=5.5)
