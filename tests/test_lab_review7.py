"""Review 7's findings on the Russian lab: `check` on malformed keys and answers (W4), blank
submissions (C1), "expected" against "from your previous figures" (C11), the plane sheet (C2),
the Russian keys' commands (C3), resection iterations (C4), `exercise --out` (C15), wording (K1)."""

from __future__ import annotations

import json
import re

import pytest

from eo_reference import exercise
from eo_reference.cli import main

from .conftest import ROOT

AERIAL = str(ROOT / "examples" / "resection-aerial.json")


def cli(capsys, *argv):
    status = main(list(argv))
    out = capsys.readouterr()
    return status, out.out, out.err


@pytest.fixture(scope="module")
def sheets(tmp_path_factory):
    out = tmp_path_factory.mktemp("sheets7")
    assert main(["exercise", "--topic", "all", "--seed", "2026", "--lang", "ru", "--out", str(out)]) == 0
    return out


def _write(tmp_path, name, data) -> str:
    f = tmp_path / name
    f.write_text(json.dumps(data, ensure_ascii=False), encoding="utf-8")
    return str(f)


def _key(sheets, topic) -> dict:
    return json.loads((sheets / f"{topic}-v1-key.json").read_text(encoding="utf-8"))


# --- W4: a malformed key or answer is bad-case, never internal ----------------------------

@pytest.mark.parametrize("key, says", [
    ({"problems": {"1": {"A": "0,1"}}}, "problems"),                       # the answers file given as the key
    ({"problems": [{"id": "1"}]}, "'ask' is a required property"),
    ({"problems": [{"id": "1", "kind": "tacheometer", "case": {}, "ask": ["A"], "key": {}, "exact": {}}]},
     "the asked 'A' has no key and exact value"),
    ({"problems": [{"id": "1", "kind": "sudoku", "case": {}, "ask": ["A"], "key": {"A": "1"}, "exact": {"A": "1"}}]},
     "kind"),
    ({"problems": [{"id": "1", "kind": "rotation-angles", "case": {}, "ask": ["a1"], "key": {"a1": "1"},
                    "exact": {"a1": "1"}}]}, "'angles' is a required property"),
    ({"problems": [{"id": ["1"], "kind": "dms", "case": {}, "ask": ["deg"], "key": {"deg": "1"}, "exact": {"deg": "1"}}]},
     "is not of type 'string'"),
])
def test_a_malformed_key_is_refused_with_bad_case(capsys, tmp_path, key, says):
    """W4: the answers file as --key ended in `internal: TypeError`, {"problems": [{"id": "1"}]} in `KeyError`."""
    answers = _write(tmp_path, "a.json", {"problems": {"1": {"A": "0,1"}}})
    status, _, err = cli(capsys, "check", "--key", _write(tmp_path, "k.json", key), "--answers", answers)
    assert status == 2 and err.startswith("error: bad-case: --key: not an exercise key") and err.count("\n") == 1, err
    assert says in err and "internal" not in err


@pytest.mark.parametrize("value, says", [(None, "got null; leave an unanswered name out"), (["1"], "got a list"),
                                         ({}, "got an object"), (True, "got true")])
def test_an_answer_that_is_not_text_or_a_number_is_refused(sheets, capsys, tmp_path, value, says):
    """W4 / K2: `null` was ignored, a list printed `got JsonArray ['1']`."""
    answers = _write(tmp_path, "a.json", {"problems": {"1": {"A": value}}})
    status, _, err = cli(capsys, "check", "--key", str(sheets / "tacheometer-v1-key.json"), "--answers", answers)
    assert status == 2 and err == f"error: bad-case: --answers: problem '1': A: expected text or a number, {says}\n"


def test_a_json_number_answer_is_read(sheets, capsys, tmp_path):
    p = _key(sheets, "rotation")["problems"][0]
    answers = _write(tmp_path, "a.json", {"problems": {"1": {"a1": float(p["key"]["a1"])}}})
    status, out, err = cli(capsys, "check", "--key", str(sheets / "rotation-v1-key.json"), "--answers", answers)
    assert status == 0, err


# --- C1: blank submissions do not pass ------------------------------------------------------

@pytest.mark.parametrize("lang, says", [("ru", "ответов нет"), ("en", "no answers given")])
@pytest.mark.parametrize("answers", [{}, {"1": {}}])
def test_a_blank_submission_is_reported_and_not_passed(sheets, capsys, tmp_path, lang, says, answers):
    """C1: {"problems": {}} printed an empty line with exit 0; {"1": {}} said "all given answers pass"."""
    f = _write(tmp_path, "blank.json", {"problems": answers})
    status, out, _ = cli(capsys, "check", "--key", str(sheets / "tacheometer-v1-key.json"), "--answers", f, "--lang", lang)
    assert status == 1 and says in out and "верны" not in out and "pass" not in out
    status, out, _ = cli(capsys, "check", "--key", str(sheets / "tacheometer-v1-key.json"), "--answers", f, "--json")
    d = json.loads(out)
    assert status == 1 and d["answered"] == 0 and not any(r["passed"] for r in d["results"])


def test_a_partial_submission_says_how_many_were_answered(sheets, capsys, tmp_path):
    p = _key(sheets, "tacheometer")["problems"][0]
    f = _write(tmp_path, "part.json", {"problems": {"1": {n: p["key"][n] for n in ("A", "B")}}})
    status, out, _ = cli(capsys, "check", "--key", str(sheets / "tacheometer-v1-key.json"), "--answers", f, "--lang", "ru")
    assert status == 0 and f"все данные ответы верны (дано 2 из {len(p['ask'])})" in out


# --- C11: "expected" unless the value was replayed from the student's figures ---------------

def test_a_value_from_the_key_is_shown_as_expected(sheets, capsys, tmp_path):
    """C11: a transposed matrix was answered "по вашим предыдущим результатам", though nothing is replayed."""
    p = _key(sheets, "rotation")["problems"][0]
    ans = {n: p["key"][n] for n in p["ask"]}
    ans["a2"], ans["b1"] = ans["b1"], ans["a2"]
    f = _write(tmp_path, "t.json", {"problems": {"1": ans}})
    for lang, word in (("ru", "ожидалось: "), ("en", "expected: ")):
        status, out, _ = cli(capsys, "check", "--key", str(sheets / "rotation-v1-key.json"), "--answers", f, "--lang", lang)
        assert status == 1 and word in out and "предыдущим" not in out and "previous" not in out


def test_a_replayed_chain_value_says_so(sheets, capsys, tmp_path):
    """C11: in the tacheometer chain, a value recomputed from the student's slipped D is "from your previous figures"."""
    from fractions import Fraction

    from eo_reference.precision import fraction_text

    p = _key(sheets, "plane")["problems"][0]
    ans = {n: p["key"][n] for n in ("A", "B", "C", "D", "X_S", "Y_S", "Z_S")}
    ans["D"] = fraction_text(Fraction(ans["D"]) + 1, -5)           # a slip of 1 m in D
    ans["l"] = "1"                                    # l from the student's own D, wrong as well
    f = _write(tmp_path, "d.json", {"problems": {"1": ans}})
    status, out, _ = cli(capsys, "check", "--key", str(sheets / "plane-v1-key.json"), "--answers", f, "--lang", "ru")
    lines = {line.split(" = ")[0].strip(): line for line in out.splitlines() if " = " in line}
    assert status == 1 and "ожидалось" in lines["D"] and "по вашим предыдущим результатам" in lines["l"], out


def test_chain_values_are_echoed_at_the_keys_precision(sheets, capsys, tmp_path):
    """K2: `check` echoed 235°20'54",50 and -29,5391205 where the key gives 0.1″ and 0.1 mm."""
    p = _key(sheets, "tacheometer")["problems"][0]
    f = _write(tmp_path, "w.json", {"problems": {"1": {"l": "0,5", "γ_(Y−V)": "0°"}}})   # neither replayed
    status, out, _ = cli(capsys, "check", "--key", str(sheets / "tacheometer-v1-key.json"), "--answers", f, "--json")
    rows = {r["name"]: r["expected"] for r in json.loads(out)["results"][0]["steps"]}
    assert rows == {"l": p["key"]["l"], "gamma_YV": p["key"]["gamma_YV"]}
