"""`audit --matrix-expr`: printed matrices of the seeds fed as text, and a correct matrix from another source."""

from __future__ import annotations

import json

import pytest

pytest.importorskip("sympy")

from eo_reference.audit_expr import audit_matrix_expr  # noqa: E402
from eo_reference.errors import EOError  # noqa: E402

# the seeds' printed matrices, as their text reads (lecture Q2)
A_ALPHA_FIRST = "[[cos(a), 0, sin(a)], [0, 1, 0], [-sin(a), 0, cos(a)]]"
A_ALPHA_SECOND = "[[cos(a), 0, -sin(a)], [0, 1, 0], [sin(a), 0, cos(a)]]"
PI_ALPHA = "[[cos(a), sin(a), 0], [sin(a), -cos(a), 0], [0, 0, 1]]"
AIJ = ("[[cos(a)*cos(k), -cos(a)*sin(k), sin(a)],"
       " [sin(w)*sin(a)*cos(k) + cos(w)*sin(k), -sin(w)*sin(a)*sin(k) + cos(w)*cos(k), -sin(w)*cos(a)],"
       " [-cos(w)*sin(a)*cos(k) + sin(w)*sin(k), cos(w)*sin(a)*sin(k) + sin(w)*cos(k), cos(w)*cos(a)]]")


def test_first_printed_a_alpha_is_r_y():
    r = audit_matrix_expr(A_ALPHA_FIRST, "a")
    assert r["orthogonal"] and r["det_is_1"] and [p["product"] for p in r["products"]] == ["R_Y(a)", "(R_Y(−a))ᵀ"]


def test_second_printed_a_alpha_is_the_opposite_sense():
    r = audit_matrix_expr(A_ALPHA_SECOND, "a")
    assert "R_Y(−a)" in [p["product"] for p in r["products"]]


def test_pi_alpha_is_a_reflection_with_its_correction():
    r = audit_matrix_expr(PI_ALPHA, "a")
    assert r["verdict"].startswith("improper") and not r["products"]
    assert any(c["correction"] == "negate row 2" for c in r["corrections"])


def test_aij_list_is_the_xyz_product_and_names_the_profiles():
    r = audit_matrix_expr(AIJ, "a,w,k")
    products = [p["product"] for p in r["products"]]
    assert "R_X(w)·R_Y(a)·R_Z(k)" in products
    names = r["products"][0]["registry"]
    assert "pix4d-opk(w, a, k)" in names and not any(n.startswith("lecture-first-system(a, w, k)") for n in names)


def test_correct_matrix_from_another_source_is_named():
    # Wolf & Dewitt's M (image ← object) for omega, phi, kappa, as printed in their appendix C
    wolf = ("[[cos(p)*cos(k), cos(o)*sin(k) + sin(o)*sin(p)*cos(k), sin(o)*sin(k) - cos(o)*sin(p)*cos(k)],"
            " [-cos(p)*sin(k), cos(o)*cos(k) - sin(o)*sin(p)*sin(k), sin(o)*cos(k) + cos(o)*sin(p)*sin(k)],"
            " [sin(p), -sin(o)*cos(p), cos(o)*cos(p)]]")
    r = audit_matrix_expr(wolf, "o,p,k")
    assert "wolf-opk(o, p, k)" in r["products"][0]["registry"]


def test_a_lost_minus_is_found():
    lost = "[[cos(a), 0, sin(a)], [0, 1, 0], [sin(a), 0, cos(a)]]"
    r = audit_matrix_expr(lost, "a")
    assert not r["products"] and any("negate entry (3,1)" in c["correction"] for c in r["corrections"])


def test_bad_text_is_refused():
    with pytest.raises(EOError) as e:
        audit_matrix_expr("[[1, 2], [3, 4]]", "a")
    assert e.value.code == "bad-case"
    with pytest.raises(EOError) as e:
        audit_matrix_expr("[[cos(b), 0, 0], [0, 1, 0], [0, 0, 1]]", "a")
    assert e.value.code == "bad-case"
    with pytest.raises(EOError) as e:
        audit_matrix_expr("__import__('os')", "a")
    assert e.value.code == "bad-case"


def test_cli_matrix_expr_json(capsys):
    from eo_reference.cli import main
    assert main(["audit", "--matrix-expr", A_ALPHA_FIRST, "--angles", "a", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["products"]


def test_missing_sympy_is_a_clear_refusal(monkeypatch):
    import builtins
    real = builtins.__import__

    def no_sympy(name, *args, **kwargs):
        if name == "sympy" or name.startswith("sympy."):
            raise ImportError("no sympy")
        return real(name, *args, **kwargs)
    monkeypatch.setattr(builtins, "__import__", no_sympy)
    with pytest.raises(EOError) as e:
        audit_matrix_expr(A_ALPHA_FIRST, "a")
    assert e.value.code == "missing-extra"
