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
from eo_reference.numbers import parse_decimal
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


def _from_roots(lead, roots) -> list:
    """The coefficients, highest degree first, of lead·∏(x − r) (real parts: the roots come in conjugate pairs)."""
    coeffs = [lead]
    for r in roots:
        coeffs = [a - r * b for a, b in zip(coeffs + [0], [0] + coeffs)]
    return [mpmath.re(c) for c in coeffs]


def test_deflated_roots_are_the_constructed_roots():
    """The search's quick roots (the integer real roots, the quadratic left by dividing two of them out) are
    the roots a quartic was built from — real ones and complex pairs, also pairs 10⁻⁷ from real (there
    mpmath's polyroots, which the search used before, is the less accurate: 5e-17 off in one such draw) —
    and None where they cannot be all of them (no real root; another degree)."""
    rng = random.Random(29)
    with mp.workdps(25):
        for trial in range(60):
            real = [mpmath.mpf(rng.randint(-4000, 4000)) / rng.choice([7, 100, 1000]) for _ in range(rng.choice([0, 2, 4]))]
            roots, lead = [mpmath.mpc(r) for r in real], mpmath.mpf(rng.randint(1, 9))
            while len(roots) < 4:         # the pair a ± ib, b > 0
                a, b = mpmath.mpf(rng.randint(-300, 300)) / 7, mpmath.mpf(rng.randint(1, 300)) / rng.choice([7, 10**6, 10**9])
                roots += [mpmath.mpc(a, b), mpmath.mpc(a, -b)]
            coeffs = _from_roots(lead, roots)
            ours = resection._deflated_roots(coeffs, resection._real_roots(coeffs))
            if not real:
                assert ours is None, trial
                continue
            assert ours is not None and len(ours) == 4, trial
            key = lambda z: (mpmath.re(z), mpmath.im(z))
            for a, b in zip(sorted(map(mpmath.mpc, ours), key=key), sorted(roots, key=key)):
                assert abs(a - b) <= mpmath.mpf(10) ** -15 * (1 + abs(b)), (trial, ours, roots)
        assert resection._deflated_roots([mpmath.mpf(1), 0, -1, 0], [mpmath.mpf(-1), 0, mpmath.mpf(1)]) is None  # a cubic


def test_quick_roots_are_refused_where_they_do_not_hold():
    """A quartic with one root 10²…10²⁴ times the others (Grunert's leading coefficient nearly 0: a camera near a
    triple's equal-angle surface): the integer real roots resolve the small ones in the large one's unit and the
    deflated pair inherits that, so the quick roots are taken only where each is a root to the working precision
    (_roots_hold) — and then every root the quartic was built from is among them; else polyroots decides.
    Found by review: without the check 167 of 270 such draws lost a real or near-real root."""
    rng = random.Random(1)
    taken = refused = 0
    with mp.workdps(25):
        for trial in range(300):
            big = mpmath.mpf(10) ** rng.randint(2, 24) * rng.choice([1, -1]) * (1 + mpmath.mpf(rng.random()))
            small = [mpmath.mpf(rng.randint(-5000, 5000)) / 1000 for _ in range(3)]
            kind = trial % 3
            if kind == 0:
                roots = [big] + small
            else:
                im = mpmath.mpf(10) ** -rng.randint(5, 12) if kind == 2 else abs(small[2]) + mpmath.mpf(1) / 10
                roots = [big, small[0], mpmath.mpc(small[1], im), mpmath.mpc(small[1], -im)]
            with mp.workdps(80):
                coeffs = _from_roots(mpmath.mpf(1) / abs(big) if trial % 2 else mpmath.mpf(1), roots)
            coeffs = [+c for c in coeffs]
            quick = resection._deflated_roots(coeffs, resection._real_roots(coeffs))
            if quick is None or not resection._roots_hold(coeffs, quick):
                refused += 1
                continue
            taken += 1
            # a near-double pair (kind 2) is a root of multiplicity ~2: resolved to ~√eps of it at the working precision
            tol = 10 * mpmath.sqrt(resection.ROOT_BACKWARD_ULPS * mp.eps) if kind == 2 else mpmath.mpf(10) ** -15
            for r in roots:
                assert min(abs(mpmath.mpc(z) - r) for z in quick) <= tol * (1 + abs(r)), (trial, roots, quick)
    assert taken and refused, (taken, refused)


@pytest.mark.parametrize("i,j,theta,eps", [(5, 2, 180, -12), (2, 5, 210, -13), (4, 2, 210, 13), (0, 1, 180, 12)])
def test_quick_poses_are_polyroots_poses_near_the_equal_angle_surface(i, j, theta, eps):
    """Error-free images of the worked example's camera; the first object point is the camera centre turned by θ
    about the axis through two other points and moved by 10^eps of X — the camera lies that near the triple's
    surface where Grunert's leading coefficient vanishes, so one root is ~10^|eps| times the others.  The quick
    roots must then give way to polyroots (_roots_hold): the triple's poses are polyroots' poses.  Found by review:
    without the check the true pose was lost or only 1e-4 near."""
    pts = [tuple(map(Fraction, xyz)) for _, xyz in examples.POINTS]
    with working_precision(80):
        S = [to_mpf(c) for c in examples.CENTRE]
        A, B = ([to_mpf(c) for c in pts[k]] for k in (i, j))
        k = [b - a for a, b in zip(A, B)]
        k = [c / mpmath.sqrt(mpmath.fsum(x * x for x in k)) for c in k]
        v = [p - a for p, a in zip(S, A)]
        kv, th = mpmath.fsum(x * y for x, y in zip(k, v)), mpmath.radians(theta)
        kxv = [k[1] * v[2] - k[2] * v[1], k[2] * v[0] - k[0] * v[2], k[0] * v[1] - k[1] * v[0]]
        P0 = [A[n] + v[n] * mpmath.cos(th) + kxv[n] * mpmath.sin(th) + k[n] * kv * (1 - mpmath.cos(th)) for n in range(3)]
        P0[0] *= 1 + mpmath.sign(eps) * mpmath.mpf(10) ** -abs(eps)
        objs = [tuple(Fraction(mpmath.nstr(c, 60)) for c in P0), pts[i], pts[j]] + [p for n, p in enumerate(pts) if n not in (i, j)][:3]
    case_pts = []
    with working_precision(60):
        for n, X in enumerate(objs):
            x, y = examples.image(tuple(to_mpf(c) for c in X))
            case_pts.append(resection.ControlPoint(str(n), (fraction_of(x), fraction_of(y)), X))
    case = resection.ResectionCase(examples.CONVENTION, examples.FOCAL, Fraction(0), Fraction(0), case_pts)
    with working_precision(50), mp.workdps(resection.START_DIGITS):
        _assert_quick_poses_are_polyroots_poses(resection._Problem(case), (0, 1, 2), mpmath.mpf(10) ** -15)


def test_a_collinear_start_triple_of_noisy_data_has_no_pose_and_no_error():
    """Four points, three of them collinear, noisy images: the search reaches the collinear triple, whose roots give
    no distances, and must not build its (zero-area) frame.  Found by review: ZeroDivisionError."""
    objs = [(1500, 2300, 100), (1300, 2200, 100), (1100, 2100, 100), (700, 1600, 120)]
    pts = []
    with working_precision(60):
        for k, X in enumerate(objs):
            x, y = examples.image(tuple(to_mpf(Fraction(c)) for c in X))
            img = (fraction_of(x) + Fraction(1, 2) * (k % 2), fraction_of(y) - Fraction(1, 2) * (k % 3))
            pts.append(resection.ControlPoint(str(k), img, tuple(map(Fraction, X))))
    case = resection.ResectionCase(examples.CONVENTION, examples.FOCAL, Fraction(0), Fraction(0), pts)
    out = resection.resect_certified(case, digits=30)
    with working_precision(60):        # the same least-squares pose by Gauss–Newton from the camera's true pose
        prob = resection._Problem(case)
        truth = [to_mpf(c) for c in examples.CENTRE] + [mpmath.radians(to_mpf(a)) for a in examples.ANGLES_DEG]
        p, _, _, ok = resection.gauss_newton(prob, truth)
        assert ok
        for axis, value in zip("XYZ", p[:3]):
            assert abs(parse_decimal(out["position"][axis]) - fraction_of(value)) <= Fraction(1, 10**25)


def _assert_quick_poses_are_polyroots_poses(prob, t, tol):
    """The triple's P3P poses from the quick roots and from polyroots alike (at the working precision of the call)."""
    quick = sorted(tuple(p) for p, _ in prob.p3p_poses(t, near_real=True, quick=True))
    slow = sorted(tuple(p) for p, _ in prob.p3p_poses(t, near_real=True))
    assert len(quick) == len(slow) > 0, t
    assert all(abs(a - b) <= tol * (1 + abs(b)) for q, s in zip(quick, slow) for a, b in zip(q, s)), t


def test_quick_roots_give_the_searched_poses_of_polyroots():
    """Every triple's P3P poses from the quick roots are polyroots' poses (noisy data, all triples searched)."""
    with working_precision(60):
        prob = resection._Problem(_noisy_case(8, seed=2))
        with mp.workdps(resection.START_DIGITS):
            for t in prob.triples():
                _assert_quick_poses_are_polyroots_poses(prob, t, mpmath.mpf(10) ** -18)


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
