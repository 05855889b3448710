"""Separate determination (lecture Q9) at O(n): the per-point sums of resection.q9_normal are the
literal sums over all n(n−1)/2 pairs of (9.1), and the solve reaches the pair loop's centre.

The independent route is the literal pair loop, written here from the generated pair residual
``q9_residual`` (its own SymPy gradient), not from the per-point form under test."""

from __future__ import annotations

import itertools
import random
from fractions import Fraction

import mpmath
import pytest

from eo_reference import resection
from eo_reference._generated import collinearity as C
from eo_reference._generated import resection as closed
from eo_reference.precision import to_mpf, working_precision

DIG = 60


def pair_loop(P, rays, S):
    """N = Σ ∇F·∇Fᵀ, g = −Σ F·∇F over every pair a < b, term by term."""
    N = [[mpmath.mpf(0)] * 3 for _ in range(3)]
    g = [mpmath.mpf(0)] * 3
    for a, b in itertools.combinations(range(len(P)), 2):
        cos_img = mpmath.fsum(x * y for x, y in zip(rays[a], rays[b]))
        F, *grad = closed.q9_residual(*S, *P[a], *P[b], cos_img)
        for i in range(3):
            g[i] -= grad[i] * F
            for k in range(3):
                N[i][k] += grad[i] * grad[k]
    return N, g


def _unit(v):
    L = mpmath.sqrt(mpmath.fsum(c * c for c in v))
    return [c / L for c in v]


def _gap(A, B):
    """Largest |A − B| relative to the largest |B| (matrices or vectors)."""
    flat = lambda M: [x for row in M for x in row] if isinstance(M[0], list) else list(M)  # noqa: E731
    a, b = flat(A), flat(B)
    return max(abs(x - y) for x, y in zip(a, b)) / max(abs(y) for y in b)


def per_point_mpf(P, rays, S):
    """q9_normal's per-point sums as mpf expressions (its libmp calls must give these numbers bit for bit)."""
    R3 = range(3)
    dot = lambda a, b: mpmath.fsum(x * y for x, y in zip(a, b))  # noqa: E731
    U, M = ([[mpmath.mpf(0)] * 3 for _ in R3] for _ in "UM")
    T = [[[mpmath.mpf(0)] * 3 for _ in R3] for _ in R3]
    per_point = []
    for A, r in zip(P, rays):
        q = closed.q9_point(*S, *A)
        u, J = q[:3], (q[3:6], q[6:9], q[9:12])
        for i, j in itertools.product(R3, R3):
            U[i][j] += u[i] * u[j]
            M[i][j] += u[i] * r[j]
            for l in R3:
                T[i][j][l] += J[i][j] * u[l]
        per_point.append((u, J, r))
    N = [[mpmath.mpf(0)] * 3 for _ in R3]
    g = [mpmath.mpf(0)] * 3
    for u, J, r in per_point:
        w = [dot(M[i], r) - dot(U[i], u) for i in R3]
        JU = [[dot(J[i], [U[k][j] for k in R3]) for j in R3] for i in R3]
        for i in R3:
            g[i] += dot(J[i], w)
            for k in range(i, 3):
                N[i][k] += dot(JU[i], J[k])
    for i in R3:
        for k in range(i, 3):
            N[i][k] += mpmath.fsum(T[i][j][l] * T[k][l][j] for j in R3 for l in R3)
            N[k][i] = N[i][k]
    return N, g


@pytest.mark.parametrize("dps", [30, 60])
def test_per_point_sums_on_raw_values_are_the_mpf_expressions_bit_for_bit(dps):
    rnd = random.Random(dps)
    for n in (3, 4, 9, 20):
        with working_precision(dps):
            P = [[to_mpf(Fraction(rnd.randint(-10**9, 10**9), 7 * 10**6)) for _ in range(3)] for _ in range(n)]
            rays = [_unit([to_mpf(Fraction(rnd.randint(-1000, 1000), 997)) for _ in range(3)]) for _ in range(n)]
            S = [to_mpf(Fraction(rnd.randint(-10**7, 10**7), 3 * 10**5)) for _ in range(3)]
            (N0, g0), (N1, g1) = per_point_mpf(P, rays, S), resection.q9_normal(P, rays, S)
        assert [[x._mpf_ for x in row] for row in N1] == [[x._mpf_ for x in row] for row in N0]
        assert [x._mpf_ for x in g1] == [x._mpf_ for x in g0]


@pytest.mark.parametrize("seed,n", [(0, 4), (1, 7), (2, 15), pytest.param(3, 40, marks=pytest.mark.slow)])
def test_per_point_sums_equal_the_pair_loop(seed, n):
    rnd = random.Random(seed)
    with working_precision(DIG):
        P = [[to_mpf(Fraction(rnd.randint(-10**6, 10**6), 1000)) for _ in range(3)] for _ in range(n)]
        rays = [_unit([to_mpf(Fraction(rnd.randint(-1000, 1000), 1000)) for _ in range(2)] + [mpmath.mpf(-1)])
                for _ in range(n)]
        S = [to_mpf(Fraction(rnd.randint(-10**5, 10**5), 100)) for _ in range(2)] + [mpmath.mpf(2500)]
        N0, g0 = pair_loop(P, rays, S)
        N1, g1 = resection.q9_normal(P, rays, S)
        assert _gap(N1, N0) < mpmath.mpf(10) ** -(DIG - 5)
        assert _gap(g1, g0) < mpmath.mpf(10) ** -(DIG - 5)


def _aerial(n: int, noise: bool, seed: int) -> resection.ResectionCase:
    """An aerial photo (lecture-first-system, f = 153.24) of n points, images to 1e-9 mm (± noise)."""
    rnd = random.Random(seed)
    S, ang = [1000, 2000, 1500], [mpmath.radians(2), mpmath.radians(-1.5), mpmath.radians(100)]
    pts = []
    with working_precision(DIG):
        for i in range(n):
            obj = (Fraction(rnd.randint(300, 1700)), Fraction(rnd.randint(1300, 2700)), Fraction(rnd.randint(0, 150)))
            x, y = C.image_from_object_lecture_first_system(*S, *ang, mpmath.mpf("153.24"), 0, 0, *map(to_mpf, obj))
            img = tuple(Fraction(int(mpmath.nint(v * 10**9)), 10**9)
                        + (Fraction(rnd.randint(-3000, 3000), 10**6) if noise else 0) for v in (x, y))
            pts.append(resection.ControlPoint(str(i + 1), img, obj))
    return resection.ResectionCase("lecture-first-system", Fraction("153.24"), Fraction(0), Fraction(0), pts)


@pytest.mark.parametrize("n,noise", [(6, True), (9, False), pytest.param(12, True, marks=pytest.mark.slow)])
def test_separate_solve_reaches_the_pair_loop_centre(n, noise):
    case = _aerial(n, noise, seed=n)
    with working_precision(DIG):
        out = resection.solve(case, "separate", full=False)
        fast = [out["position"][k] for k in "XYZ"]
        prob = resection._Problem(case)
        rays = prob.bearings()
        S = list(fast)
        for _ in range(3):      # the literal pair loop's Gauss–Newton, from the O(n) answer: it must not move
            N, g = pair_loop(prob.P, rays, S)
            delta = mpmath.lu_solve(mpmath.matrix(N), mpmath.matrix(g))
            S = [S[i] + delta[i] for i in range(3)]
        assert max(abs(a - b) for a, b in zip(S, fast)) < mpmath.mpf(10) ** -(DIG - 10) * 2000
        assert out["pairs"] == str(n * (n - 1) // 2)


def test_separate_limit_is_linear_sized_and_shrinks_like_gauss_newton():
    """O(n) sums: the limit is no longer that of n(n−1)/2 pairs (40 points); it shrinks with the digits as
    Gauss–Newton's does (work ~ digits² per operation)."""
    assert resection.max_points("separate") >= 25 * 40
    for digits in (60, 100, 200):
        sep = Fraction(resection.max_points("separate", digits), resection.max_points("separate"))
        gn = Fraction(resection.max_points("gauss-newton", digits), resection.max_points("gauss-newton"))
        assert abs(sep - gn) < Fraction(1, 100), digits
