"""morsim's number formatter and JSON writer against CPython itself.

MORSE wrote every answer and stream line with json.dumps(), so the C code
(lib/cxx/numfmt.cc, lib/proto/jsonw.c) must produce exactly Python's text.
This test feeds a large set of doubles and random JSON documents through
tests/tools/numfmt_filter.c (built as ${MORSIM_BUILD_DIR}/tests/numfmt_filter)
and compares every answer with repr() / json.dumps() of the same value.

The seed is fixed so that a failure reproduces; set MORSIM_TEST_SEED to try
others.
"""

import codecs
import json
import math
import os
import random
import struct
import subprocess

import pytest

SEED = int(os.environ.get("MORSIM_TEST_SEED", "20240611"))
MIN_DOUBLES = 200_000


@pytest.fixture(scope="module")
def filter_path():
    build = os.environ.get("MORSIM_BUILD_DIR")
    if not build:
        pytest.skip("MORSIM_BUILD_DIR is not set (ctest sets it; by hand: "
                    "MORSIM_BUILD_DIR=<build dir> python3 -m pytest ...)")
    path = os.path.join(build, "tests", "numfmt_filter")
    if not os.access(path, os.X_OK):
        pytest.fail(f"{path} is missing: build it with `ninja -C {build} numfmt_filter`")
    return path


def run_filter(path, lines):
    """Sends every request at once; returns one answer per request."""
    data = "".join(line + "\n" for line in lines)
    proc = subprocess.run([path], input=data.encode("ascii"), capture_output=True,
                          timeout=300, check=False)
    assert proc.returncode == 0, f"numfmt_filter exited {proc.returncode}: {proc.stderr!r}"
    out = proc.stdout.decode("ascii").split("\n")
    assert out[-1] == "", "the filter's output does not end in a newline"
    out = out[:-1]
    assert len(out) == len(lines), f"{len(lines)} requests, {len(out)} answers"
    return out


def bits_of(x):
    return struct.unpack("<Q", struct.pack("<d", x))[0]


def from_bits(u):
    return struct.unpack("<d", struct.pack("<Q", u))[0]


def hexbits(x):
    return "%016x" % bits_of(x)


# ----------------------------------------------------------------- doubles

def sample_doubles(rng):
    vals = []

    # Random bit patterns: every exponent, NaN payloads, infinities.
    vals += [from_bits(rng.getrandbits(64)) for _ in range(80_000)]

    # "Human" decimals such as a config file or a rounded sensor gives.
    for _ in range(50_000):
        mag = 10.0 ** rng.randint(-3, 9)
        vals.append(round(rng.uniform(-mag, mag), rng.randint(0, 8)))
    for _ in range(10_000):
        vals.append(float(f"{rng.randint(1, 99999)}e{rng.randint(-330, 310)}"))
    # Uniform [0, 1) and trajectories: the values a simulation produces.
    vals += [rng.random() for _ in range(10_000)]
    vals += [i / 60.0 for i in range(5_000)]
    vals += [math.sin(i * 0.01) * 10.0 for i in range(5_000)]
    # float32 artefacts, as mathutils produces (reference §2.4).
    vals += [struct.unpack("<f", struct.pack("<f", rng.uniform(-100, 100)))[0]
             for _ in range(10_000)]

    # Powers of ten and their neighbours, in both directions, several ulps.
    for e in range(-324, 309):
        p = float(f"1e{e}")
        for base in (p, 2.0 * p, 5.0 * p, 9.999999999999999 * p):
            if not math.isfinite(base) or base == 0.0:
                continue
            x = y = base
            vals.append(base)
            for _ in range(3):
                x = math.nextafter(x, math.inf)
                y = math.nextafter(y, 0.0)
                vals += [x, y]

    # Integers near 2**53 (the end of exact integers) and the fixed/exponent
    # switch at 1e16 and 1e17.
    for centre in (2**53, 2**54, 10**15, 10**16, 10**17, 2**63, 2**64):
        for k in range(-1500, 1501):
            vals.append(float(centre + k))
    for centre in (1e16, 1e17, 1e-4, 1e-5, 1e15):
        x = y = centre
        for _ in range(200):
            x = math.nextafter(x, math.inf)
            y = math.nextafter(y, 0.0)
            vals += [x, y]

    # Subnormals: random mantissas, the smallest, the largest, and around
    # the normal boundary.
    vals += [from_bits(rng.getrandbits(52)) for _ in range(10_000)]
    vals += [from_bits(k) for k in range(1, 2_000)]
    vals += [from_bits((1 << 52) - k) for k in range(1, 2_000)]
    vals += [from_bits((1 << 52) + k) for k in range(0, 500)]

    # Specials and extremes.
    vals += [0.0, -0.0, math.inf, -math.inf, math.nan, 5e-324, 1.7976931348623157e308,
             2.2250738585072014e-308, 0.1, 1e-07, 123456789.0, 1e16]

    # Both signs of everything.
    vals += [-v for v in vals[: len(vals) // 2]]
    return vals


def test_doubles_match_repr_and_round_trip(filter_path):
    rng = random.Random(SEED)
    vals = sample_doubles(rng)
    assert len(vals) >= MIN_DOUBLES
    out = run_filter(filter_path, [hexbits(v) for v in vals])

    bad = []
    for v, text in zip(vals, out):
        want = json.dumps(v)  # repr(v), with Infinity/-Infinity/NaN
        if text != want:
            bad.append(f"{hexbits(v)}: got {text!r}, json.dumps gives {want!r}")
            continue
        if math.isfinite(v):
            if text != repr(v):
                bad.append(f"{hexbits(v)}: got {text!r}, repr gives {repr(v)!r}")
            elif bits_of(float(text)) != bits_of(v):
                bad.append(f"{hexbits(v)}: {text!r} does not round-trip")
    assert not bad, f"{len(bad)} of {len(vals)} differ (seed {SEED}):\n" + "\n".join(bad[:20])


def test_doubles_cover_both_notations(filter_path):
    # The sample must exercise every branch of the layout.
    rng = random.Random(SEED)
    vals = sample_doubles(rng)
    out = run_filter(filter_path, [hexbits(v) for v in vals])
    kinds = {"exp-": 0, "exp+": 0, "fixed<1": 0, "fixed-int": 0, "fixed": 0, "nonfinite": 0}
    for text in out:
        if "e-" in text:
            kinds["exp-"] += 1
        elif "e+" in text:
            kinds["exp+"] += 1
        elif text.lstrip("-").startswith("0."):
            kinds["fixed<1"] += 1
        elif text.endswith(".0"):
            kinds["fixed-int"] += 1
        elif "." in text:
            kinds["fixed"] += 1
        else:
            kinds["nonfinite"] += 1
    assert all(n >= 100 for n in kinds.values()), kinds


def test_integers(filter_path):
    rng = random.Random(SEED + 1)
    ints = [0, 1, -1, 9, 10, 99, 100, 2**63 - 1, -(2**63)]
    ints += [rng.randint(-(2**63), 2**63 - 1) for _ in range(20_000)]
    ints += [rng.randint(-10**k, 10**k) for k in range(19) for _ in range(200)]
    out = run_filter(filter_path, [f"i {i}" for i in ints])
    bad = [(i, t) for i, t in zip(ints, out) if t != json.dumps(i)]
    assert not bad, bad[:20]


# ------------------------------------------------------------ JSON writer

def _surrogatepass_else_replace(err):
    try:
        return codecs.lookup_error("surrogatepass")(err)
    except UnicodeDecodeError:
        return codecs.lookup_error("replace")(err)


# The writer's policy (lib/proto/jsonw.c): an encoded surrogate (WTF-8, how
# morsim carries a JSON string's lone surrogate) is that surrogate, which
# json.dumps escapes; any other ill-formed sequence is 'replace'.
codecs.register_error("morsim-wtf8", _surrogatepass_else_replace)
WTF8 = "morsim-wtf8"


class Raw:
    """A string given to the writer as raw bytes (maybe invalid UTF-8); in
    Python it stands for bytes.decode('utf-8', WTF8)."""

    def __init__(self, data):
        self.data = data

    def py(self):
        return self.data.decode("utf-8", WTF8)


class Shape:
    """A morsim__jw_vec / _quat / _euler call and the Python value MORSE's
    encoder turned it into."""

    def __init__(self, kind, vals):
        self.kind, self.vals = kind, vals

    def py(self):
        if self.kind == "v":
            return list(self.vals)
        if self.kind == "q":
            return dict(zip(("x", "y", "z", "w"), self.vals))
        return dict(zip(("yaw", "pitch", "roll"), self.vals))


CHAR_POOLS = [
    "abcxyz ABC 0129 /:.,-_{}[]",
    "\"\\\n\r\t\b\f",
    "".join(chr(c) for c in range(0x20)) + "\x7f",
    "\u00e9\u00ff\u0100\u07ff\u0800\u20ac\ud7ff\ue000\ufffd\uffff",
    "\U00010000\U0001f600\U0010ffff",
]


def random_bytes(rng):
    kind = rng.random()
    if kind < 0.15:
        return b""
    if kind < 0.75:
        n = rng.randint(1, 40)
        pools = rng.sample(CHAR_POOLS, rng.randint(1, len(CHAR_POOLS)))
        s = "".join(rng.choice(rng.choice(pools)) for _ in range(n))
        return s.encode("utf-8")
    if kind < 0.9:
        # Arbitrary bytes: invalid, truncated and overlong sequences.
        return bytes(rng.getrandbits(8) for _ in range(rng.randint(1, 24)))
    # Long ASCII runs with a few escapes, for the word-at-a-time scan.
    s = [rng.choice("abcdefgh") for _ in range(rng.randint(8, 200))]
    for _ in range(rng.randint(0, 3)):
        s[rng.randrange(len(s))] = rng.choice("\"\\\n\x01\x7f\u00e9")
    return "".join(s).encode("utf-8")


def random_double(rng):
    r = rng.random()
    if r < 0.4:
        return round(rng.uniform(-1000, 1000), rng.randint(0, 6))
    if r < 0.8:
        return from_bits(rng.getrandbits(64))
    return rng.choice([0.0, -0.0, math.inf, -math.inf, math.nan, 1e-07, 1e16, 5e-324])


def random_value(rng, depth=0):
    r = rng.random()
    if depth < 5 and r < 0.15:
        return [random_value(rng, depth + 1) for _ in range(rng.randint(0, 5))]
    if depth < 5 and r < 0.3:
        obj = {}
        for _ in range(rng.randint(0, 5)):
            key = Raw(random_bytes(rng))
            if key.py() in {k.py() for k in obj}:
                continue  # Python dict keys are unique after decoding
            obj[key] = random_value(rng, depth + 1)
        return obj
    if r < 0.45:
        return Raw(random_bytes(rng))
    if r < 0.65:
        return random_double(rng)
    if r < 0.75:
        return rng.choice([0, 1, -1, rng.randint(-(2**63), 2**63 - 1), rng.randint(-999, 999)])
    if r < 0.85:
        return rng.choice([True, False, None])
    kind = rng.choice("vqe")
    n = {"v": rng.randint(0, 6), "q": 4, "e": 3}[kind]
    return Shape(kind, [random_double(rng) for _ in range(n)])


def to_python(v):
    if isinstance(v, (Raw, Shape)):
        return v.py()
    if isinstance(v, list):
        return [to_python(x) for x in v]
    if isinstance(v, dict):
        return {k.py(): to_python(x) for k, x in v.items()}
    return v


def to_tokens(v, out):
    if v is None:
        out.append("n")
    elif v is True:
        out.append("t")
    elif v is False:
        out.append("f")
    elif isinstance(v, int):
        out.append(f"i:{v}")
    elif isinstance(v, float):
        out.append("d:" + hexbits(v))
    elif isinstance(v, Raw):
        out.append("s:" + v.data.hex())
    elif isinstance(v, Shape):
        out.append(f"{v.kind}:" + ",".join(hexbits(x) for x in v.vals))
    elif isinstance(v, list):
        out.append("[")
        for x in v:
            to_tokens(x, out)
        out.append("]")
    else:
        out.append("{")
        for k, x in v.items():
            out.append("k:" + k.data.hex())
            to_tokens(x, out)
        out.append("}")
    return out


def test_writer_matches_json_dumps(filter_path):
    rng = random.Random(SEED + 2)
    docs = [random_value(rng) for _ in range(20_000)]
    # Top-level containers most of the time, as MORSE's answers are.
    docs += [{Raw(b"timestamp"): random_double(rng), Raw(b"x"): random_double(rng),
              Raw(b"y"): random_double(rng), Raw(b"z"): random_double(rng)}
             for _ in range(2_000)]
    out = run_filter(filter_path, ["w " + " ".join(to_tokens(d, [])) for d in docs])
    bad = []
    for d, text in zip(docs, out):
        want = json.dumps(to_python(d))
        if text != want:
            bad.append(f"got  {text!r}\nwant {want!r}")
    assert not bad, f"{len(bad)} of {len(docs)} differ (seed {SEED}):\n" + "\n".join(bad[:10])


def test_utf8_edges_match_python_replace(filter_path):
    # Every lead byte followed by continuation candidates at each range edge
    # of the UTF-8 table (overlongs, surrogates, > U+10FFFF, truncation),
    # against json.dumps(b.decode('utf-8', WTF8)).
    edges = [0x00, 0x7f, 0x80, 0x8f, 0x90, 0x9f, 0xa0, 0xbf, 0xc0, 0xff]
    cont = [0x80, 0xbf, 0x41, 0xc3]
    samples = []
    for lead in range(0x80, 0x100):
        for b2 in edges:
            samples.append(bytes([lead, b2]))
            for b3 in cont:
                samples.append(bytes([lead, b2, b3]) + b"z")
                for b4 in cont:
                    samples.append(bytes([lead, b2, b3, b4]))
    out = run_filter(filter_path, ["w s:" + s.hex() for s in samples])
    bad = [(s.hex(), t, json.dumps(s.decode("utf-8", WTF8)))
           for s, t in zip(samples, out) if t != json.dumps(s.decode("utf-8", WTF8))]
    assert not bad, f"{len(bad)} of {len(samples)} differ: {bad[:10]}"


def test_truthiness_matches_python(filter_path):
    rng = random.Random(SEED + 3)
    values = [None, True, False, 0, 1, -1, 0.0, -0.0, 1e-300, math.nan, math.inf, -math.inf,
              "", " ", "\x00", [], [0], [[]], {}, {"": None}, "false", 5e-324]
    values += [to_python(random_value(rng)) for _ in range(5_000)]
    texts = [json.dumps(v) for v in values]
    out = run_filter(filter_path, ["? " + t for t in texts])
    bad = [(t, a) for v, t, a in zip(values, texts, out) if a != ("1" if v else "0")]
    assert not bad, bad[:20]


def test_writer_flags_misuse(filter_path):
    progs = ["w k:61 i:1", "w { i:1 }", "w { k:61 k:62 }", "w [ }", "w { ]", "w ]",
             "w " + "[ " * 65 + "] " * 65]
    out = run_filter(filter_path, progs)
    assert out == ["ERROR"] * len(progs), list(zip(progs, out))
    ok = run_filter(filter_path, ["w " + "[ " * 64 + "] " * 64])
    assert ok == ["[" * 64 + "]" * 64]
