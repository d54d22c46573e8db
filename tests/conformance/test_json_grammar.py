"""The parameter grammar against Python's json.loads, which MORSE parsed
service parameters with (socket_request_manager.py): a few thousand
generated texts, each sent as `<id> simulation list_robots <text>`. Where
json.loads refuses the text, morsim must answer MORSE's exact message
(`Invalid request syntax: error while parsing the parameters: <text>.
<Python's message with its line, column and char>`); where it accepts it,
morsim must not call it a syntax error.

One refusal is morsim's own and expected (lib/proto/jsonin.h): \\u0000
in a string. A lone surrogate escape is accepted, as json.loads does.
"""

import json
import os
import random
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import harness  # noqa: E402

SEEDS = [
    "[]", "[0, 0]", "[1.5, -2e-3]", "[\"a\", \"b\"]", "{\"v\": 1}", "[[1, 2], {\"k\": [true]}]",
    "[null, false, true]", "[NaN, Infinity, -Infinity]", "\"\\u00e9\\n\"", "[\"\\ud83d\\ude00\"]",
    "[0.5e+10, 0E-2]", "{\"a\": {\"b\": {}}}", "[\"x\\\\y\\/z\"]", "123", "-0.0", "\"\"",
    "[01]", "[1.]", "[.5]", "[1e]", "{\"a\" 1}", "{a: 1}", "[1,]", "[\"abc", "[\"\\x\"]",
    "[\"\\u12\"]", "[\"\\ud800\\uZZZZ\"]", "(1, 2)", "['a']", "[True]", "[1 2]", "{\"a\": 1,}",
    "[-]", "[--1]", "[+1]", "[0x1]", "nul", "tru", "[1]]", "[[1]", "{\"a\"}", "[\"\t\"]",
    "[\"\\ud800\"]", "[\"a\\udc00b\"]", "[\"\\ud800\\u0041\"]", "[\"\\uDBFF\\uDBFF\"]", "{\"\\ud800\": 1}",
]
ALPHABET = list("[]{}\",:0123456789-+.eE tfnulraseINiyx\\u/ab\t\x01") + ["\u00e9", "NaN", "true", "\"\\u"]


def generate(n, seed=16):
    rnd = random.Random(seed)
    texts = list(SEEDS)
    while len(texts) < n:
        t = list(rnd.choice(texts))
        for _ in range(rnd.randint(1, 3)):
            op = rnd.random()
            pos = rnd.randint(0, len(t))
            if op < 0.4:
                t.insert(pos, rnd.choice(ALPHABET))
            elif op < 0.7 and t:
                del t[min(pos, len(t) - 1)]
            elif t:
                t[min(pos, len(t) - 1)] = rnd.choice(ALPHABET)
        text = "".join(t).strip(" \t")
        if text and text not in texts:
            texts.append(text)
    return texts


def python_says(text):
    """None if json.loads accepts the text, else its message."""
    try:
        json.loads(text)
        return None
    except json.JSONDecodeError as e:
        return str(e)


def morsim_own_refusal(text):
    try:
        value = json.loads(text)
    except json.JSONDecodeError:
        return False
    return "\\u0000" in json.dumps(value)


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    binary = harness.support.server_path()
    if not binary:
        pytest.skip("morsim-server not found: set MORSIM_SERVER (ctest does)")
    srv = harness.start_morsim(binary, str(tmp_path_factory.mktemp("json")), harness.load_scene())
    yield srv
    srv.stop()


def test_parameter_errors_are_pythons(server):
    texts = generate(3000)
    conn = harness.support.Client(server.service_port, timeout=10)
    wrong = []
    batch = 200
    for start in range(0, len(texts), batch):
        chunk = texts[start:start + batch]
        conn.send("".join(f"j{start + i} simulation list_robots {t}\n" for i, t in enumerate(chunk)))
        for i, text in enumerate(chunk):
            rid = f"j{start + i}"
            answer = conn.readline()
            said = python_says(text)
            syntax = f'{rid} FAILED "Invalid request syntax: error while parsing the parameters: '
            if said is not None:
                want = f"{rid} FAILED " + json.dumps(
                    f"Invalid request syntax: error while parsing the parameters: <{text}>. {said}")
                if answer != want:
                    wrong.append((text, want, answer))
            elif answer.startswith(syntax) and not morsim_own_refusal(text) and \
                    "Parameters must be a JSON list" not in answer:
                wrong.append((text, "(accepted by json.loads)", answer))
    conn.close()
    assert not wrong, f"{len(wrong)} of {len(texts)} differ from json.loads, e.g.:\n" + "\n".join(
        f"  {t!r}\n    want {w}\n    got  {a}" for t, w, a in wrong[:15])
