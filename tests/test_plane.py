"""The façade plane: orthogonal fit properties, degenerate inputs, (2) and (3)."""

from __future__ import annotations

import mpmath
import pytest
from hypothesis import given, strategies as st
from mpmath import mp

from eo_reference import plane
from eo_reference.errors import EOError
from eo_reference.precision import working_precision

coord = st.integers(-50_000, 50_000).map(lambda k: mpmath.mpf(k) / 1000)


def _points(draw_pts):
    return [[mpmath.mpf(x) for x in p] for p in draw_pts]


@st.composite
def point_sets(draw):
    """5–8 points near a random plane (so the fit is well conditioned), in metres."""
    n = draw(st.integers(5, 8))
    a, b = draw(st.integers(-3000, 3000)), draw(st.integers(-3000, 3000))
    pts = []
    anchors = [(-20000, -20000), (20000, -20000), (0, 20000)]   # a spread triangle: never collinear
    for i in range(n):
        jx, jz = draw(st.integers(-5000, 5000)), draw(st.integers(-5000, 5000))
        if i < 3:
            x, z = anchors[i][0] + jx, anchors[i][1] + jz
        else:
            x, z = 4 * jx, 4 * jz
        noise = draw(st.integers(-10, 10))
        pts.append((x, (a * x + b * z) // 1000 + noise - 25000, z))
    return pts


def _fit(pts, method="orthogonal"):
    return plane.fit_plane([[mpmath.mpf(c) / 1000 for c in p] for p in pts], method)


@given(point_sets(), st.randoms(use_true_random=False))
def test_orthogonal_fit_is_invariant_under_point_order(pts, rnd):
    with working_precision(50):
        p1 = _fit(pts)
        shuffled = list(pts)
        rnd.shuffle(shuffled)
        p2 = _fit(shuffled)
        for a, b in zip(p1.coefficients, p2.coefficients):
            assert abs(a - b) < mpmath.mpf(10) ** -40


@given(point_sets(), st.integers(0, 359), st.integers(-90, 90), st.tuples(coord, coord, coord))
def test_orthogonal_fit_is_equivariant_under_rigid_motion(pts, yaw, pitch, shift):
    """Move the points rigidly: the normal turns with them, residuals are unchanged."""
    with working_precision(50):
        P = [[mpmath.mpf(c) / 1000 for c in p] for p in pts]
        y, t = yaw * mp.pi / 180, pitch * mp.pi / 180
        Rz = mpmath.matrix([[mpmath.cos(y), -mpmath.sin(y), 0], [mpmath.sin(y), mpmath.cos(y), 0], [0, 0, 1]])
        Rx = mpmath.matrix([[1, 0, 0], [0, mpmath.cos(t), -mpmath.sin(t)], [0, mpmath.sin(t), mpmath.cos(t)]])
        R = Rz * Rx
        moved = [[mpmath.fsum(R[i, j] * p[j] for j in range(3)) + shift[i] for i in range(3)] for p in P]
        before, after = plane.fit_plane(P), plane.fit_plane(moved)
        n = [mpmath.fsum(R[i, j] * before.coefficients[j] for j in range(3)) for i in range(3)]
        m = after.coefficients[:3]
        sign = 1 if mpmath.fsum(a * b for a, b in zip(n, m)) > 0 else -1
        assert max(abs(sign * a - b) for a, b in zip(n, m)) < mpmath.mpf(10) ** -35
        r1 = plane.residuals(before.coefficients, P)
        r2 = plane.residuals(after.coefficients, moved)
        assert max(abs(sign * a - b) for a, b in zip(r1, r2)) < mpmath.mpf(10) ** -35


@given(point_sets())
def test_orthogonal_fit_minimises_perpendicular_squares(pts):
    """No other method's plane has a smaller sum of squared perpendicular distances."""
    with working_precision(50):
        P = [[mpmath.mpf(c) / 1000 for c in p] for p in pts]
        best = mpmath.fsum(r * r for r in plane.residuals(plane.fit_plane(P).coefficients, P))
        for method in plane.ALTERNATIVE_METHODS:
            try:
                other = plane.fit_plane(P, method)
            except (ZeroDivisionError, EOError):
                continue
            assert best <= mpmath.fsum(r * r for r in plane.residuals(other.coefficients, P)) * (1 + mpmath.mpf(10) ** -30)


def test_sign_rule_puts_the_reference_point_on_the_positive_side():
    with working_precision(40):
        P = [[mpmath.mpf(x) for x in p] for p in ((0, 0, 0), (1, 0, 0), (0, 1, 0))]
        for z in (5, -5):
            p = plane.fit_plane(P, towards=[0, 0, z])
            assert plane.signed_distance(p.coefficients, [0, 0, z]) == abs(z)


@pytest.mark.parametrize("pts,code", [
    ([(0, 0, 0), (1, 1, 1)], "too-few-points"),
    ([(1, 2, 3)] * 4, "degenerate-plane"),
    ([(0, 0, 0), (1, 1, 1), (2, 2, 2), (-3, -3, -3)], "degenerate-plane"),
    ([("0.1", "0.2", "0.3"), ("0.2", "0.4", "0.6"), ("0.3", "0.6", "0.9")], "degenerate-plane"),
])
def test_degenerate_point_sets_are_refused(pts, code):
    with working_precision(50), pytest.raises(EOError) as e:
        plane.fit_plane([[mpmath.mpf(x) for x in p] for p in pts])
    assert e.value.code == code


def test_paper_formula_3_needs_a_unit_normal():
    """(3) with a non-unit (A, B, C) misses the plane: the reason the exact chain normalises."""
    with working_precision(40):
        coeffs = [mpmath.mpf(2), mpmath.mpf(0), mpmath.mpf(0), mpmath.mpf(-2)]   # the plane X = 1
        N = plane.foot_paper(coeffs, [mpmath.mpf(3), 0, 0])
        assert N[0] == -1   # paper (3) literally; the true foot is X = 1


def test_numpy_candidates_rank_test_does_not_depend_on_the_lapack_build():
    """The float64 candidate refuses points collinear up to float64 rounding — whatever noise the LAPACK kernels leave
    in the scatter matrix's small eigenvalues (~1e-17 relative for [0,0,0], [1,1,1], [2,2,2] with numpy 2.4) — and
    keeps the thinnest plane of the golden data (s1/s0 ≈ 3e-7)."""
    np = pytest.importorskip("numpy")
    from eo_reference.candidates.numpy_f64.families import Refusal, fit_plane

    towards = np.array([0.0, 0.0, 1.0])
    lines = [np.array([[0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [2.0, 2.0, 2.0]]),
             np.array([[t * 0.1, t * 0.2 + 1e-17, t * 0.3] for t in range(7)]) + 1234.5]
    for pts in lines:
        with pytest.raises(Refusal):
            fit_plane(pts, towards)
    thin = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 3e-7, 0.0], [3.0, 0.0, 1e-3]])
    n, _ = fit_plane(thin, towards)
    assert abs(np.linalg.norm(n) - 1) < 1e-15
