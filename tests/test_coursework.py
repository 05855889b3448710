"""Coursework: --steps in Russian and English, figures, exercise sheets with keys, the checker."""

from __future__ import annotations

import json
import re
from fractions import Fraction

import mpmath
import pytest

from eo_reference import catalogue, exercise, paper, steps, tacheometer
from eo_reference.cli import main
from eo_reference.numbers import parse_decimal
from eo_reference.precision import working_precision
from eo_reference.resources import read_example  # noqa: F401  (the examples ship as package data)

from .conftest import ROOT

EXAMPLE_357 = str(ROOT / "examples" / "tacheometer-357.json")
AERIAL = str(ROOT / "examples" / "resection-aerial.json")


def cli(capsys, *argv):
    status = main(list(argv))
    out = capsys.readouterr()
    return status, out.out, out.err


# --- steps -------------------------------------------------------------------------------

@pytest.mark.parametrize("lang", ["ru", "en"])
def test_solve_steps_paper_rounding_prints_every_equation_with_the_paper_figures(capsys, lang):
    status, out, err = cli(capsys, "solve", "tacheometer", "--input", EXAMPLE_357, "--steps", "--lang", lang, "--round", "paper")
    assert status == 0, err
    word = "формула" if lang == "ru" else "paper"
    for n in range(1, 9):
        assert re.search(rf"\({n}\)", out), f"equation ({n}) missing"
    assert word in out
    same, differs = ("воспроизведено", "расходится") if lang == "ru" else ("reproduced", "differs")
    # the paper's own figures, where the hand computation reproduces them (every figure of
    # paper.figures() that its replay reproduces, except the two that need no step)
    for figure in ("0,1906342" if lang == "ru" else "0.1906342", "−5,14452" if lang == "ru" else "-5.14452",
                   "3,02254·10⁻⁷" if lang == "ru" else "3.02254e-7"):
        assert figure in out
    assert out.count(same) == 19 and out.count(differs) == 2   # γ_(Y−V) (the paper's slip) and α (carries it)
    if lang == "ru":
        assert "342°20'07\",952" in out and "III четверть" in out and "16°38'31\",8" in out
        assert not re.search(r"\d\.\d", out), "a decimal point in the Russian text"
    else:
        assert "342°20'07.952\"" in out and "quarter III" in out


def test_steps_with_exact_carrying_equal_the_oracle():
    """The step chain (exact carry) against reference.tacheometer.solve, a separate route."""
    case = paper.case_357()
    with working_precision(50):
        chain = steps.Chain(steps.Rounding("none"))
        got = steps.tacheometer_chain(case, chain)
        want = tacheometer.solve(case)
        assert abs(got["l"] - want["distance"]) < mpmath.mpf(10) ** -40
        for i, k in enumerate("XYZ"):
            assert abs(got["N"][i] - want["nadir"][k]) < mpmath.mpf(10) ** -40
            assert abs(got["S"][i] - want["camera_centre"][k]) < mpmath.mpf(10) ** -40
        for k in ("rhumb", "gamma_Y", "gamma_YV", "alpha", "nu", "omega", "kappa"):
            assert abs(got[k] - want[k]["rad"]) < mpmath.mpf(10) ** -40, k
        assert got["quarter"] == want["quarter"]


def test_steps_json_keeps_the_certified_values(capsys):
    status, out, _ = cli(capsys, "solve", "tacheometer", "--input", EXAMPLE_357, "--steps", "--round", "paper", "--json")
    data = json.loads(out)
    assert status == 0 and len(data["exact"]["plane"]["A"]) > 40
    alpha = next(s for s in data["steps"] if s["key"] == "alpha")
    assert alpha["results"][0]["text"] == "342°41'46.15\""


def test_display_rounding_does_not_lower_certified_digits(capsys):
    status, _, err = cli(capsys, "solve", "tacheometer", "--input", EXAMPLE_357, "--steps", "--places", "3", "--digits", "10")
    assert status == 2 and "--digits" in err and "30.." in err   # display places never lower the certified digits
    status, _, err = cli(capsys, "solve", "tacheometer", "--input", EXAMPLE_357, "--round", "paper")
    assert status == 2 and "usage" in err


def test_resect_steps_show_normal_equations_and_corrections(capsys):
    status, out, err = cli(capsys, "resect", "--input", AERIAL, "--steps")
    assert status == 0, err
    assert "Normal equations N·δ = Aᵀ·P·v of iteration 1" in out
    assert "Design matrix" in out and "Iteration 1:" in out and "Iteration 2:" in out
    assert "σ0 = " in out and "″" in out


def test_resect_steps_from_a_gnss_sized_start_iterate_to_the_certified_pose(capsys, tmp_path):
    data = json.loads((ROOT / "examples" / "resection-aerial.json").read_text())
    data["initial"] = {"position": ["1000.15", "1999.85", "1500.2"], "angles": ["2°03'", "-1°27'", "99°56'"]}
    data["angle_unit"] = "dms"
    f = tmp_path / "start.json"
    f.write_text(json.dumps(data))
    status, out, err = cli(capsys, "resect", "--input", str(f), "--steps", "--lang", "ru", "--json")
    assert status == 0, err
    d = json.loads(out)
    its = [s for s in d["steps"] if s["key"] == "iteration"]
    assert len(its) >= 3
    first = its[0]["substitution"]
    assert "δX_S = -0,15" in first    # the start's 15 cm is corrected in the first iteration
    assert abs(parse_decimal(d["position"]["X"]) - 1000) < Fraction(1, 10**6)


def test_project_agrees_with_the_generated_collinearity(capsys, tmp_path):
    from eo_reference._generated import collinearity as gen
    from eo_reference.angles import parse_dms

    case = {"kind": "projection", "convention": "lecture-first-system", "camera": {"f": "153.24", "x0": "0.01", "y0": "-0.02"},
            "pose": {"position": ["1000", "2000", "1500"], "angles": ["2°", "-1°30'", "100°"]},
            "object_points": [{"id": "1", "xyz": ["1500", "2300", "100"]}],
            "image_points": [{"id": "a", "xy": ["26.3", "-66.8"], "plane": "100"}]}
    f = tmp_path / "p.json"
    f.write_text(json.dumps(case))
    status, out, err = cli(capsys, "project", "--input", str(f), "--json")
    assert status == 0, err
    d = json.loads(out)
    with working_precision(40):
        ang = [mpmath.mpf(parse_dms(a).numerator) / parse_dms(a).denominator * mpmath.pi / 180 for a in case["pose"]["angles"]]
        args = [1000, 2000, 1500, *ang, mpmath.mpf("153.24"), mpmath.mpf("0.01"), mpmath.mpf("-0.02")]
        x, y = gen.image_from_object_lecture_first_system(*args, 1500, 2300, 100)
        X, Y, Z = gen.object_from_image_lecture_first_system(*args, mpmath.mpf("26.3"), mpmath.mpf("-66.8"), 100)
        assert abs(mpmath.mpf(d["image"]["1"]["x"]) - x) < mpmath.mpf(10) ** -30
        assert abs(mpmath.mpf(d["image"]["1"]["y"]) - y) < mpmath.mpf(10) ** -30
        assert abs(mpmath.mpf(d["object"]["a"]["X"]) - X) < mpmath.mpf(10) ** -30
        assert abs(mpmath.mpf(d["object"]["a"]["Y"]) - Y) < mpmath.mpf(10) ** -30
        h = gen.horizontal_from_tilted_lecture_first_system(*ang, mpmath.mpf("153.24"), mpmath.mpf("26.3") - mpmath.mpf("0.01"),
                                                            mpmath.mpf("-66.8") + mpmath.mpf("0.02"))
        assert abs(mpmath.mpf(d["horizontal"]["a"]["x0"]) - h[0]) < mpmath.mpf(10) ** -30
        assert abs(mpmath.mpf(d["horizontal"]["a"]["y0"]) - h[1]) < mpmath.mpf(10) ** -30
    status, out, _ = cli(capsys, "project", "--input", str(f), "--steps", "--lang", "ru")
    assert status == 0 and "x − x0 = −f·X*/Z*" in out and "a3 = 0,0348" in out


def test_rotation_steps_compose_and_return_the_angles(capsys):
    status, out, err = cli(capsys, "rotation", "--convention", "lecture-first-system", "--angles", "2°", "-1°30'", "100°",
                           "--unit", "dms", "--steps")
    assert status == 0, err
    assert "M = M_α · M_ω · M_κ" in out
    assert "ω = arcsin(−b3)" in out and "α = atan2(a3, c3)" in out
    assert "= 100°00'00.00\"" in out and "= -1°30'00.00\"" in out


def test_catalogues_have_the_same_messages():
    ru, en = catalogue._load("ru"), catalogue._load("en")
    assert set(ru) == set(en)
    for k in en:   # the same placeholders in both languages
        assert set(re.findall(r"{(\w+)}", ru[k])) == set(re.findall(r"{(\w+)}", en[k])), k


# --- figures -----------------------------------------------------------------------------

def test_figure_of_image_357_draws_the_named_elements(capsys, tmp_path):
    pytest.importorskip("matplotlib")
    from eo_reference.figures import GIDS_TACHEOMETER

    svg = tmp_path / "357.svg"
    status, out, err = cli(capsys, "solve", "tacheometer", "--input", EXAMPLE_357, "--figure", str(svg), "--lang", "ru")
    assert status == 0, err
    text = svg.read_text()
    ids = set(re.findall(r'<g id="([^"]+)"', text))
    wanted = set(GIDS_TACHEOMETER) | {f"control-{p}" for p in ("100", "104", "105", "201", "205")} | \
        {f"residual-{p}" for p in ("100", "104", "105", "201", "205")}
    assert wanted <= ids, wanted - ids
    assert "плоскость фасада" in text


def test_resection_figure_draws_residual_vectors(capsys, tmp_path):
    pytest.importorskip("matplotlib")
    from eo_reference import casefile, figures

    svg = tmp_path / "r.svg"
    status, out, err = cli(capsys, "resect", "--input", AERIAL, "--figure", str(svg), "--json")
    assert status == 0, err
    data = json.loads(out)
    assert data["figure"]["path"] == str(svg)
    ids = set(re.findall(r'<g id="([^"]+)"', svg.read_text()))
    assert {f"image-residual-{i}" for i in "123456"} <= ids
    png = tmp_path / "r.png"
    figures.resection_figure(casefile.resection_case(casefile.read_json(AERIAL)), data, png)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_figure_needs_a_known_suffix(capsys, tmp_path):
    status, _, err = cli(capsys, "solve", "tacheometer", "--input", EXAMPLE_357, "--figure", str(tmp_path / "figure.tiff"))
    assert status == 2 and "usage" in err


# --- exercise ----------------------------------------------------------------------------

@pytest.fixture(scope="module")
def sheets(tmp_path_factory):
    out = tmp_path_factory.mktemp("sheets")
    assert main(["exercise", "--topic", "all", "--seed", "11", "--lang", "ru", "--out", str(out)]) == 0
    return out


def _solve_json(capsys, *argv):
    status, out, err = cli(capsys, *argv, "--json")
    assert status == 0, err
    return json.loads(out)


def test_every_topic_has_a_sheet_and_a_key(sheets):
    for t in exercise.TOPICS:
        sheet = (sheets / f"{t}-v1-sheet.md").read_text()
        key = (sheets / f"{t}-v1-key.md").read_text()
        assert "…" in sheet and "…" not in key.split("Найти:")[1]
        assert not re.search(r"= -?\d+\.\d", key), "decimal points in a Russian key"


def test_solving_each_problem_with_the_commands_gives_the_key(sheets, capsys):
    for t in exercise.TOPICS:
        key = json.loads((sheets / f"{t}-v1-key.json").read_text())
        for p in key["problems"]:
            ex = p["exact"]
            if p["kind"] == "tacheometer":
                d = _solve_json(capsys, "solve", "tacheometer", "--input", str(sheets / p["file"]))["exact"]
                assert d["plane"]["A"] == ex["A"] and d["nadir"]["X"] == ex["X_N"] and d["distance"] == ex["l"]
                if "alpha" in ex:
                    assert d["alpha"]["deg"] == ex["alpha"] and d["quarter"] == ex["quarter"]
            elif p["kind"] == "projection":
                d = _solve_json(capsys, "project", "--input", str(sheets / p["file"]))
                for pid, xy in d["image"].items():
                    assert xy["x"] == ex[f"x_{pid}"] and xy["y"] == ex[f"y_{pid}"]
                for pid, P in d["object"].items():
                    assert P["X"] == ex[f"X_{pid}"] and P["Y"] == ex[f"Y_{pid}"]
            elif p["kind"] == "resection":
                d = _solve_json(capsys, "resect", "--input", str(sheets / p["file"]), "--method", p["method"])
                assert d["position"]["X"] == ex["X_S"] and d["angles"]["kappa"]["deg"] == ex["kappa"]
            elif p["kind"] == "rotation-angles":
                d = _solve_json(capsys, "rotation", "--convention", "lecture-first-system", "--angles", *p["case"]["angles"],
                                "--unit", "dms")
                assert d["matrix"] == ex["matrix"]
            elif p["kind"] == "rotation-matrix":
                d = _solve_json(capsys, "rotation", "--convention", "lecture-first-system", "--matrix", *p["case"]["matrix"],
                                "--tolerance", "1e-8")
                assert all(d["angles"][n]["deg"] == ex[n] for n in ("alpha", "omega", "kappa"))
            elif p["kind"] == "direction":
                from eo_reference.angles import direction_from_increments

                with working_precision(60):
                    dX, dY = (mpmath.mpf(parse_decimal(p["case"][k]).numerator) / parse_decimal(p["case"][k]).denominator
                              for k in ("dX", "dY"))
                    d = direction_from_increments(dX, dY)
                    assert d.quarter == ex["quarter"]
                    assert abs(d.direction * 180 / mpmath.pi - mpmath.mpf(ex["direction"])) < mpmath.mpf(10) ** -40
            elif p["kind"] == "dms":
                d = _solve_json(capsys, "rotation", "--convention", "sxyz", "--angles", p["case"]["angle"], "0°", "0°", "--unit", "dms")
                assert d["angles"]["ai"]["deg"] == ex["deg"]


def test_variants_differ_and_seeds_reproduce():
    a, b = exercise.generate("tacheometer", 3, 1), exercise.generate("tacheometer", 3, 2)
    assert a["problems"][0]["case"] != b["problems"][0]["case"]
    assert exercise.generate("tacheometer", 3, 1) == a
    pts = [[Fraction(v) for v in q["xyz"]] for q in a["problems"][0]["case"]["control_points"]]
    dist = min((p[0] ** 2 + p[1] ** 2) for p in pts)
    assert 9 ** 2 <= dist <= 76 ** 2   # façade 10–60 m away (points up to 15 m along it)


# --- check -------------------------------------------------------------------------------

def _answers(tmp_path, name, answers):
    f = tmp_path / name
    f.write_text(json.dumps({"problems": answers}, ensure_ascii=False))
    return str(f)


def _check(capsys, key, answers):
    status, out, err = cli(capsys, "check", "--key", str(key), "--answers", answers, "--json")
    assert status in (0, 1), out
    return status, json.loads(out)["results"]


def test_a_correct_rounded_answer_passes(sheets, capsys, tmp_path):
    key = json.loads((sheets / "tacheometer-v1-key.json").read_text())
    ans = {n: v.replace(".", ",") for n, v in key["problems"][0]["key"].items()}   # decimal commas
    status, res = _check(capsys, sheets / "tacheometer-v1-key.json", _answers(tmp_path, "good.json", {"1": ans}))
    assert status == 0 and res[0]["passed"]


def test_a_planted_quarter_error_is_found_at_gamma_Y(sheets, capsys, tmp_path):
    key = json.loads((sheets / "tacheometer-v1-key.json").read_text())
    p = key["problems"][0]
    from eo_reference.angles import format_dms, parse_dms

    ans = dict(p["key"])
    # another quarter's formula: the rhumb itself (or 180° + r where the quarter is I)
    ans["gamma_Y"] = format_dms(parse_dms(ans["rhumb"]) + (180 if ans["quarter"] == "I" else 0), 1)
    # the later steps computed from the wrong γ_Y (replayed: not marked wrong again)

    g = parse_dms(p["case"]["horizontal_angle"])
    gyv = (g - parse_dms(ans["gamma_Y"])) % 360
    ans["gamma_YV"] = format_dms(gyv, 1)
    ans["alpha"] = format_dms((gyv + parse_dms(p["case"]["calibration"]["d_alpha"])) % 360, 1)
    status, res = _check(capsys, sheets / "tacheometer-v1-key.json", _answers(tmp_path, "q.json", {"1": ans}))
    assert status == 1
    assert res[0]["first_wrong"] == "gamma_Y" and res[0]["cause"] == "cause.quarter"
    wrong = [r["name"] for r in res[0]["steps"] if not r["ok"]]
    assert wrong == ["gamma_Y"]


def test_a_planted_radian_for_degree_mixup_is_found_at_the_rhumb(sheets, capsys, tmp_path):
    key = json.loads((sheets / "tacheometer-v1-key.json").read_text())
    p = key["problems"][0]
    ans = {n: p["key"][n] for n in ("A", "B", "C", "D", "X_S", "Y_S", "Z_S", "l", "X_N", "Y_N", "Z_N", "dX", "dY")}
    with working_precision(30):
        r = mpmath.mpf(p["exact"]["rhumb"]) * mpmath.pi / 180
        ans["rhumb"] = mpmath.nstr(r, 8)                      # the calculator in radian mode, written as degrees
    status, res = _check(capsys, sheets / "tacheometer-v1-key.json", _answers(tmp_path, "r.json", {"1": ans}))
    assert status == 1 and res[0]["first_wrong"] == "rhumb" and res[0]["cause"] == "cause.rad_as_deg"


def test_a_planted_sign_error_of_f_is_found_at_x(sheets, capsys, tmp_path):
    key = json.loads((sheets / "collinearity-v1-key.json").read_text())
    p = key["problems"][0]
    pid = p["case"]["object_points"][0]["id"]
    ans = {n: p["key"][n] for n in p["ask"]}
    flip = lambda t: t[1:] if t.startswith("-") else "-" + t  # noqa: E731
    ans[f"x_{pid}"] = flip(ans[f"x_{pid}"])                 # x − x0 = +f·X*/Z* (x0 = 0)
    ans[f"y_{pid}"] = flip(ans[f"y_{pid}"])
    status, res = _check(capsys, sheets / "collinearity-v1-key.json", _answers(tmp_path, "f.json", {"1": ans}))
    assert status == 1 and res[0]["first_wrong"] == f"x_{pid}" and res[0]["cause"] == "cause.sign_f"


def test_a_transposed_matrix_and_degrees_for_radians_in_the_matrix(sheets, capsys, tmp_path):
    key = json.loads((sheets / "rotation-v1-key.json").read_text())
    p = key["problems"][0]
    ans = {n: p["key"][n] for n in p["ask"]}
    ans["a2"], ans["b1"] = ans["b1"], ans["a2"]
    status, res = _check(capsys, sheets / "rotation-v1-key.json", _answers(tmp_path, "t.json", {"1": ans}))
    assert status == 1 and res[0]["first_wrong"] == "a2" and res[0]["cause"] == "cause.transposed"


def test_check_refuses_bad_answers_files(sheets, capsys, tmp_path):
    status, _, err = cli(capsys, "check", "--key", str(sheets / "tacheometer-v1-key.json"),
                         "--answers", _answers(tmp_path, "x.json", {"1": {"alpha": "abc°"}}))
    assert status == 2 and "dms-syntax" in err
    status, _, err = cli(capsys, "check", "--key", str(sheets / "tacheometer-v1-key.json"),
                         "--answers", _answers(tmp_path, "y.json", {"9": {}}))
    assert status == 2 and "bad-case" in err


@pytest.mark.parametrize("variant, quarter", [(1, "IV"), (2, "I"), (3, "II"), (8, "III")])
def test_rounded_keys_pass_and_a_wrong_quarter_is_caught_in_every_quarter(tmp_path, capsys, variant, quarter):
    from eo_reference.angles import format_dms, parse_dms

    sheet = exercise.generate("tacheometer", 5, variant)
    key = tmp_path / "key.json"
    key.write_text(json.dumps(sheet, ensure_ascii=False))
    p = sheet["problems"][0]
    assert p["key"]["quarter"] == quarter
    status, res = _check(capsys, key, _answers(tmp_path, "ok.json", {"1": dict(p["key"])}))
    assert status == 0, res
    bad = {n: p["key"][n] for n in ("dX", "dY", "rhumb")}
    bad["gamma_Y"] = format_dms((parse_dms(p["key"]["gamma_Y"]) + 180) % 360, 1)   # 180° off
    status, res = _check(capsys, key, _answers(tmp_path, "bad.json", {"1": bad}))
    assert status == 1 and res[0]["first_wrong"] == "gamma_Y" and res[0]["cause"] == "cause.quarter"


def test_exercise_refuses_bad_requests(capsys, tmp_path):
    status, _, err = cli(capsys, "exercise", "--topic", "optics", "--seed", "1", "--out", str(tmp_path))
    assert status == 2 and "usage" in err
    (tmp_path / "a-file").write_text("")
    status, _, err = cli(capsys, "exercise", "--topic", "dms", "--seed", "1", "--out", str(tmp_path / "a-file"))
    assert status == 2 and "output-path" in err and "not a folder" in err
    status, _, err = cli(capsys, "exercise", "--topic", "dms", "--seed", "1", "--variants", "0", "--out", str(tmp_path))
    assert status == 2 and "out-of-range" in err


def test_exercise_json_format_and_english(capsys, tmp_path):
    status, out, err = cli(capsys, "exercise", "--topic", "rotation", "--seed", "2", "--format", "json", "--out", str(tmp_path))
    assert status == 0, err
    sheet = json.loads((tmp_path / "rotation-v1-sheet.json").read_text())
    key = json.loads((tmp_path / "rotation-v1-key.json").read_text())
    assert all("key" not in p and "exact" not in p for p in sheet["problems"])
    assert all(p["key"] and p["exact"] for p in key["problems"])


def test_an_unnormalised_normal_in_3_is_found_at_the_nadir(sheets, capsys, tmp_path):
    """The plane written with D = 1 is accepted as the same plane; (3) applied literally to it is not."""
    key = json.loads((sheets / "plane-v1-key.json").read_text())
    p = key["problems"][0]
    ex = {k: Fraction(p["exact"][k]) for k in p["exact"]}
    k = 1 / ex["D"]
    ans = {c: _dec(ex[c] * k, 10) for c in "ABCD"}
    ans.update({c: p["key"][c] for c in ("X_S", "Y_S", "Z_S", "l")})
    S = [ex["X_S"], ex["Y_S"], ex["Z_S"]]
    for i, c in enumerate("XYZ"):
        ans[f"{c}_N"] = _dec(S[i] - ex["ABC"[i]] * k * ex["l"], 4)        # X_N = X_S − A·l with A not a unit normal
    status, res = _check(capsys, sheets / "plane-v1-key.json", _answers(tmp_path, "n.json", {"1": ans}))
    assert status == 1 and res[0]["first_wrong"] == "X_N" and res[0]["cause"] == "cause.unnormalised"
    assert [r["ok"] for r in res[0]["steps"] if r["name"] in "ABCD"] == [True] * 4


def test_resection_answers_pass_against_the_key(sheets, capsys, tmp_path):
    key = json.loads((sheets / "resection-v1-key.json").read_text())
    answers = {p["id"]: {n: p["key"][n].replace(".", ",") for n in p["ask"]} for p in key["problems"]}
    status, res = _check(capsys, sheets / "resection-v1-key.json", _answers(tmp_path, "res.json", answers))
    assert status == 0 and all(r["passed"] for r in res)


def _dec(q, places):
    from eo_reference.precision import fraction_text

    return fraction_text(q, -places)


@pytest.mark.parametrize("name, lang", [("image-357.svg", "en"), ("image-357-ru.svg", "ru")])
def test_committed_figures_of_image_357_are_fresh(capsys, tmp_path, name, lang):
    """docs/figures (shown in REPORT.md) equal a fresh drawing, with the pinned matplotlib."""
    mpl = pytest.importorskip("matplotlib")
    pinned = re.search(r"^matplotlib==(\S+)", (ROOT / "constraints.txt").read_text(), re.M).group(1)
    if mpl.__version__ != pinned:
        pytest.skip(f"matplotlib {mpl.__version__}, the figures are drawn with {pinned}")
    fresh = tmp_path / name
    status, _, err = cli(capsys, "solve", "tacheometer", "--input", EXAMPLE_357, "--figure", str(fresh), "--lang", lang)
    assert status == 0, err
    assert fresh.read_bytes() == (ROOT / "docs" / "figures" / name).read_bytes(), \
        f"regenerate: eo-reference solve tacheometer --input examples/tacheometer-357.json --figure docs/figures/{name} --lang {lang}"


def test_degrees_given_for_radians_are_named(sheets, capsys, tmp_path):
    key = json.loads((sheets / "dms-v1-key.json").read_text())
    p = next(q for q in key["problems"] if q["kind"] == "dms")
    ans = {"deg": p["key"]["deg"].replace(".", ","), "rad": p["key"]["deg"]}
    status, res = _check(capsys, sheets / "dms-v1-key.json", _answers(tmp_path, "d.json", {p["id"]: ans}))
    assert status == 1 and res[0]["first_wrong"] == "rad" and res[0]["cause"] == "cause.deg_as_rad"


# --- the review's coursework findings (session 5) ------------------------------------------

def test_exercise_creates_a_missing_out_folder_with_its_parents(capsys, tmp_path):
    """Review finding 3: README's `exercise … --out sheets/` failed unless the folder existed."""
    out = tmp_path / "lab" / "sheets"
    status, _, err = cli(capsys, "exercise", "--topic", "dms", "--seed", "1", "--out", str(out) + "/")
    assert status == 0, err
    assert sorted((f.stem, f.suffix) for f in out.iterdir()) == [("dms-v1-key", ".json"), ("dms-v1-key", ".md"),
                                                                  ("dms-v1-sheet", ".md")]


@pytest.mark.parametrize("lang", ["ru", "en"])
def test_check_accepts_the_names_the_sheet_shows(sheets, capsys, tmp_path, lang):
    """Review finding 1: `check` refused r_(S−N), четверть, ΔX^(S−N) — the only names a student sees."""
    key = json.loads((sheets / "tacheometer-v1-key.json").read_text())
    p = key["problems"][0]
    cat = catalogue.Catalogue(lang)
    ans = {cat.sym(n): v for n, v in p["key"].items()}
    assert {"r_(S−N)", "ΔX^(S−N)", "γ_(Y−V)"} <= set(ans) and ("четверть" if lang == "ru" else "quarter") in ans
    ans["r_(S-N)"] = ans.pop("r_(S−N)")                 # typed with an ASCII hyphen
    status, res = _check(capsys, sheets / "tacheometer-v1-key.json", _answers(tmp_path, f"s-{lang}.json", {"1": ans}))
    assert status == 0 and res[0]["passed"] and len(res[0]["steps"]) == len(p["ask"])


def test_check_names_the_sheets_names_when_an_answer_name_is_unknown(sheets, capsys, tmp_path):
    status, _, err = cli(capsys, "check", "--key", str(sheets / "tacheometer-v1-key.json"), "--lang", "ru",
                         "--answers", _answers(tmp_path, "u.json", {"1": {"румб": "1°"}}))
    assert status == 2 and err.count("\n") == 1 and "bad-case" in err
    assert "румб not asked" in err and "r_(S−N), четверть, γ_Y" in err
    status, _, err = cli(capsys, "check", "--key", str(sheets / "tacheometer-v1-key.json"),
                         "--answers", _answers(tmp_path, "d.json", {"1": {"rhumb": "1°", "r_(S−N)": "1°"}}))
    assert status == 2 and "given twice" in err


def test_the_keys_solution_commands_run_as_printed(sheets, capsys):
    """Review finding 2: rotation and dms keys printed `--angles {angles}` and named case files never written."""
    import shlex

    for t in ("rotation", "dms"):
        key = json.loads((sheets / f"{t}-v1-key.json").read_text())
        md = (sheets / f"{t}-v1-key.md").read_text()
        for p in key["problems"]:
            assert "{" not in p["solve"] and "file" not in p, p["solve"]
            lang = " --lang ru" if "--steps" in p["solve"] else ""        # the sheets are Russian: so is the worked solution
            assert f"`{p['solve']}{lang}`" in md
            if p["kind"] == "direction":
                continue                                    # a Python call, with its values filled in
            argv = shlex.split(p["solve"])
            assert argv[0] == "eo-reference"
            d = _solve_json(capsys, *[a for a in argv[1:] if a != "--json"])
            ex = p["exact"]
            if p["kind"] == "rotation-angles":
                assert d["matrix"] == ex["matrix"]
            elif p["kind"] == "rotation-matrix":
                assert all(d["angles"][n]["deg"] == ex[n] for n in ("alpha", "omega", "kappa"))
            else:
                assert d["angles"]["ai"]["deg"] == ex["deg"] and d["angles"]["ai"]["rad"] == ex["rad"]
    for f in sheets.glob("*-key.json"):
        for p in json.loads(f.read_text())["problems"]:
            assert "file" not in p or (sheets / p["file"]).is_file()


def test_rotation_steps_in_russian_name_the_mapping_in_russian(capsys):
    """Review finding 18: the Russian heading said `(object ← image)`."""
    status, out, err = cli(capsys, "rotation", "--convention", "lecture-first-system", "--angles", "2°", "-1°30'", "100°",
                           "--unit", "dms", "--steps", "--lang", "ru")
    assert status == 0, err
    assert "←" in out and not re.search(r"(object|image|camera|body|fixed) ←|← (object|image|camera|body)", out)
    assert out.splitlines()[0] == "Матрица поворота, lecture-first-system (объект ← снимок)"


def test_check_in_russian_shows_dms_in_the_seeds_style(sheets, capsys, tmp_path):
    """Review finding 18: `check --lang ru` showed 194°04'12,80" where --steps shows 194°04'12",80."""
    status, out, _ = cli(capsys, "check", "--key", str(sheets / "tacheometer-v1-key.json"), "--lang", "ru",
                         "--answers", _answers(tmp_path, "w.json", {"1": {"r_(S−N)": "1°", "γ_Y": "2°"}}))
    assert status == 1
    shown = re.findall(r"\d+°\d\d'\d\d[^ )]*", out)
    assert len(shown) == 2 and all(re.fullmatch(r"\d+°\d\d'\d\d\",\d+", v) for v in shown), shown


def test_tacheometer_figure_labels_do_not_collide(monkeypatch, tmp_path):
    """Review finding 18: the legend covered the κ text, `X_Y, м` showed literal underscores, and the
    station's label was drawn over S (S lies a few cm from the station) and the Y axis's under the N marker."""
    pytest.importorskip("matplotlib")
    from eo_reference import casefile, figures

    drawn = []
    monkeypatch.setattr(figures, "_save", lambda fig, path: drawn.append(fig))
    figures.tacheometer_figure(casefile.tacheometer_case(casefile.read_json(EXAMPLE_357)), tmp_path / "f.svg", "ru")
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig = drawn[0]
    canvas = FigureCanvasAgg(fig)                        # pyplot closed it: draw on a fresh Agg canvas
    canvas.draw()
    renderer = canvas.get_renderer()
    texts = [t for ax in fig.axes for t in ax.texts + [ax.xaxis.label, ax.yaxis.label]]
    for t in texts:                                      # an underscore only as mathtext, inside $…$
        assert "_" not in re.sub(r"\$[^$]*\$", "", t.get_text()), t.get_text()
    plan, _, camera = fig.axes
    kappa = next(t for t in camera.texts if t.get_text().startswith("κ ="))
    box = lambda a: a.get_window_extent(renderer)  # noqa: E731
    assert not box(camera.get_legend()).overlaps(box(kappa))
    label = {t.get_text(): t for t in plan.texts}
    assert not box(label["S"]).overlaps(box(label["станция I"]))
    N = next(c for c in plan.collections if c.get_gid() == "N")
    at_N = plan.transData.transform(N.get_offsets()[0])
    assert not box(label[" Y"]).padded(4).contains(*at_N)      # the Y axis runs on past N (marker radius ~3 px)


def test_every_topics_sheet_names_lead_back_to_the_keys_names(sheets):
    """Review finding 1, every topic: each name a sheet shows (either language) is accepted and means its own answer."""
    from eo_reference import check

    for t in exercise.TOPICS:
        for p in json.loads((sheets / f"{t}-v1-key.json").read_text())["problems"]:
            names = check.answer_names(p)
            for lang in ("ru", "en"):
                cat = catalogue.Catalogue(lang)
                assert {names[check._plain(cat.sym(n))] for n in p["ask"]} == set(p["ask"])
