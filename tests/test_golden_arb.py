"""The second engine: Arb balls (python-flint) certify the closed-form families' published digits."""

from __future__ import annotations

import hashlib
import json
import re
from decimal import Decimal, localcontext

import mpmath
import pytest

from eo_reference.golden import arb, cases, golden_dir, verify
from eo_reference.golden.families import UNITS, compute
from eo_reference.precision import working_precision

from .conftest import run_cli

pytest.importorskip("flint")


def test_every_numeric_field_records_its_certificate():
    """Every numeric field of every case of the full tier names its method (text fields are not numbers to certify)."""
    for family in UNITS:
        numeric = [k for k, u in UNITS[family].items() if u != "text"]
        for c in cases(family, "full"):
            if c["expected"] is None:
                assert c["certificates"] is None
                continue
            assert set(c["certificates"]) == set(numeric) & set(c["expected"]), c["id"]


@pytest.mark.parametrize("family", [f for f in arb.BALL_FAMILIES if f not in ("rotation", "convert")])
def test_closed_form_fields_are_ball_certified(family):
    for c in cases(family, "ci"):
        if c["expected"] is not None:
            assert set(c["certificates"].values()) == {"ball"}, c["id"]


def test_convert_is_ball_certified_except_where_no_ball_decides():
    """Every recorded convert field is `ball`, except the angles at gimbal lock and the quaternion or rotation vector
    of a half turn (w = 0: the sign rule needs the sign of a ball around 0), which keep `two-precision`."""
    undecided = 0
    for c in cases("convert", "ci"):
        if c["expected"] is None:
            continue
        rest = {k for k, m in c["certificates"].items() if m != "ball"}
        if rest:
            undecided += 1
            assert "boundary" in c["tags"], c["id"]
            assert rest in ({"angle1", "angle2", "angle3"}, {"q1", "q2", "q3", "q4"}, {"r1", "r2", "r3"}), (c["id"], rest)
            assert rest != {"angle1", "angle2", "angle3"} or c["expected"]["gimbal"], c["id"]
    assert 0 < undecided < 20


def _convert_case(source, target, rotation):
    return next(c for c in cases("convert", "ci") if c["inputs"]["from"] == source and c["inputs"]["to"] == target
                and c["inputs"]["rotation"] == rotation)


def test_convert_balls_decide_all_but_the_branch_fields():
    """Fresh Arb evaluations (not the recorded certificates) of three convert cases: a matrix source (the polar factor's
    series in balls) into a quaternion, a gimbal-locked Euler target and a half turn into a rotation vector."""
    drawn = next(c for c in cases("convert", "ci") if c["inputs"]["from"] == "pix4d-calibrated" and "generic" in c["tags"])
    pair = _convert_case("pix4d-calibrated", "colmap", ["0.36", "0.48", "-0.8", "-0.8", "0.6", "0", "0.48", "0.64", "0.6"])
    for c in (drawn, pair):
        assert set(arb.certificates("convert", c["inputs"], c["expected"]).values()) == {"ball"}, c["id"]
    locked = _convert_case("wolf-opk", "wolf-opk", ["20", "90", "35"])
    half = _convert_case("colmap", "opencv-rvec", ["0", "0.6", "0", "0.8"])
    for c, branch in ((locked, "angle"), (half, "r")):
        proved = arb.certificates("convert", c["inputs"], c["expected"])
        assert {k for k, m in proved.items() if m != "ball"} == {k for k in proved if k.startswith(branch)}, c["id"]
        assert arb.check_case("convert", c) is None


def test_polar_factor_ball_holds_the_svd_polar_factor():
    """The series ball of a drawn (rounded, not orthogonal) matrix contains the SVD polar factor mpmath computes at
    100 digits (another route: reference.rotation.nearest_rotation)."""
    from fractions import Fraction

    from eo_reference import rotation
    from eo_reference.numbers import parse_decimal

    c = next(c for c in cases("convert", "ci") if c["inputs"]["from"] == "pix4d-calibrated" and "generic" in c["tags"])
    q = [parse_decimal(t) for t in c["inputs"]["rotation"]]
    rows = [q[0:3], q[3:6], q[6:9]]
    assert any(sum(r[k] * r[k] for k in range(3)) != 1 for r in rows)         # not orthogonal: the series is used
    balls = arb._polar(rows)
    with mpmath.workdps(100):
        R, _ = rotation.nearest_rotation([[mpmath.mpf(v.numerator) / v.denominator for v in r] for r in rows],
                                         mpmath.mpf(Fraction(1, 10**6).numerator) / 10**6)
        for i in range(3):
            for j in range(3):
                assert balls[i][j].rad() < arb._b("1e-100")
                assert balls[i][j].overlaps(arb._b(mpmath.nstr(R[i][j], 100)) + arb._ctx().arb(0, arb._b("1e-99")))


def test_rotation_angles_to_matrix_is_ball_certified():
    for c in cases("rotation", "ci"):
        if c["expected"] is not None and c["inputs"]["mode"] == "angles-to-matrix":
            assert set(c["certificates"].values()) == {"ball"}, c["id"]


def test_rotation_inverse_outside_gimbal_lock_is_krawczyk_certified():
    for c in cases("rotation", "ci"):
        if c["expected"] is not None and c["inputs"]["mode"] == "matrix-to-angles" and not c["expected"]["gimbal"]:
            assert set(c["certificates"].values()) == {"krawczyk"}, c["id"]


@pytest.mark.parametrize("family", ["plane", "resection", "separate"])
def test_least_squares_optima_are_enclosed(family):
    """The Krawczyk test proves the optimum for the generic cases (named near-degenerate ones may keep two-precision)."""
    generic = [c for c in cases(family, "ci") if "generic" in c["tags"]]
    assert generic
    for c in generic:
        certs = dict(c["certificates"])
        if family == "plane" and len(c["inputs"]["points"]) == 3:
            # three points fit exactly: the residual 0 is published to 1e-117, below the box's 1e-90 width
            certs.pop("max_abs_residual")
        assert set(certs.values()) == {"krawczyk"}, (c["id"], c["certificates"])


def test_tacheometer_chain_is_enclosed():
    """Balls for S, ν, ω, κ and the façade plane's Krawczyk box for the rest: every numeric field of a generic case
    proved (a direction on an axis is a discrete decision balls cannot make, so those cases are not asked here)."""
    from eo_reference.golden import krawczyk
    generic = [c for c in cases("tacheometer", "ci") if "generic" in c["tags"] and c["expected"] is not None][:12]
    assert generic
    for c in generic:
        proved = krawczyk.tacheometer(c["inputs"], c["expected"])
        assert set(proved) == set(c["expected"]) - {"quarter"}, (c["id"], proved)
        assert {proved[k] for k in ("X_S", "nu", "omega", "kappa")} == {"ball"}
        assert {proved[k] for k in ("X_N", "distance", "rhumb", "gamma_YV", "alpha")} == {"krawczyk"}


def test_krawczyk_refuses_a_pose_that_is_not_the_optimum():
    """Move the published X_S of a resection by two units of its last place: the enclosure of the true
    optimum (still proved) lies outside that digit string's interval, so X_S alone loses its certificate."""
    from eo_reference.golden import krawczyk
    c = next(c for c in cases("resection", "smoke") if "generic" in c["tags"])
    text = c["expected"]["X_S"]
    with localcontext() as ctx:
        ctx.prec = 100
        d = Decimal(text)
        moved = f"{(d + 2 * Decimal(1).scaleb(d.as_tuple().exponent)):f}"
    proved = krawczyk.krawczyk_certified("resection", c["inputs"], dict(c["expected"], X_S=moved))
    assert "X_S" not in proved and proved.get("Y_S") == "krawczyk" and proved.get("Z_S") == "krawczyk"


def test_arb_engine_proves_a_named_and_a_drawn_case_of_every_family():
    """The fast twin of the tier runs below (slow): the checker of `golden verify --engine arb` on the first named
    and the first drawn case of each family that expect values (every recorded ball/krawczyk proved again)."""
    for family in UNITS:
        smoke = [c for c in cases(family, "smoke") if c["expected"] is not None]
        named = next(c for c in smoke if c["provenance"].get("generator") == "named")
        drawn = next(c for c in smoke if c["provenance"].get("generator") != "named")
        for c in (named, drawn):
            assert arb.check_case(family, c) is None


@pytest.mark.slow
def test_arb_engine_verifies_the_ci_tier():
    counts = verify.verify(None, "ci", 1, progress=False, engine="arb")
    assert all(n > 0 for n in counts.values())


def test_golden_verify_engine_arb_cli():
    r = run_cli("golden", "verify", "--engine", "arb", "--family", "nadir", "--tier", "smoke", "--no-progress")
    assert r.returncode == 0, r.stderr
    assert "cases verified" in r.stdout


@pytest.mark.slow
def test_arb_engine_verifies_the_full_tier():
    counts = verify.verify(None, "full", 2, progress=False, engine="arb")
    assert sum(counts.values()) > 0


def _away_by_one_unit(text: str, exact: mpmath.mpf) -> str:
    """``text`` with its last digit moved one unit away from the exact value (wrong in the last place)."""
    d = Decimal(text)
    unit = Decimal(1).scaleb(d.as_tuple().exponent)
    moved = d - unit if exact >= mpmath.mpf(text) else d + unit
    return f"{moved.quantize(unit):f}"


def _with_wrong_last_digit(tmp_path, family, field, tier):
    """A golden folder holding ``family`` with one generic case of ``tier`` wrong by one unit in the last place of
    ``field``, its manifest entry and set digest forged to match (so only recomputation can tell); (folder, the start of the message that must name it).
    For ``smoke`` the folder is a set generated to the smoke tier only (ten lines: the fast twin)."""
    from eo_reference.golden import TIERS
    from eo_reference.golden.distribution import summary
    from eo_reference.golden.manifest import set_digest

    g = tmp_path / "golden"
    g.mkdir()
    lines = (golden_dir() / f"{family}.jsonl").read_text(encoding="utf-8").splitlines()
    if tier == "smoke":
        lines = [l for l in lines if json.loads(l)["tier"] == "smoke"]
    k = next(i for i, l in enumerate(lines) if (c := json.loads(l))["expected"] and field in c["expected"]
             and "generic" in c["tags"] and c["tier"] == tier)
    case = json.loads(lines[k])
    with working_precision(80):
        exact = compute(family, case["inputs"])[field]
    with mpmath.workdps(80), localcontext() as ctx:
        ctx.prec = 100
        wrong = _away_by_one_unit(case["expected"][field], exact)
    assert wrong != case["expected"][field]
    case["expected"][field] = wrong
    lines[k] = json.dumps(case, sort_keys=True, ensure_ascii=False, separators=(",", ":"))
    if tier == "smoke":                     # the altered case first: the engines meet it before any costly solve
        lines.insert(0, lines.pop(k))
    body = ("\n".join(lines) + "\n").encode("utf-8")
    (g / f"{family}.jsonl").write_bytes(body)
    manifest = json.loads((golden_dir() / "MANIFEST.json").read_text(encoding="utf-8"))
    manifest["files"][family].update(sha256=hashlib.sha256(body).hexdigest(), bytes=len(body))   # a forged manifest
    if tier == "smoke":
        manifest["files"][family].update(tier="smoke", cases={t: len(lines) for t in TIERS},
                                         distribution=summary([json.loads(l) for l in lines]))
    manifest["digest"] = set_digest(manifest["files"])                                           # and set digest
    (g / "MANIFEST.json").write_text(json.dumps(manifest), encoding="utf-8")
    return g, f"{case['id']}: {field} = {wrong}"


WRONG_DIGIT = [("dms", "deg"), ("nadir", "distance"), ("direction", "rhumb"), ("jacobian", "dx_dangle1"), ("collinearity", "X"),
               ("rotation", "m12"), ("rotation", "angle1"), ("plane", "A"), ("tacheometer", "distance"),
               ("tacheometer", "alpha"), ("resection", "X_S"), ("separate", "X_S"),
               ("convert", "m23"), ("convert", "p2"), ("convert", "angle1"), ("convert", "q2"), ("convert", "r1")]


@pytest.mark.parametrize("family,field", [w for w in WRONG_DIGIT if w[0] != "separate"               # separate: slow tier
                                          and (w[0] != "convert" or w[1] == "angle1")])       # convert: one field here
def test_a_wrong_last_digit_is_caught_by_both_engines(tmp_path, family, field):
    """Fast twin (the smoke tier of the one family); the full-tier run is below, in the slow tier."""
    g, named = _with_wrong_last_digit(tmp_path, family, field, "smoke")
    for engine in ("mpmath", "arb"):
        with pytest.raises(verify.VerifyError, match=re.escape(named)):
            verify.verify([family], "smoke", 1, g, progress=False, engine=engine)


@pytest.mark.slow
@pytest.mark.parametrize("family,field", WRONG_DIGIT)
def test_a_wrong_last_digit_of_the_full_tier_is_caught_by_both_engines(tmp_path, family, field):
    tier = "ci" if family == "separate" else "full"
    g, named = _with_wrong_last_digit(tmp_path, family, field, tier)
    for engine in ("mpmath", "arb"):
        with pytest.raises(verify.VerifyError, match=re.escape(named)):
            verify.verify([family], "full", 1, g, progress=False, engine=engine)
