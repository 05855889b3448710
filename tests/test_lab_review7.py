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


def _md(sheets, topic, what):
    """A sheet or key in Markdown, ``<topic>-v1-<what>`` (names built here: the sheets live in a temporary folder)."""
    return sheets / (f"{topic}-v1-{what}" + ".md")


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


# --- C2: each topic's statement asks only what its "Find" list asks ---------------------------

#: what a chain statement may mention, by the names of its Find list (ru and en words and symbols)
_CHAIN_WORDS = {"rhumb": ("румб", "rhumb"), "quarter": ("четверт", "quarter"), "gamma_Y": ("γ_Y",),
                "gamma_YV": ("γ_(Y−V)",), "alpha": ("α", "Δα"), "omega": ("ω", "Δω"), "kappa": ("κ", "Δκ"),
                "nu": ("ν",), "dX": ("приращения координат", "the increments")}


@pytest.mark.parametrize("lang", ["ru", "en"])
@pytest.mark.parametrize("topic", ["plane", "tacheometer"])
def test_a_chain_statement_mentions_only_what_its_find_list_asks(tmp_path, capsys, lang, topic):
    """C2: the plane sheet asked for the rhumb, γ_Y … κ and gave Δα, Δω, Δκ, though "Find" lists only A … Z_N."""
    status, _, err = cli(capsys, "exercise", "--topic", topic, "--seed", "2026", "--lang", lang, "--out", str(tmp_path))
    assert status == 0, err
    sheet = _md(tmp_path, topic, "sheet").read_text(encoding="utf-8")
    statement = sheet.split("Найти:" if lang == "ru" else "Find:")[0]
    asked = json.loads((tmp_path / f"{topic}-v1-key.json").read_text(encoding="utf-8"))["problems"][0]["ask"]
    for name, words in _CHAIN_WORDS.items():
        assert any(w in statement for w in words) == (name in asked), (topic, name)
    assert "(1)" in statement and "(3)" in statement and ("(8)" in statement) == (topic == "tacheometer")


# --- C3: a Russian key's commands print Russian; the Python call says radians -----------------

def test_russian_keys_solve_in_russian_and_say_the_calls_unit(sheets, capsys):
    """C3: `Решение: … --steps` printed English; "— paper (4)" was untranslated; the call's radians unsaid."""
    for f in sheets.glob("*-key" + ".md"):
        md = f.read_text(encoding="utf-8")
        for line in (line for line in md.splitlines() if line.startswith("Решение")):
            assert "paper" not in line
            if "--steps" in line:
                assert line.endswith("--steps --lang ru`"), line
    dms = _md(sheets, "dms", "key").read_text(encoding="utf-8")
    assert dms.count("возвращаются в радианах") == 4 and dms.count("формула (4) статьи): `python: ") == 4
    status, out, err = cli(capsys, "solve", "tacheometer", "--input", str(sheets / "tacheometer-v1-p1.json"),
                           "--steps", "--lang", "ru")
    assert status == 0 and "Плоскость фасада" in out, err


# --- C4: resect --steps does not claim iterations it does not show -----------------------------

@pytest.mark.parametrize("digits", [None, "30"])
def test_resection_steps_name_the_shown_and_the_oracles_iterations(capsys, digits):
    """C4: "Result after 3 iterations" followed "Iteration 1", "Iteration 2" and nothing else."""
    argv = ["resect", "--input", AERIAL, "--steps"] + (["--digits", digits] if digits else [])
    status, out, err = cli(capsys, *argv, "--json")
    assert status == 0, err
    d = json.loads(out)
    shown = sum(1 for r in d["steps"] if r["key"] == "iteration")
    status, text, err = cli(capsys, *argv)
    final = next(line for line in text.splitlines() if ". Result" in line)
    assert shown >= 1 and len(re.findall(r"^\d+\. Iteration \d+:", text, re.M)) == shown
    assert f"took {d['iterations']} iterations" in final and f"the {shown} shown above" in final, final
    assert not re.search(r"after \d+ iterations", text)


# --- C15: DESIGN says what `exercise --out` does ----------------------------------------------

def test_design_says_exercise_creates_its_out_folder():
    """C15: DESIGN.md said "an existing folder DIR", docs/coursework.md (and the code) create it."""
    line = next(line for line in (ROOT / "DESIGN.md").read_text(encoding="utf-8").splitlines()
                if line.startswith("| `exercise"))
    assert "existing folder" not in line and "created with its parents" in line


# --- K1: the Russian wording ------------------------------------------------------------------

def test_an_empty_out_folder_is_a_usage_error(capsys, tmp_path, monkeypatch):
    """C15: --out "" wrote into the current folder (Path("") is "."): it is refused, nothing written."""
    monkeypatch.chdir(tmp_path)
    status = main(["exercise", "--topic", "dms", "--seed", "1", "--out", ""])
    assert status == 2 and capsys.readouterr().err.startswith("error: usage: --out: an empty path")
    assert list(tmp_path.iterdir()) == []


def test_russian_sheets_and_steps_read_as_russian(sheets, capsys):
    """K1: "способ: способ …", "заверенные", "Расхождение … с плоскостью", "четверть = III четверть",
    the ASCII hyphen as a minus, "(seed 2026)", Z_a asked though it is the given plane."""
    res = _md(sheets, "resection", "sheet").read_text(encoding="utf-8")
    assert "способ: способ" not in res and "; способ наименьших квадратов с итерациями" in res
    for f in sheets.glob("*-v1-*" + ".md"):
        text = f.read_text(encoding="utf-8")
        assert "seed" not in text and "(начальное число генератора 2026)" in text.splitlines()[0]
    col = _key(sheets, "collinearity")["problems"][0]
    planes = {q["id"] for q in col["case"]["image_points"]}
    assert not {f"Z_{i}" for i in planes} & set(col["ask"]) and {f"X_{i}" for i in planes} <= set(col["ask"])
    assert "изображения точек местности на снимке" in _md(sheets, "collinearity", "sheet").read_text(encoding="utf-8")

    status, out, err = cli(capsys, "solve", "tacheometer", "--input", str(ROOT / "examples" / "tacheometer-357.json"),
                           "--steps", "--lang", "ru", "--round", "paper")
    assert status == 0, err
    assert "Отклонение опорной точки 100 от плоскости" in out and "Расхождение" not in out
    assert "в статье: III четверть — воспроизведено" in out and "четверть = " not in out
    assert not re.search(r"(?<![\w.,])-\d", out) and "ΔX = −5,14452 − (−0,002732) = −5,141788 м" in out
    status, out, err = cli(capsys, "resect", "--input", AERIAL, "--steps", "--lang", "ru")
    assert status == 0 and "сертифицированные значения — в выводе JSON" in out and "заверенные" not in out
    assert not re.search(r"(?<![\w.,])-\d", out)


@pytest.mark.parametrize("answers", [{"l": "0"}, {"l": "-3"}, {"dX": "0", "dY": "0"}])
def test_an_impossible_chain_figure_is_marked_wrong_not_refused(sheets, capsys, tmp_path, answers):
    """Found with C11: a student's l = 0 ended `check` in `camera-on-plane`, exit 2, instead of marking l wrong."""
    f = _write(tmp_path, "z.json", {"problems": {"1": answers}})
    status, out, err = cli(capsys, "check", "--key", str(sheets / "tacheometer-v1-key.json"), "--answers", f, "--json")
    assert status == 1, err
    res = json.loads(out)["results"][0]
    assert res["first_wrong"] == next(iter(answers)) and not any(r["ok"] for r in res["steps"])


# --- C14: solve --round paper and example 357 agree on why α differs ----------------------------

@pytest.mark.parametrize("lang, says", [("en", "the paper computed α from its printed γ_(Y−V)"),
                                        ("ru", "в статье α вычислено от напечатанного γ_(Y−V)")])
def test_paper_rounding_steps_say_the_papers_alpha_carries_its_gamma_yv(capsys, lang, says):
    """C14: `example 357` calls α reproduced (replayed from the printed γ_(Y−V)), the steps said only "differs"."""
    status = main(["solve", "tacheometer", "--input", str(ROOT / "examples" / "tacheometer-357.json"), "--steps",
                   "--round", "paper", "--lang", lang])
    out = capsys.readouterr().out
    assert status == 0
    alpha_step = out[out.index("α = γ_(Y−V) + Δα"):]
    assert says in alpha_step.split("\n16.")[0], alpha_step[:600]


# --- K5: the resection figure's axes say their unit ------------------------------------------------

@pytest.mark.parametrize("lang, unit, says", [("ru", "mm", "x, мм"), ("en", "mm", "x, mm"), ("ru", None, "x, ед. снимка")])
def test_the_resection_figure_labels_its_axes_with_the_image_unit(capsys, tmp_path, lang, unit, says):
    pytest.importorskip("matplotlib")
    case = json.loads((ROOT / "examples" / "resection-aerial.json").read_text(encoding="utf-8"))
    if unit:
        case["image_unit"] = unit
    (tmp_path / "case.json").write_text(json.dumps(case), encoding="utf-8")
    svg = tmp_path / "f.svg"
    assert main(["resect", "--input", str(tmp_path / "case.json"), "--figure", str(svg), "--lang", lang]) == 0
    capsys.readouterr()
    assert f"<!-- {says} -->" in svg.read_text(encoding="utf-8")
