"""conform's summary of a failed run (review finding 10) and its messages (finding 19): a run-level failure
counts the tier's cases — answered, judged, passed, failed, unanswered — instead of "0 passed, 1 failed";
a hex answer is echoed with its decimal value, units are words, an unknown field or key fails its case."""

from __future__ import annotations

import json
import sys

from eo_reference import conform
from eo_reference.golden import cases

from .conftest import ROOT, run_cli

CANDIDATE = f"{sys.executable} -m eo_reference.candidates.numpy_f64"


def _answers(family: str) -> list[dict]:
    out = conform.run_candidate(CANDIDATE, list(cases(family, "smoke")), 300, ROOT)
    return [json.loads(line) for line in out.splitlines()]


def _write(path, lines) -> str:
    path.write_text("".join(json.dumps(x) + "\n" for x in lines), encoding="utf-8")
    return str(path)


def test_missing_answers_are_counted_and_the_answered_ones_judged(tmp_path):
    """Regression: 5 of 10 answers read as `0 passed, 1 failed` and `"cases": 0`, the 5 answers unscored."""
    good = _answers("nadir")
    n = len(good)
    path = _write(tmp_path / "partial.jsonl", good[:5])
    r = run_cli("conform", "--family", "nadir", "--tier", "smoke", "--outputs", path)
    assert r.returncode == 1, r.stderr
    assert "FAILED: " + f"{n - 5} case(s) unanswered" in r.stdout
    assert f"{n} cases, 5 answered, 5 judged, 5 passed, {n - 5} failed ({n - 5} unanswered)" in r.stdout
    assert "0 passed, 1 failed" not in r.stdout
    r = run_cli("conform", "--family", "nadir", "--tier", "smoke", "--outputs", path, "--json")
    s = json.loads(r.stdout)
    assert r.returncode == 1
    assert {k: s[k] for k in ("cases", "answered", "judged", "passed", "failed", "unanswered")} == \
        {"cases": n, "answered": 5, "judged": 5, "passed": 5, "failed": n - 5, "unanswered": n - 5}
    assert "unanswered" in s["run_error"] and s["fields"]["distance"]["cases"] > 0


def test_a_candidate_that_cannot_start_or_writes_nothing_counts_every_case():
    n = len(list(cases("nadir", "smoke")))
    for cmd in ("nonexistent-prog-eo", f"{sys.executable} -c 'import sys; sys.exit(0)'"):
        r = run_cli("conform", "--family", "nadir", "--tier", "smoke", "--cmd", cmd)
        assert r.returncode == 1, r.stderr
        assert f"{n} cases, 0 answered, 0 judged, 0 passed, {n} failed ({n} unanswered)" in r.stdout, r.stdout


def test_a_crash_after_some_answers_says_what_was_answered_and_judges_nothing(tmp_path):
    good = _answers("dms")
    path = _write(tmp_path / "some.jsonl", good[:4])
    s = conform.conform("dms", "smoke", f"{sys.executable} -c \"import sys; sys.stdout.write(open('{path}').read()); sys.exit(3)\"")
    assert "exited with status 3" in s["run_error"]
    assert (s["answered"], s["judged"], s["passed"], s["failed"]) == (4, 0, 0, s["cases"])
    assert "4 answered but not judged" in conform.summary_text(s)


def test_a_run_failure_of_several_families_is_counted_per_family(tmp_path):
    good = _answers("direction") + _answers("nadir")[:3]
    s = conform.conform("direction,nadir", "smoke", outputs=_write(tmp_path / "two.jsonl", good))
    d, nd = s["families"]["direction"], s["families"]["nadir"]
    assert d["failed"] == 0 and d["passed"] == d["cases"] and nd["answered"] == nd["passed"] == 3
    assert s["failed"] == nd["cases"] - 3 and s["cases"] == d["cases"] + nd["cases"] and "unanswered" in s["run_error"]


def test_unknown_fields_and_keys_fail_their_case_and_hex_is_echoed_with_its_value(tmp_path):
    """Regression: an extra output field (`"bogus": "1"`) was accepted silently; a float answer was echoed only
    as hex; the unit was printed as a bare `1`."""
    good = _answers("plane")
    expected = {c["id"]: c["expected"] for c in cases("plane", "smoke")}
    valued = [i for i, a in enumerate(good) if "outputs" in a]
    bogus, note, wrong = valued[:3]
    assert abs(float(expected[good[wrong]["id"]]["A"]) - 1) > 1e-6        # so that A = 1.0 is wrong
    good[bogus]["outputs"]["bogus"] = "1"
    good[note]["note"] = "x"
    good[wrong]["outputs"]["A"] = (1.0).hex()                              # what golden_check sends for 1.0
    s = conform.conform("plane", "smoke", outputs=_write(tmp_path / "bogus.jsonl", good))
    problems = {f["id"]: f["problems"] for f in s["failures"]}
    assert problems[good[bogus]["id"]] == [{"field": "'bogus'", "message": "unknown field: family plane has no output 'bogus'"}]
    assert problems[good[note]["id"]][0]["field"] == "(answer)" and "'note'" in problems[good[note]["id"]][0]["message"]
    message = problems[good[wrong]["id"]][0]["message"]
    assert "got '0x1.0000000000000p+0' (= 1.0)" in message and "(unit: dimensionless)" in message
    assert " 1 > tolerance" not in message and s["failed"] == 3 and "run_error" not in s
    assert "dimensionless" in conform.summary_text(s)


def test_a_field_whose_worst_case_expects_zero_has_no_ulp_figure():
    from fractions import Fraction

    from eo_reference import conform

    zero = conform._field_summary(["m", 10, 0, 227, 10**15, "plane-x", "0"])
    assert zero["worst_ulps"] == "—" and zero["worst_error"] == conform._sci(Fraction(227, 10**15))
    assert conform._field_summary(["m", 10, 0, 1, 2**52, "plane-y", "1"])["worst_ulps"] == conform._sci(Fraction(1))
