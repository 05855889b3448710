"""Image No. 357: every printed figure through the replay; the exact chain by independent routes."""

from __future__ import annotations

from fractions import Fraction

import mpmath
import pytest
from mpmath import mp

from eo_reference import paper, tacheometer
from eo_reference.angles import normalise, parse_dms
from eo_reference.numbers import parse_decimal
from eo_reference.precision import certify, fraction_of, to_mpf, working_precision

#: The two printed statements the paper's own figures do not support (see REPORT.md).
DIFFERS = {"paper text after Table 2", "paper Table 7 γ_(Y−V)"}


@pytest.fixture(scope="module")
def result():
    return paper.compute(50)


def test_every_printed_figure_is_replayed(result):
    refs = [r["ref"] for r in result["printed"]]
    assert len(refs) == len(set(refs)) == 24
    # Each table's figures are all there: 4 of Table 2, 3 + 3 of S, 3 of Table 4, 2 checks, 10 of Table 7.
    assert sum(r.startswith("paper Table 7") for r in refs) == 3 + 2 + 7


@pytest.mark.parametrize("ref", [r["ref"] for r in paper.compute(30)["printed"]])
def test_printed_figure_verdict(result, ref):
    row = next(r for r in result["printed"] if r["ref"] == ref)
    expected = "differs" if ref in DIFFERS else "reproduced"
    assert row["verdict"] == expected, row
    if expected == "reproduced" and "Table" in ref and "(" not in row["printed"]:
        printed = row["printed"]
        if "°" in printed:
            assert parse_dms(printed) == parse_dms(row["replayed"])
        else:
            assert parse_decimal(printed) == parse_decimal(row["replayed"])


def test_gamma_YV_slip_is_nine_thousandths_of_a_second(result):
    """Pins the finding: the printed 07.961" is 0.009" more than γ_357 − γ_Y of the printed figures."""
    row = next(r for r in result["printed"] if r["ref"] == "paper Table 7 γ_(Y−V)")
    # γ_357 − γ_Y of the printed figures, in exact seconds of arc, by hand: 868844.7 − 932436.748 + 1296000
    by_hand = Fraction("868844.7") - Fraction("932436.748") + 360 * 3600
    assert parse_dms(row["replayed"]) * 3600 == by_hand
    assert (parse_dms(row["printed"]) - parse_dms(row["replayed"])) * 3600 == Fraction(9, 1000)


def test_roughness_claim_fails_at_point_105(result):
    res = result["replay"]["chain"]["plane"]["residuals"]
    assert max(res, key=lambda k: abs(res[k].value)) == "105"
    assert Fraction(7, 1000) < abs(fraction_of(res["105"].value)) < Fraction(8, 1000)


def test_only_orthogonal_fit_reproduces_table_2(result):
    fits = result["replay"]["fits"]
    printed = {k: parse_decimal(v) for k, v in paper.TABLE_2}
    from eo_reference.precision import decimal_text
    reproducing = [m for m, f in fits.items()
                   if all(parse_decimal(decimal_text(f[k].value, -7 if k != "D" else -5)) == printed[k] for k in "ABCD")]
    assert reproducing == ["orthogonal"]


def test_exactly_one_offset_frame_reproduces_table_7_S(result):
    assert len(result["replay"]["frames"]) == 1
    assert "(+ΔX, +ΔY, +ΔZ)" in result["replay"]["frames"][0] and "(γ, ν)" in result["replay"]["frames"][0]


# --- exact chain, by independent routes ---------------------------------------------

def _exact(digits):
    return certify(lambda: tacheometer.solve(paper.case_357()), digits)


def test_gamma_Y_from_the_plane_normal_alone(result):
    """γ_Y is the direction of −(A, B) (the normal points from the façade to S): no nadir, no quarter rule."""
    ex = result["exact"]["chain"]
    with working_precision(60):
        A, B = ex["plane"]["A"].value, ex["plane"]["B"].value
        gamma_Y = normalise(mpmath.atan2(-B, -A))
        assert abs(gamma_Y - ex["gamma_Y"]["rad"].value) < mpmath.mpf(10) ** -45


def test_plane_normal_by_singular_value_decomposition(result):
    """A different algorithm (SVD of the centred points, not the scatter matrix's eigenvectors)."""
    ex = result["exact"]["chain"]["plane"]
    with working_precision(60):
        pts = [[to_mpf(parse_decimal(c)) for c in xyz] for _, xyz in paper.TABLE_1]
        c = [mpmath.fsum(p[i] for p in pts) / len(pts) for i in range(3)]
        M = mpmath.matrix([[p[i] - c[i] for i in range(3)] for p in pts])
        U, S, V = mpmath.svd_r(M)
        k = min(range(3), key=lambda i: S[i])
        n = [V[k, i] for i in range(3)]
        sign = 1 if n[1] * ex["B"].value > 0 else -1
        for i, key in enumerate("ABC"):
            assert abs(sign * n[i] - ex[key].value) < mpmath.mpf(10) ** -45
        D = -mpmath.fsum(sign * n[i] * c[i] for i in range(3))
        assert abs(D - ex["D"].value) < mpmath.mpf(10) ** -44


def test_nadir_lies_on_the_plane_and_S_minus_N_is_along_the_normal(result):
    ex = result["exact"]["chain"]
    with working_precision(100):
        n = [ex["plane"][k].value for k in "ABC"]
        N = [ex["nadir"][k].value for k in "XYZ"]
        S = [ex["camera_centre"][k].value for k in "XYZ"]
        on_plane = mpmath.fsum(a * b for a, b in zip(n, N)) + ex["plane"]["D"].value
        assert abs(on_plane) < mpmath.mpf(10) ** -45
        d = [s - x for s, x in zip(S, N)]
        cross = [d[1] * n[2] - d[2] * n[1], d[2] * n[0] - d[0] * n[2], d[0] * n[1] - d[1] * n[0]]
        assert max(abs(x) for x in cross) < mpmath.mpf(10) ** -45
        assert abs(mpmath.sqrt(mpmath.fsum(x * x for x in d)) - ex["distance"].value) < mpmath.mpf(10) ** -45


def test_camera_centre_by_direct_geometry(result):
    """S − I along the sight is ΔZ, its length is |offset|: written out here, not through generated code."""
    S = [result["exact"]["chain"]["camera_centre"][k].value for k in "XYZ"]
    with working_precision(80):
        g = to_mpf(parse_dms(paper.T6["gamma"])) * mp.pi / 180
        nu = (90 - to_mpf(parse_dms(paper.T6["theta"]))) * mp.pi / 180
        sight = [mpmath.cos(nu) * mpmath.cos(g), mpmath.cos(nu) * mpmath.sin(g), mpmath.sin(nu)]
        axis = [-mpmath.sin(g), mpmath.cos(g), 0]
        dX, dY, dZ = (to_mpf(parse_decimal(c)) for c in paper.TABLE_3)
        assert abs(mpmath.fsum(a * b for a, b in zip(S, sight)) - dZ) < mpmath.mpf(10) ** -45
        assert abs(mpmath.fsum(a * b for a, b in zip(S, axis)) - dY) < mpmath.mpf(10) ** -45
        assert abs(mpmath.fsum(a * a for a in S) - (dX * dX + dY * dY + dZ * dZ)) < mpmath.mpf(10) ** -45


def test_alpha_omega_kappa_by_exact_degree_arithmetic(result):
    """(5)–(8) redone in exact degrees from γ_Y: α = γ − γ_Y + Δα (mod 360), ω = 90° − θ − Δω, κ = Δκ."""
    ex = result["exact"]["chain"]
    gamma_Y = fraction_of(ex["gamma_Y"]["deg"].value)
    alpha = (parse_dms(paper.T6["gamma"]) - gamma_Y + parse_dms(paper.T5["d_alpha"])) % 360
    assert abs(alpha - fraction_of(ex["alpha"]["deg"].value)) < Fraction(1, 10**45)
    omega = 90 - parse_dms(paper.T6["theta"]) - parse_dms(paper.T5["d_omega"])
    assert abs(omega - fraction_of(ex["omega"]["deg"].value)) < Fraction(1, 10**45)
    assert abs(parse_dms(paper.T5["d_kappa"]) - fraction_of(ex["kappa"]["deg"].value)) < Fraction(1, 10**45)


def _leaves(obj, path=""):
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield from _leaves(v, f"{path}.{k}")
    elif hasattr(obj, "place"):
        yield path, obj


def test_results_agree_across_precisions_30_50_100():
    """Every certified value at 30 and 50 digits lies within one unit of its last place of the 100-digit value."""
    runs = {d: dict(_leaves(_exact(d))) for d in (30, 50, 100)}
    assert runs[30].keys() == runs[100].keys()
    for d in (30, 50):
        for path, c in runs[d].items():
            ref = fraction_of(runs[100][path].value)
            assert abs(parse_decimal(c.text) - ref) <= Fraction(10) ** c.place, (d, path)
            assert c.digits >= 30 or c.place <= -30, (d, path, c)


def test_rigid_model_equals_additive_for_a_horizontal_sight():
    """At ν = 0 the rigid camera's yaw-pitch-roll read-off is exactly Δα, −Δω, Δκ added to the readings."""
    import dataclasses
    from eo_reference.angles import ExactAngle
    case = dataclasses.replace(paper.case_357(), zenith_distance=ExactAngle(Fraction(90)))
    a = certify(lambda: tacheometer.solve(case), 40)
    r = certify(lambda: tacheometer.solve(dataclasses.replace(case, model="rigid")), 40)
    for k in ("alpha", "omega", "kappa"):
        assert abs(fraction_of(a[k]["deg"].value) - fraction_of(r[k]["deg"].value)) < Fraction(1, 10**35), k


def test_rigid_model_by_direct_composition(result):
    """The rigid optical axis written out here: R_Z(γ)·R_Y(−ν)·R_Z(Δα)·R_Y(Δω)·e_x, its elevation is ω."""
    rg = result["rigid"]
    with working_precision(60):
        g = to_mpf(parse_dms(paper.T6["gamma"])) * mp.pi / 180
        nu = (90 - to_mpf(parse_dms(paper.T6["theta"]))) * mp.pi / 180
        da = to_mpf(parse_dms(paper.T5["d_alpha"])) * mp.pi / 180
        dw = to_mpf(parse_dms(paper.T5["d_omega"])) * mp.pi / 180
        # direction in the telescope frame, then lift: sight t1, left t2, up t3
        local = [mpmath.cos(da) * mpmath.cos(dw), mpmath.sin(da) * mpmath.cos(dw), -mpmath.sin(dw)]
        t1 = [mpmath.cos(nu) * mpmath.cos(g), mpmath.cos(nu) * mpmath.sin(g), mpmath.sin(nu)]
        t2 = [-mpmath.sin(g), mpmath.cos(g), 0]
        t3 = [-mpmath.sin(nu) * mpmath.cos(g), -mpmath.sin(nu) * mpmath.sin(g), mpmath.cos(nu)]
        o = [local[0] * t1[i] + local[1] * t2[i] + local[2] * t3[i] for i in range(3)]
        omega = mpmath.asin(o[2])
        assert abs(omega - rg["omega"]["rad"].value) < mpmath.mpf(10) ** -45
        alpha = normalise(mpmath.atan2(o[1], o[0]) - rg["gamma_Y"]["rad"].value)
        assert abs(alpha - rg["alpha"]["rad"].value) < mpmath.mpf(10) ** -45
