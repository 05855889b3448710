"""The cost cuts of a small certified resection (issue 13: 6 points at 50 digits), each checked against the
route it replaces: the quartic's roots in integers against mpmath's polyroots, the error-free start found
through a fourth point against the general search, vᵀPv from the residuals against the normal equations'
sums, the statistics from the last correction's N against sums at the solution, and the certification's
second run (Gauss–Newton where the first run's residuals vanish) against a cold second run."""

from __future__ import annotations

import random
from fractions import Fraction

import mpmath
import pytest
from mpmath import mp

from eo_reference import examples, resection
from eo_reference.precision import fraction_of, to_mpf, working_precision

from .test_resection_warm import _cold, _noisy_case, _published


def _exact_case(n: int = 6, seed: int = 5, digits: int = 60, weighted: bool = False) -> resection.ResectionCase:
    """Images of the worked example's camera, exact to ``digits`` (error-free data)."""
    rng = random.Random(seed)
    pts = []
    with working_precision(digits):
        for k in range(n):
            X, Y, Z = (Fraction(1000 + rng.randint(-600, 600)), Fraction(2000 + rng.randint(-600, 600)),
                       Fraction(rng.randint(0, 120)))
            x, y = examples.image((to_mpf(X), to_mpf(Y), to_mpf(Z)))
            w = Fraction(rng.randint(1, 9), 4) if weighted else Fraction(1)
            pts.append(resection.ControlPoint(str(k), (fraction_of(x), fraction_of(y)), (X, Y, Z), w))
    return resection.ResectionCase(examples.CONVENTION, examples.FOCAL, Fraction(0), Fraction(0), pts)


def test_real_roots_in_integers_are_polyroots_real_roots():
    rng = random.Random(13)
    with mp.workdps(25):
        for trial in range(40):
            roots = sorted(mpmath.mpf(rng.randint(-4000, 4000)) / rng.choice([7, 100, 1000]) for _ in range(rng.choice([2, 4])))
            coeffs = [mpmath.mpf(1)]
            for r in roots:                               # ∏ (x − r), then two complex roots when only two are real
                coeffs = [a - r * b for a, b in zip(coeffs + [0], [0] + coeffs)]
            if len(roots) == 2:
                c = mpmath.mpf(rng.randint(1, 50))
                coeffs = [a + c * b for a, b in zip(coeffs + [0, 0], [0, 0] + coeffs)]
            if trial % 2:                                 # every coefficient moved: a polynomial of unknown roots
                coeffs = [rng.randint(1, 9) * c for c in coeffs]
            ours = resection._real_roots(coeffs)
            theirs = sorted(mpmath.re(z) for z in mpmath.polyroots(coeffs, maxsteps=200, extraprec=mp.prec)
                            if abs(mpmath.im(z)) <= mpmath.mpf(10) ** -12 * (1 + abs(z)))
            assert len(ours) == len(theirs), (trial, ours, theirs)
            scale = 1 + max((abs(r) for r in theirs), default=0)
            assert all(abs(a - b) <= mpmath.mpf(10) ** -20 * scale for a, b in zip(ours, theirs)), trial


def test_deflated_roots_are_the_constructed_roots():
    """The search's quick roots (the integer real roots, the quadratic left by dividing two of them out) are
    the roots a quartic was built from — real ones and complex pairs, also pairs 10⁻⁷ from real (there
    mpmath's polyroots, which the search used before, is the less accurate: 5e-17 off in one such draw) —
    and None where they cannot be all of them (no real root; another degree)."""
    rng = random.Random(29)
    with mp.workdps(25):
        for trial in range(60):
            real = [mpmath.mpf(rng.randint(-4000, 4000)) / rng.choice([7, 100, 1000]) for _ in range(rng.choice([0, 2, 4]))]
            roots = [mpmath.mpc(r) for r in real]
            coeffs = [mpmath.mpf(rng.randint(1, 9))]
            for r in real:
                coeffs = [a - r * b for a, b in zip(coeffs + [0], [0] + coeffs)]
            while len(coeffs) < 5:        # (x − a)² + b² with b > 0: the pair a ± ib
                a, b = mpmath.mpf(rng.randint(-300, 300)) / 7, mpmath.mpf(rng.randint(1, 300)) / rng.choice([7, 10**6, 10**9])
                roots += [mpmath.mpc(a, b), mpmath.mpc(a, -b)]
                coeffs = [c + (-2 * a) * d + (a * a + b * b) * e for c, d, e in
                          zip(coeffs + [0, 0], [0] + coeffs + [0], [0, 0] + coeffs)]
            ours = resection._deflated_roots(coeffs, resection._real_roots(coeffs))
            if not real:
                assert ours is None, trial
                continue
            assert ours is not None and len(ours) == 4, trial
            key = lambda z: (mpmath.re(z), mpmath.im(z))
            for a, b in zip(sorted(map(mpmath.mpc, ours), key=key), sorted(roots, key=key)):
                assert abs(a - b) <= mpmath.mpf(10) ** -15 * (1 + abs(b)), (trial, ours, roots)
        assert resection._deflated_roots([mpmath.mpf(1), 0, -1, 0], [mpmath.mpf(-1), 0, mpmath.mpf(1)]) is None  # a cubic


def test_quick_roots_give_the_searched_poses_of_polyroots(monkeypatch):
    """Every triple's P3P poses from the quick roots are polyroots' poses (noisy data, all triples searched)."""
    with working_precision(60):
        prob = resection._Problem(_noisy_case(8, seed=2))
        with mp.workdps(resection.START_DIGITS):
            for t in prob.triples():
                quick = sorted((tuple(p) for p, _ in prob.p3p_poses(t, near_real=True, quick=True)))
                slow = sorted((tuple(p) for p, _ in prob.p3p_poses(t, near_real=True)))
                assert len(quick) == len(slow) > 0, t
                assert all(abs(a - b) <= mpmath.mpf(10) ** -18 * (1 + abs(b)) for q, s in zip(quick, slow) for a, b in zip(q, s))


@pytest.mark.parametrize("n,weighted", [(4, False), (6, False), (9, True)])
def test_error_free_start_is_the_exact_root_refined(n, weighted):
    """Error-free data: the search's first start is its exact P3P root refined at the working precision (``exact_start``),
    the true pose to the working precision (the points were imaged from examples.POSE), and Gauss–Newton confirms it
    in one iteration."""
    case = _exact_case(n, seed=n, weighted=weighted)
    with working_precision(60):
        prob = resection._Problem(case)
        start = prob.closed_form_starts()[0]
        assert prob.exact_start is start
        truth = [to_mpf(c) for c in examples.CENTRE] + [mpmath.radians(to_mpf(a)) for a in examples.ANGLES_DEG]
        assert all(abs(a - b) <= mpmath.mpf(10) ** -50 * (1 + abs(b)) for a, b in zip(start, truth))
        p, it, _, ok = resection.gauss_newton(prob, start, newton=False)
        assert ok and it == 1
        assert prob.rms(p) <= mpmath.mpf(10) ** -55 * prob.extent()


def test_noisy_data_have_no_exact_start():
    with working_precision(60):
        prob = resection._Problem(_noisy_case(8, seed=2))
        prob.closed_form_starts()
        assert prob.exact_start is None


@pytest.mark.parametrize("weighted", [False, True])
def test_vtpv_of_the_residuals_is_that_of_the_normal_equations(weighted):
    case = _exact_case(7, seed=1, weighted=weighted) if not weighted else _noisy_case(7, seed=4)
    if weighted:
        case = resection.ResectionCase(case.convention, case.f, case.x0, case.y0,
                                       [resection.ControlPoint(p.id, p.image, p.object, Fraction(k + 1, 3))
                                        for k, p in enumerate(case.points)])
    with working_precision(60):
        prob = resection._Problem(case)
        p = prob.closed_form_starts()[0]
        res = []
        _, _, vtpv = prob.sums(p, residuals=res)
        assert prob.vtpv(res) == vtpv
        assert prob.project(p, M=prob.rotation(p).M)[0] == res    # the residuals _sums_of_last_step publishes


def test_statistics_from_the_last_correction_are_those_summed_at_the_solution(monkeypatch):
    case = _exact_case(6, seed=8)
    reused = resection.resect_certified(case)
    with working_precision(60):
        prob = resection._Problem(case)
        p = resection.solve(case)[resection.POSE_KEY].value
        assert resection._sums_of_last_step(prob, [to_mpf(v) for v in p]) is None    # no step taken on this problem
    calls = []
    original = resection._sums_of_last_step
    monkeypatch.setattr(resection, "_sums_of_last_step", lambda prob, p: calls.append(original(prob, p)) and None)
    summed = resection.resect_certified(case)
    assert any(c is not None for c in calls)          # the error-free run's statistics would have reused them
    assert _published(reused) == _published(summed)


def test_second_run_takes_gauss_newton_where_the_first_run_residuals_vanish():
    case = _exact_case(6, seed=9)
    carry: dict = {}
    with working_precision(60):
        low = resection.solve(case, carry=carry)
    assert carry["residuals_vanish"]
    noisy = _noisy_case(6)
    with working_precision(60):
        p = [to_mpf(v) for v in resection.solve(noisy)[resection.POSE_KEY].value]
        assert not resection._residuals_vanish(resection._Problem(noisy), p)
    assert low["iterations"].value == "1"
    assert _published(resection.resect_certified(case)) == _published(_cold(case, "gauss-newton"))


@pytest.mark.parametrize("exponent", [-40, 0, 33])
def test_eigenvalues_in_integers_at_any_scale_agree_with_eigsy(exponent):
    """symmetric.tridiagonal and the Laguerre iteration work in integers below a power-of-two bound of the
    entries: matrices far from unit size (a scatter in mm², a normal matrix in rad⁻²) keep their accuracy."""
    from eo_reference import symmetric

    rng = random.Random(exponent + 50)
    with mp.workdps(40):
        for n in (2, 3, 6):
            B = [[mpmath.mpf(rng.randint(-999, 999)) / 100 for _ in range(n)] for _ in range(n)]
            A = [[mpmath.fsum(B[k][i] * B[k][j] for k in range(n)) * mpmath.mpf(10) ** exponent for j in range(n)]
                 for i in range(n)]
            ev = sorted(mp.eigsy(mpmath.matrix(A), eigvals_only=True))
            lo, hi = symmetric.extreme_eigenvalues(A, semidefinite=True)
            assert abs(lo - ev[0]) <= 100 * mp.eps * ev[-1] and abs(hi - ev[-1]) <= 100 * mp.eps * ev[-1]
