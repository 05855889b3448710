"""The audit: verdicts from the fixed vocabulary, and the key findings confirmed numerically here."""

from __future__ import annotations

import json

import mpmath
import pytest
from mpmath import mp

from eo_reference import rotation
from eo_reference.audit import AUDIT, VERDICTS
from eo_reference._generated import collinearity as C
from eo_reference.precision import working_precision

from .conftest import run_cli

BY_REF = {e["ref"]: e for e in AUDIT}


def test_every_entry_has_the_contracted_fields_and_a_known_verdict():
    assert len(BY_REF) == len(AUDIT) >= 35
    for e in AUDIT:
        assert set(e) == {"ref", "printed", "derived", "verdict", "correction", "detail", "basis"}
        assert e["basis"] == "computed" or e["basis"].startswith("reader's judgement: ")
        assert e["verdict"] in VERDICTS
        if e["verdict"] not in ("holds",):
            assert e["detail"]


@pytest.mark.parametrize("ref", ["lecture.Q2.Pi_alpha", "lecture.Q2.Pi_omega", "lecture.Q2.Pi_kappa"])
def test_printed_pi_matrices_are_reflections(ref):
    """Independent route: the determinant of the printed Π matrix at a numeric angle."""
    assert BY_REF[ref]["verdict"] == "improper rotation (det −1)"
    t = mpmath.mpf("0.37")
    c, s = mpmath.cos(t), mpmath.sin(t)
    printed = {"lecture.Q2.Pi_alpha": [[c, s, 0], [s, -c, 0], [0, 0, 1]],
               "lecture.Q2.Pi_omega": [[1, 0, 0], [0, c, s], [0, s, -c]],
               "lecture.Q2.Pi_kappa": [[c, 0, s], [0, 1, 0], [s, 0, -c]]}[ref]
    assert abs(mpmath.det(mpmath.matrix(printed)) + 1) < mpmath.mpf(10) ** -14


def test_lecture_inverse_collinearity_has_lost_its_minus():
    """The printed x − x0 = f·(…)/(…) against the generated forward collinearity: opposite sign."""
    assert BY_REF["lecture.Q5.inverse"]["verdict"] == "sign error"
    with working_precision(40):
        ang = [mpmath.mpf("0.02"), mpmath.mpf("-0.01"), mpmath.mpf("0.5")]
        A = rotation.matrix_from_angles("lecture-first-system", ang)
        S, P, f = [0, 0, 1000], [120, -80, 0], mpmath.mpf(150)
        d = [P[i] - S[i] for i in range(3)]
        printed_x = f * sum(A[i][0] * d[i] for i in range(3)) / sum(A[i][2] * d[i] for i in range(3))
        x, _ = C.image_from_object_lecture_first_system(*S, *ang, f, 0, 0, *P)
        assert abs(printed_x + x) < mpmath.mpf(10) ** -30 and abs(x) > 1


def test_aij_list_is_omega_first():
    """a11…a33 evaluated here equal R_X(ω)·R_Y(α)·R_Z(κ), not the lecture's A."""
    assert BY_REF["lecture.Q2.aij_list"]["verdict"] == "different rotation order"
    assert "rxyz(ω, α, κ)" in BY_REF["lecture.Q2.aij_list"]["detail"]
    with working_precision(40):
        al, om, ka = mpmath.mpf("0.3"), mpmath.mpf("0.2"), mpmath.mpf("-0.6")
        c, s = mpmath.cos, mpmath.sin
        a21 = s(om) * s(al) * c(ka) + c(om) * s(ka)
        R = rotation.matrix_from_angles("rxyz", [om, al, ka])
        A = rotation.matrix_from_angles("lecture-first-system", [al, om, ka])
        assert abs(R[1][0] - a21) < mpmath.mpf(10) ** -35 and abs(A[1][0] - a21) > mpmath.mpf("0.01")


def test_paper_findings_agree_with_the_replay():
    assert BY_REF["paper.Table7.gamma_YV"]["verdict"] == "arithmetic error"
    assert BY_REF["paper.(1)"]["verdict"] == "incorrect claim"
    assert BY_REF["paper.(3)"]["verdict"] == "holds under a condition"


def test_second_order_bound_is_respected_numerically():
    """At the edge of the stated range, the true truncation error is below the proved bound."""
    e = BY_REF["lecture.Q4.second_order"]
    bound = mpmath.mpf(e["detail"].split("at most ")[1].split(" ")[0])
    with working_precision(40):
        h = 3 * mp.pi / 180
        al, om, ka = h, -h, h
        A = rotation.matrix_from_angles("lecture-first-system", [al, om, ka])
        approx = [[1 - al**2 / 2 - ka**2 / 2, -ka + al * om, al], [ka, 1 - om**2 / 2 - ka**2 / 2, -om],
                  [-al + om * ka, al * ka + om, 1 - al**2 / 2 - om**2 / 2]]
        worst = max(abs(A[i][j] - approx[i][j]) for i in range(3) for j in range(3))
        assert 0 < worst <= bound


def test_cli_audit_json():
    r = run_cli("audit", "--json")
    d = json.loads(r.stdout)
    assert [e["ref"] for e in d] == [e["ref"] for e in AUDIT]
    assert run_cli("audit").returncode == 0


def test_the_three_missed_slips_are_found():
    assert BY_REF["lecture.Q9.reference_9_2"]["verdict"] == "typo" and "(9.1)" in BY_REF["lecture.Q9.reference_9_2"]["correction"]
    assert BY_REF["lecture.Q5.caption_OM"]["verdict"] == "typo" and "relative to O" in BY_REF["lecture.Q5.caption_OM"]["correction"]
    assert BY_REF["paper.Table6.caption"]["verdict"] == "incorrect claim" and "ν^357" in BY_REF["paper.Table6.caption"]["correction"]


def test_printings_are_counted_and_the_aij_list_is_not_the_second_system():
    assert "Printed three times" in BY_REF["lecture.Q2.A_alpha_omega"]["detail"]
    d = BY_REF["lecture.Q2.aij_list"]["detail"]
    assert "not the lecture's second system" in d and "order of the second system" not in d


def test_reader_judgements_are_few_and_give_their_reason():
    from eo_reference.audit import judgements
    refs = {e["ref"] for e in judgements()}
    assert refs == {"paper.(5)", "paper.(6)", "paper.(8)"}


def test_the_human_table_prints_every_correction_whole():
    out = run_cli("audit")
    assert out.returncode == 0
    for e in AUDIT:
        assert e["correction"] in out.stdout, e["ref"]
