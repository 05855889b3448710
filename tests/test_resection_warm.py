"""The certification's higher-precision run, started from the lower run's pose (with Newton's step where
Gauss–Newton converges only linearly), publishes exactly the digits of a cold start; normal() is the
lecture's sums; the second-order term is confirmed by an independent route."""

from __future__ import annotations

import random
from fractions import Fraction

import mpmath
import pytest

from eo_reference import casefile, resection
from eo_reference.golden import cases
from eo_reference.output import render
from eo_reference.precision import certify, fraction_of, to_mpf, working_precision


def _cold(case, method):
    """The certification as it was before warm starts: both runs from the closed-form start."""
    def compute():
        out = resection.solve(case, method)
        out.pop(resection.POSE_KEY, None)
        return out
    return render(certify(compute, 50, minimum=1))


def _published(out):
    keep = {k: out[k] for k in ("position", "angles", "rotation_matrix", "sigma0", "std", "residuals", "condition_number")}
    if isinstance(keep["std"], dict):
        keep["std"] = {k: (v["value"] if isinstance(v, dict) else v) for k, v in keep["std"].items()}
    return keep


@pytest.mark.parametrize("family,method", [("resection", "gauss-newton"), ("separate", "separate")])
def test_warm_certification_publishes_the_cold_digits(family, method):
    chosen = [c for c in cases(family, "smoke") if c["expected"] is not None][:2]
    assert chosen
    for c in chosen:
        case = casefile.resection_case(c["inputs"])
        warm = resection.resect_certified(case, method, 50)
        assert _published(warm) == _published(_cold(case, method)), c["id"]


def _noisy_case(n=12, seed=7):
    from eo_reference import examples

    rng = random.Random(seed)
    pts = []
    with working_precision(40):
        for k in range(n):
            X = Fraction(1000 + rng.randint(-600, 600))
            Y = Fraction(2000 + rng.randint(-600, 600))
            Z = Fraction(rng.randint(0, 120))
            x, y = examples.image((to_mpf(X), to_mpf(Y), to_mpf(Z)))
            noise = [Fraction(round(rng.gauss(0, 3000)), 10**6) for _ in range(2)]
            pts.append(resection.ControlPoint(str(k), (fraction_of(x) + noise[0], fraction_of(y) + noise[1]), (X, Y, Z)))
    return resection.ResectionCase(examples.CONVENTION, examples.FOCAL, Fraction(0), Fraction(0), pts)


def test_newton_from_the_lower_pose_reaches_the_cold_fixed_point_in_few_iterations():
    case = _noisy_case()
    with working_precision(60):
        low = resection.solve(case)
    with working_precision(120):
        cold = resection.solve(case)
        warm = resection.solve(case, "gauss-newton", low[resection.POSE_KEY].value)
        assert int(warm["iterations"].value) <= 6 < int(cold["iterations"].value)
        for k in "XYZ":
            assert abs(warm["position"][k] - cold["position"][k]) <= mpmath.mpf(10) ** -100
        assert abs(warm["sigma0"] - cold["sigma0"]) <= mpmath.mpf(10) ** -100 * cold["sigma0"]


def test_second_order_term_against_differences_of_the_gradient():
    """S = N − H: H by central differences of g = AᵀPv (an independent route from the derived second
    derivatives that second_order() uses)."""
    case = _noisy_case(n=8, seed=3)
    with working_precision(60):
        prob = resection._Problem(case)
        p = resection.gauss_newton(prob, prob.starts()[0])[0]
        p = [v + mpmath.mpf(10) ** -4 for v in p]          # off the solution: g ≠ 0
        N, _, _ = prob.normal(p)
        S = prob.second_order(p)
        h = mpmath.mpf(10) ** -20
        for j in range(6):
            up, down = list(p), list(p)
            up[j] += h * (1 + abs(p[j]))
            down[j] -= h * (1 + abs(p[j]))
            gu, gd = prob.normal(up)[1], prob.normal(down)[1]
            for i in range(6):
                # g = −∇(vᵀPv/2), so ∂g_i/∂p_j = −H_ij = S_ij − N_ij
                d = (gu[i] - gd[i]) / (2 * h * (1 + abs(p[j])))
                assert abs(d - (S[i, j] - N[i, j])) <= mpmath.mpf(10) ** -12 * (1 + abs(N[i, j]))


def test_normal_equals_the_matrix_product_of_the_jacobian():
    case = _noisy_case(n=6, seed=5)
    with working_precision(50):
        prob = resection._Problem(case)
        p = prob.starts()[0]
        N, g, vtpv = prob.normal(p)
        rows, v = [], []
        for (x, y), P in zip(prob.obs, prob.P):
            J = prob.jacobian(*p, prob.f, prob.x0, prob.y0, *P)
            cx, cy = prob.forward(*p, prob.f, prob.x0, prob.y0, *P)
            rows += [list(J[0][:6]), list(J[1][:6])]
            v += [x - cx, y - cy]
        A = mpmath.matrix(rows)
        Nref, gref = A.T * A, A.T * mpmath.matrix(v)
        for i in range(6):
            assert abs(g[i] - gref[i]) <= mpmath.mpf(10) ** -40 * (1 + abs(gref[i]))
            for j in range(6):
                assert abs(N[i, j] - Nref[i, j]) <= mpmath.mpf(10) ** -40 * (1 + abs(Nref[i, j]))
        assert abs(vtpv - mpmath.fsum(x * x for x in v)) <= mpmath.mpf(10) ** -40 * vtpv
