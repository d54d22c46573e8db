"""Differential conformance: MORSE's own request code (oracle.py) against
morsim-server, byte for byte, on the corpus (corpus.py); every difference
must be in the ledger (ledger.py), and doc/compatibility.md's generated
section must be the ledger's.

ctest runs this file (conformance.test_conformance) with MORSIM_SERVER set.
"""

import json
import os
import sys
import warnings

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import corpus  # noqa: E402
import harness  # noqa: E402
import ledger  # noqa: E402


@pytest.fixture(scope="module")
def outcomes(tmp_path_factory):
    binary = harness.support.server_path()
    if not binary:
        pytest.skip("morsim-server not found: set MORSIM_SERVER (ctest does)")
    problems = []
    outs = harness.run_corpus(binary, str(tmp_path_factory.mktemp("conformance")),
                              problems=problems)
    outs = Outcomes(outs)
    outs.problems = problems
    unlisted, used = ledger.classify(outs)
    same = sum(o.same for o in outs)
    by_kind = {}
    for e in ledger.ENTRIES:
        by_kind[e["kind"]] = by_kind.get(e["kind"], 0) + len(used[e["id"]])
    print(f"\nconformance: {len(outs)} cases, {same} identical, {len(outs) - same} differ: "
          + ", ".join(f"{n} {k}" for k, n in sorted(by_kind.items()))
          + f", {len(unlisted)} unlisted")
    return outs


def show(o):
    sent = b"".join(a for k, a in o.case["steps"] if k == "send")
    return "\n".join([f"case {o.case['id']}: sent {sent[:300]!r}"]
                     + [f"  MORSE  {line[:400]!r}" for line in o.morse]
                     + [f"  morsim {line[:400]!r}" for line in o.morsim])


class Outcomes(list):
    """The outcomes, and what went wrong with the morsim-servers."""


def test_morsim_server_stayed_well(outcomes):
    assert not outcomes.problems, "\n".join(outcomes.problems)


def test_corpus_ran_whole(outcomes):
    assert len(outcomes) == len(corpus.CASES)
    # the oracle answered every case (a crash line counts: MORSE said so)
    silent = [o.case["id"] for o in outcomes if not o.morse and not o.case.get("expect_silence")
              and not o.case["id"].startswith("cancel/")]
    assert not silent, f"the oracle gave no answer to {silent}"


def test_every_difference_is_in_the_ledger(outcomes):
    unlisted, _ = ledger.classify(outcomes)
    assert not unlisted, ("differences from MORSE's own code that the ledger does not list "
                          "(fix morsim, or add them to tests/conformance/ledger.py with the "
                          "reason):\n" + "\n".join(show(o) for o in unlisted))


def test_listed_differences_still_differ(outcomes):
    _, used = ledger.classify(outcomes)
    gone = [e["id"] for e in ledger.ENTRIES if not used[e["id"]]]
    if gone:
        # reported, not failed: the entry should go (and its doc row with it)
        warnings.warn(f"ledger entries with no differing case any more: {gone}")
        print(f"\nledger entries with no differing case any more: {gone}")


def test_doc_section_is_the_ledger():
    _, current = ledger.doc_current()
    assert current is not None, f"{ledger.DOC} lacks the generated ledger section"
    assert current == ledger.doc_section(), (
        "doc/compatibility.md's ledger section is stale: run "
        "python3 tests/conformance/ledger.py --write-doc")


def test_vendored_morse_is_unchanged():
    """morse/MANIFEST holds the git blob id of every vendored file at the
    pinned commit (morse/README.md): the copy must be MORSE's own code."""
    import hashlib
    base = os.path.join(HERE, "morse")
    changed = []
    with open(os.path.join(base, "MANIFEST")) as f:
        for line in f:
            blob, path = line.split()
            local = path[len("src/"):] if path.startswith("src/") else path
            with open(os.path.join(base, local), "rb") as g:
                data = g.read()
            if hashlib.sha1(b"blob %d\0" % len(data) + data).hexdigest() != blob:
                changed.append(local)
    assert not changed, f"vendored MORSE files differ from the pinned commit: {changed}"


# The oracle itself against the reference's verified transcripts (§1.2-1.6):
# it must be MORSE, or the comparison means nothing.
VERIFIED = {
    "grammar/lonely-token": [b'lonely FAILED "Malformed request! "'],
    "grammar/empty-line": [b' FAILED "Malformed request! "'],
    # (the reference's scene had robot and robi; list_robots names the scene's robots)
    "grammar/leading-trailing-ws": [b'g3 SUCCESS ' + json.dumps(
        [r["name"] for r in harness.load_scene()["robots"]]).encode()],
    "cancel/with-extra": [b'c3 FAILED "The request extra has not been registered in Socket '
                          b'service manager"'],
    "params/tuple": [b'p-tuple FAILED "Invalid request syntax: error while parsing the '
                     b'parameters: <(0, 0)>. Expecting value: line 1 column 1 (char 0)"'],
    "arity/robot.motion/set_speed/one-less": [
        b'a5 FAILED "Socket service manager: wrong # of parameters for service set_speed. '
        b'set_speed() missing 1 required positional argument: \'w\'"'],
    "comp/robi.wp/setdest/six": [
        b'k24 FAILED "Socket service manager: wrong # of parameters for service setdest. '
        b'setdest() takes from 4 to 6 positional arguments but 7 were given"'],
    "time/sleep/twice": [b't20 FAILED "A service (sleep) is already running. I do not know '
                         b'what to do."', b't19 SUCCESS'],
    "comp/robi.wp/goto/preempt": [b'w3 PREEMPTED', b'w4 SUCCESS "Arrived"'],
    "comp/robi.wp/goto/cancel": [b'w2 PREEMPTED'],
    "grammar/id-and-component": [b'!MORSE-CRASHED ValueError: not enough values to unpack '
                                 b'(expected 3, got 1)'],
}


def test_oracle_matches_the_reference(outcomes):
    got = {o.case["id"]: o.morse for o in outcomes}
    wrong = {cid: got.get(cid) for cid, want in VERIFIED.items() if got.get(cid) != want}
    assert not wrong, f"the oracle disagrees with the reference's verified transcripts: {wrong}"
