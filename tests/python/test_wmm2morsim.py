"""tools/wmm2morsim.py: NOAA's WMM.COF to the coefficients the library embeds
(lib/cxx/wmm2015.inc) and to GeographicLib's own format.

* The shipped include is what the tool makes of MORSE's WMM.COF, byte for
  byte (MORSE's repository: MORSE_REPO, or the mirror this project was built
  from).
* GeographicLib's MagneticModel (its MagneticField program, Debian's
  geographiclib-tools) over the converted .wmm/.wmm.cof gives NOAA's WMM2015
  test values, and the library's Magnetometer gives what it gives.
* The converter's column-major order and its reader, on a small file.
"""
import importlib.util
import os
import pathlib
import shutil
import subprocess
import sys

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
TOOL = REPO / "tools" / "wmm2morsim.py"
INC = REPO / "lib" / "cxx" / "wmm2015.inc"


def tool():
    spec = importlib.util.spec_from_file_location("wmm2morsim", TOOL)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def morse_repo():
    for p in [os.environ.get("MORSE_REPO"), "/work/.mirror/morse-simulator+morse/repo"]:
        if p and pathlib.Path(p).exists():
            return p
    return None


def morse_cof(tmp_path):
    repo = morse_repo()
    if repo is None:
        pytest.skip("needs MORSE's repository (MORSE_REPO)")
    git = ["git", "-C", repo]
    if not pathlib.Path(repo, ".git").exists() and not pathlib.Path(repo, "HEAD").exists():
        pytest.skip("MORSE_REPO is not a git repository")
    text = subprocess.run(git + ["show", "HEAD:src/morse/sensors/WMM.COF"], check=True,
                          capture_output=True, timeout=60).stdout
    path = tmp_path / "WMM.COF"
    path.write_bytes(text)
    return path


SMALL_COF = """    2015.0            WMM-2015        12/15/2014
  1  0  -29438.5       0.0       10.7        0.0
  1  1   -1501.1    4796.2       17.9      -26.8
  2  0   -2445.3       0.0       -8.6        0.0
  2  1    3012.5   -2845.6       -3.3      -27.1
  2  2    1676.6    -642.0        2.4      -13.3
999999999999999999999999999999999999999999999999
999999999999999999999999999999999999999999999999
"""


def test_reader_and_order(tmp_path):
    t = tool()
    path = tmp_path / "small.cof"
    path.write_text(SMALL_COF)
    epoch, model, date, nmax, coef = t.read_cof(str(path))
    assert (epoch, model, date, nmax) == (2015.0, "WMM-2015", "12/15/2014", 2)
    c, s = t.arrays(nmax, coef, 0)
    # m = 0: n = 0, 1, 2; m = 1: n = 1, 2; m = 2: n = 2 (GeographicLib's order)
    assert c == [0.0, -29438.5, -2445.3, -1501.1, 3012.5, 1676.6]
    assert s == [4796.2, -2845.6, -642.0]
    c1, s1 = t.arrays(nmax, coef, 1)
    assert c1 == [0.0, 10.7, -8.6, 17.9, -3.3, 2.4] and s1 == [-26.8, -27.1, -13.3]
    # a hole in the table is refused
    path.write_text(SMALL_COF.replace("  2  1    3012.5   -2845.6       -3.3      -27.1\n", ""))
    with pytest.raises(ValueError):
        t.read_cof(str(path))


def test_regenerates_the_shipped_include(tmp_path):
    cof = morse_cof(tmp_path)
    out = tmp_path / "wmm2015.inc"
    proc = subprocess.run([sys.executable, str(TOOL), str(cof), str(out)], capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert out.read_bytes() == INC.read_bytes()


@pytest.mark.skipif(shutil.which("MagneticField") is None,
                    reason="needs GeographicLib's MagneticField (geographiclib-tools)")
def test_geographiclib_magnetic_model_over_the_converted_files(tmp_path, libmorsim):
    cof = morse_cof(tmp_path)
    folder = tmp_path / "magnetic"
    subprocess.run([sys.executable, str(TOOL), str(cof), str(tmp_path / "x.inc"),
                    "--geographiclib", str(folder)], check=True, capture_output=True, timeout=60)
    assert (folder / "wmm2015.wmm").exists() and (folder / "wmm2015.wmm.cof").exists()

    def magnetic_field(t, lat, lon, h):
        out = subprocess.run(["MagneticField", "-n", "wmm2015", "-d", str(folder), "-t", str(t),
                              "-p", "2"], input="%r %r %r\n" % (lat, lon, h),
                             capture_output=True, text=True, check=True, timeout=30).stdout
        v = [float(x) for x in out.split()]
        return v[3], v[4], v[5]  # north, east, down

    # NOAA's WMM2015 test values (2015.0 and 2017.5, 0 and 100 km)
    for t, h, lat, lon, want in [(2015.0, 0, 80, 0, (6627.1, -445.9, 54432.3)),
                                 (2015.0, 100e3, -80, 240, (5613.1, 14791.5, -50378.6)),
                                 (2017.5, 0, 0, 120, (39571.4, 222.5, -11030.1))]:
        got = magnetic_field(t, lat, lon, h)
        assert got == pytest.approx(want, abs=0.051), (t, h, lat, lon, got)

    # and the library's Magnetometer, with the scene's origin at the point
    from morsim.world import World
    for t, lat, lon, h in [(2016.25, 45.0, 5.0, 0.0), (2019.0, -33.9, 151.2, 2000.0)]:
        w = World()
        try:
            w.set_service_port(0)
            w.load_scene({"morsim_scene": 1,
                          "environment": {"properties": {"longitude": lon, "latitude": lat,
                                                         "altitude": h}},
                          "robots": [{"name": "r", "type": "FakeRobot",
                                      "pose": [0, 0, 0, 0, 0, 0],
                                      "components": [{"name": "r.mag", "type": "Magnetometer",
                                                      "properties": {"date": t}}]}]})
            w.start()
            w.step(1)
            m = w.get_data("r.mag")
        finally:
            w.close()
        # the scene's origin is single precision, as MORSE's (components/geo.h)
        import struct
        f32 = lambda v: struct.unpack("f", struct.pack("f", v))[0]
        want = magnetic_field(t, f32(lat), f32(lon), f32(h))
        assert (m["x"], m["y"], m["z"]) == pytest.approx(want, abs=0.01), (m, want)
