"""The resection's normal-equations evaluator (rotation once per iteration, reduced design rows summed in
integers) and Newton's step: confirmed by independent routes — the generated per-point Jacobian, central
differences of the gradient, the slow Gauss–Newton fixed point — and the iteration counts on noisy data."""

from __future__ import annotations

import random
from fractions import Fraction

import mpmath
import pytest

from eo_reference import resection
from eo_reference.precision import to_mpf, working_precision

from .test_resection_warm import _noisy_case

CONVENTIONS = ("lecture-first-system", "wolf-opk", "photo-theodolite")


def _random_case(conv: str, interior: bool, weighted: bool, n: int = 7, seed: int = 3) -> resection.ResectionCase:
    rng = random.Random(seed)
    pts = []
    for k in range(n):
        img = (Fraction(rng.randint(-80000, 80000), 1000), Fraction(rng.randint(-80000, 80000), 1000))
        obj = (Fraction(rng.randint(-500, 500)), Fraction(rng.randint(-500, 500)), Fraction(rng.randint(0, 100)))
        pts.append(resection.ControlPoint(str(k), img, obj, Fraction(rng.randint(1, 9), 4) if weighted else Fraction(1)))
    return resection.ResectionCase(conv, Fraction(150), Fraction(1, 10), Fraction(-1, 5), pts, interior=interior)


def _random_pose(conv: str, interior: bool, seed: int) -> list:
    rng = random.Random(seed)
    p = [mpmath.mpf(rng.randint(-50, 50)), mpmath.mpf(rng.randint(-50, 50)), mpmath.mpf(1500)]
    if conv == "photo-theodolite":           # camera in front of the façade, looking along +Y
        p = [mpmath.mpf(rng.randint(-50, 50)), mpmath.mpf(-1500), mpmath.mpf(20)]
    p += [mpmath.mpf(rng.randint(-300, 300)) / 1000 for _ in range(3)]
    if interior:
        p += [mpmath.mpf(151), mpmath.mpf(1) / 10, mpmath.mpf(-1) / 5]
    return p


def _by_generated_jacobian(prob, p):
    """N, g, vᵀPv by the lecture's sums over the generated 2×12 Jacobian and forward form, per point."""
    u = prob.u
    f, x0, y0 = prob.interior(p)
    N, g, vtpv = mpmath.matrix(u, u), mpmath.matrix(u, 1), mpmath.mpf(0)
    for (x, y), P, w in zip(prob.obs, prob.P, prob.w):
        cx, cy = prob.forward(*p[:6], f, x0, y0, *P)
        J = prob.jacobian(*p[:6], f, x0, y0, *P)
        for row, v in ((J[0], x - cx), (J[1], y - cy)):
            for i in range(u):
                g[i] += w * row[i] * v
                for j in range(u):
                    N[i, j] += w * row[i] * row[j]
            vtpv += w * v * v
    return N, g, vtpv


def _rel(a, b):
    return abs(a - b) / (1 + abs(b))


@pytest.mark.parametrize("conv", CONVENTIONS)
@pytest.mark.parametrize("interior,weighted", [(False, False), (True, True)])
def test_normal_equations_and_hessian_by_independent_routes(conv, interior, weighted):
    case = _random_case(conv, interior, weighted)
    with working_precision(80):
        prob = resection._Problem(case)
        p = _random_pose(conv, interior, seed=len(conv))
        u = prob.u
        N, g, vtpv, H = prob.normal(p, newton=True)
        Nref, gref, vref = _by_generated_jacobian(prob, p)
        tol = mpmath.mpf(10) ** -70
        assert all(_rel(N[i, j], Nref[i, j]) <= tol for i in range(u) for j in range(u))
        assert all(_rel(g[i], gref[i]) <= tol for i in range(u))
        assert abs(vtpv - vref) <= tol * vref
        assert N == N.T and H == H.T
        # H = ∇²(vᵀPv/2) = −∂g/∂p: central differences of the (Gauss–Newton) gradient, error O(h²)
        h = mpmath.mpf(10) ** -25
        for j in range(u):
            up, down = list(p), list(p)
            up[j] += h
            down[j] -= h
            gu, gd = prob.normal(up)[1], prob.normal(down)[1]
            for i in range(u):
                assert _rel(-(gu[i] - gd[i]) / (2 * h), H[i, j]) <= mpmath.mpf(10) ** -40
        assert max(abs(x) for x in N - H) > mpmath.mpf(10) ** -10     # the second-order term is not nothing here


def test_residuals_of_project_are_those_of_the_generated_forward_form():
    case = _random_case("wolf-opk", False, False)
    with working_precision(60):
        prob = resection._Problem(case)
        p = _random_pose("wolf-opk", False, seed=1)
        f, x0, y0 = prob.interior(p)
        for (vx, vy), (x, y), P in zip(prob.residuals(p), prob.obs, prob.P):
            cx, cy = prob.forward(*p[:6], f, x0, y0, *P)
            assert _rel(vx, x - cx) <= mpmath.mpf(10) ** -50 and _rel(vy, y - cy) <= mpmath.mpf(10) ** -50
        res = []
        prob.sums(p, residuals=res)
        assert res == prob.residuals(p)          # the same operations: σ0 and the published residuals agree


def test_newton_converges_in_few_iterations_on_noisy_data_to_the_gauss_newton_fixed_point():
    """Both certification runs on noisy data take at most 6 iterations; the pose is the least-squares
    optimum: the gradient AᵀPv vanishes at 120 digits, and the Gauss–Newton iteration without any
    second-order term (linear convergence) continued from it does not move it."""
    case = _noisy_case(n=12, seed=7)
    with working_precision(60):
        low = resection.solve(case)
    assert int(low["iterations"].value) <= 6
    with working_precision(120):
        high = resection.solve(case, "gauss-newton", low[resection.POSE_KEY].value)
        assert int(high["iterations"].value) <= 6
        prob = resection._Problem(case)
        p = [to_mpf(v) for v in high[resection.POSE_KEY].value]
        N, g, _, H = prob.normal(p, newton=True)
        scale = max(abs(N[i, i]) for i in range(6)) * (1 + max(abs(x) for x in p))
        assert max(abs(x) for x in g) <= mpmath.mpf(10) ** -105 * scale
        assert resection._cholesky_solve([[H[i, j] for j in range(6)] for i in range(6)], list(g)) is not None  # a minimum
        q, it, _, ok = resection.gauss_newton(prob, p, newton=False)
        assert ok and max(abs(a - b) for a, b in zip(p, q)) <= mpmath.mpf(10) ** -100 * (1 + max(abs(x) for x in p))
        assert abs(high["sigma0"] - low["sigma0"]) <= mpmath.mpf(10) ** -55 * high["sigma0"]


def test_cholesky_solve_refuses_an_indefinite_matrix():
    with working_precision(30):
        A = [[mpmath.mpf(2), mpmath.mpf(1)], [mpmath.mpf(1), mpmath.mpf(2)]]
        x = resection._cholesky_solve(A, [mpmath.mpf(3), mpmath.mpf(3)])
        assert abs(x[0] - 1) < mpmath.mpf(10) ** -25 and abs(x[1] - 1) < mpmath.mpf(10) ** -25
        assert resection._cholesky_solve([[mpmath.mpf(1), mpmath.mpf(2)], [mpmath.mpf(2), mpmath.mpf(1)]],
                                         [mpmath.mpf(1), mpmath.mpf(1)]) is None


@pytest.mark.slow
def test_resect_at_ten_thousand_digits_answers(tmp_path):
    """The worked example at --digits 10000 (the largest allowed): converged, every position digit certified."""
    import json

    from eo_reference.resources import example_path

    from .conftest import run_cli

    r = run_cli("resect", "--input", str(example_path("resection-aerial.json")), "--digits", "10000", "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["converged"] is True and out["position"]["X"].startswith("1000.0000000")
    assert len(out["position"]["X"].replace(".", "").lstrip("0")) >= 9990
