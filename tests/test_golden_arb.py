"""The second engine: Arb balls (python-flint) certify the closed-form families' published digits."""

from __future__ import annotations

import hashlib
import json
import shutil
from decimal import Decimal, localcontext

import mpmath
import pytest

from eo_reference.golden import arb, cases, golden_dir, verify
from eo_reference.golden.families import UNITS, compute
from eo_reference.precision import working_precision

from .conftest import run_cli

pytest.importorskip("flint")


def test_every_numeric_field_records_its_certificate():
    for family in UNITS:
        numeric = [k for k, u in UNITS[family].items() if u != "text"]
        for c in cases(family, "ci"):
            if c["expected"] is None:
                assert c["certificates"] is None
                continue
            assert set(c["certificates"]) == set(numeric) & set(c["expected"]), c["id"]


@pytest.mark.parametrize("family", [f for f in arb.BALL_FAMILIES if f != "rotation"])
def test_closed_form_fields_are_ball_certified(family):
    for c in cases(family, "ci"):
        if c["expected"] is not None:
            assert set(c["certificates"].values()) == {"ball"}, c["id"]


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


@pytest.mark.parametrize("family,field", [("nadir", "distance"), ("direction", "rhumb"), ("jacobian", "dx_dangle1"),
                                          ("plane", "A"), ("resection", "X_S")])
def test_a_wrong_last_digit_is_caught_by_both_engines(tmp_path, family, field):
    g = tmp_path / "golden"
    shutil.copytree(golden_dir(), g)
    p = g / f"{family}.jsonl"
    lines = p.read_text(encoding="utf-8").splitlines()
    k = next(i for i, l in enumerate(lines) if json.loads(l)["expected"] and "generic" in json.loads(l)["tags"])
    case = json.loads(lines[k])
    with working_precision(80):
        exact = compute(family, case["inputs"])[field]
    with mpmath.workdps(80), localcontext() as ctx:
        ctx.prec = 100
        wrong = _away_by_one_unit(case["expected"][field], exact)
    assert wrong != case["expected"][field]
    case["expected"][field] = wrong
    lines[k] = json.dumps(case, sort_keys=True, ensure_ascii=False, separators=(",", ":"))
    body = "\n".join(lines) + "\n"
    p.write_text(body, encoding="utf-8")
    manifest = json.loads((g / "MANIFEST.json").read_text(encoding="utf-8"))
    manifest["files"][family]["sha256"] = hashlib.sha256(body.encode("utf-8")).hexdigest()   # a forged manifest
    manifest["files"][family]["bytes"] = len(body.encode("utf-8"))
    from eo_reference.golden.manifest import set_digest
    manifest["digest"] = set_digest(manifest["files"])                                      # and set digest
    (g / "MANIFEST.json").write_text(json.dumps(manifest), encoding="utf-8")
    for engine in ("mpmath", "arb"):
        with pytest.raises(verify.VerifyError, match=case["id"]):
            verify.verify([family], "full", 1, g, progress=False, engine=engine)
