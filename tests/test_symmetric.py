"""reference/symmetric.py (the resection's covariance, condition number and geometry check on lists) against
mpmath's own routes (eigsy, LU inverse), and precision.decimal_text/_floor_log10 (integers on the mantissa)
against the exact Fraction route."""

from __future__ import annotations

import random
from fractions import Fraction

import mpmath
import pytest
from mpmath import mp

from eo_reference import precision, symmetric


def _spd(rng, n, cond_exp=None, shift=0):
    B = [[mpmath.mpf(rng.randint(-1000, 1000)) / 1000 for _ in range(n)] for _ in range(n)]
    A = [[mpmath.fsum(B[k][i] * B[k][j] for k in range(n)) for j in range(n)] for i in range(n)]
    for i in range(n):
        A[i][i] += (mpmath.mpf(10) ** -cond_exp if cond_exp is not None else 0) - shift
    return A


@pytest.mark.parametrize("dps", [25, 120])
def test_extreme_eigenvalues_and_inverse_agree_with_mpmath(dps):
    rng = random.Random(dps)
    with mp.workdps(dps):
        for trial in range(12):
            n = rng.choice([1, 2, 3, 6, 9])
            indefinite = trial % 5 == 1
            A = _spd(rng, n, rng.randint(0, 20) if trial % 3 == 0 else None, 1 if indefinite else 0)
            ev = sorted(mp.eigsy(mpmath.matrix(A), eigvals_only=True))
            scale = max(abs(v) for v in ev)
            lo, hi = symmetric.extreme_eigenvalues(A, semidefinite=not indefinite)
            assert abs(lo - ev[0]) <= 100 * mp.eps * scale and abs(hi - ev[-1]) <= 100 * mp.eps * scale
            # started beside a lower precision's values (the certification's second run): the same values
            with mp.workdps(dps // 2):
                near = tuple(+v for v in symmetric.extreme_eigenvalues(A, semidefinite=not indefinite))
            lo2, hi2 = symmetric.extreme_eigenvalues(A, semidefinite=not indefinite, near=near)
            assert abs(lo2 - ev[0]) <= 100 * mp.eps * scale and abs(hi2 - ev[-1]) <= 100 * mp.eps * scale
            if indefinite or ev[0] <= 1000 * mp.eps * scale:
                continue
            Q, R = symmetric.spd_inverse(A), mpmath.inverse(mpmath.matrix(A))
            big = max(abs(R[i, j]) for i in range(n) for j in range(n))
            assert max(abs(Q[i][j] - R[i, j]) for i in range(n) for j in range(n)) <= 100 * mp.eps * big * ev[-1] / ev[0]
            assert all(Q[i][j] == Q[j][i] for i in range(n) for j in range(n))
            assert symmetric.spd_inverse_diagonal(A) == [Q[i][i] for i in range(n)]    # the same numbers


def test_spd_inverse_refuses_a_singular_matrix():
    with mp.workdps(30):
        A = [[mpmath.mpf(1), mpmath.mpf(2)], [mpmath.mpf(2), mpmath.mpf(4)]]
        with pytest.raises(ZeroDivisionError):
            symmetric.spd_inverse(A)
        with pytest.raises(ZeroDivisionError):
            symmetric.spd_inverse_diagonal(A)
        lo, hi = symmetric.extreme_eigenvalues(A, semidefinite=True)
        assert abs(lo) <= 10 * mp.eps * 5 and abs(hi - 5) <= 10 * mp.eps * 5


def test_decimal_text_and_floor_log10_are_the_fraction_route():
    rng = random.Random(11)
    for dps in (15, 60, 500):
        with mp.workdps(dps):
            for _ in range(150):
                x = mpmath.mpf(rng.randint(-10**30, 10**30)) / mpmath.mpf(10) ** rng.randint(-60, 60)
                if rng.random() < 0.1:
                    x = mpmath.mpf(10) ** rng.randint(-40, 40)        # near a power of ten
                q = rng.randint(-130, 60)
                assert precision.decimal_text(x, q) == precision.fraction_text(precision.fraction_of(x), q)
                if x:
                    assert precision._floor_log10(x) == precision.floor_log10_rational(abs(precision.fraction_of(x)))
    assert precision.decimal_text(mpmath.mpf(0), -3) == "0.000" == precision.fraction_text(Fraction(0), -3)


def _geometry_by_eigsy(P):
    """The geometry check as it was: the scatter's eigenvalues by mpmath's eigsy."""
    n = len(P)
    c = [mpmath.fsum(p[i] for p in P) / n for i in range(3)]
    cols = [[p[i] - c[i] for p in P] for i in range(3)]
    ev = sorted(mp.eigsy(mpmath.matrix([[mpmath.fdot(cols[i], cols[j]) for j in range(3)] for i in range(3)]),
                         eigvals_only=True))
    scale = max(abs(x) for p in P for x in p) ** 2
    tiny = mpmath.mpf(10) ** (-(mp.dps // 2))
    if ev[2] <= scale * tiny ** 2:
        return "coincide"
    if ev[1] <= ev[2] * tiny:
        return "collinear"
    return None


def test_geometry_check_decides_as_the_eigenvalues_do():
    """resection._check_geometry (invariant bounds first) against the eigenvalue test, also near both
    thresholds (widths around 10^−15 of the extent at 60 digits: λ2/λ3 around 10^−30)."""
    from eo_reference import resection
    from eo_reference.errors import EOError

    rng = random.Random(5)
    with mp.workdps(60):
        for trial in range(80):
            n = rng.choice([4, 6, 9])
            base = [mpmath.mpf(rng.randint(-1000, 1000)) for _ in range(3)]
            axis = [mpmath.mpf(rng.randint(-1000, 1000)) for _ in range(3)]
            width = mpmath.mpf(10) ** -rng.choice([0, 13, 14, 15, 16, 17, 40])
            spread = mpmath.mpf(10) ** -rng.choice([0, 0, 0, 29, 30, 31])
            P = []
            for _ in range(n):   # on the line base + k·axis, off it by about width
                k = rng.randint(-9, 9)
                P.append([base[i] + spread * (k * axis[i] + width * rng.randint(-99, 99)) for i in range(3)])
            try:
                resection._check_geometry(P)
                got = None
            except EOError as exc:
                got = "coincide" if "coincide" in exc.message else "collinear"
            assert got == _geometry_by_eigsy(P), (trial, width, spread)



def test_the_smallest_eigenvalue_is_found_where_the_determinant_is_below_the_integer_resolution():
    """Found by the solver fuzz (an `internal` ZeroDivisionError): a scaled normal matrix with eigenvalues
    10⁻¹⁷…1 has det ≈ 10⁻⁶⁰, below the integer route's 2^−(prec+64) at 40 digits; from x = 0 its characteristic
    polynomial rounded to 0 and 0 came back as the smallest eigenvalue.  Confirmed against mpmath's eigsy on a
    rotated diagonal (so the tridiagonal form is not trivial)."""
    from eo_reference import symmetric

    with mpmath.workdps(40):
        rnd = random.Random(7)
        values = [mpmath.mpf(10) ** -e for e in (17, 15, 14, 12, 1, 0)]
        Q = mpmath.qr(mpmath.matrix([[rnd.uniform(-1, 1) for _ in range(6)] for _ in range(6)]))[0]
        A = Q * mpmath.diag(values) * Q.T
        A = [[(A[i, j] + A[j, i]) / 2 for j in range(6)] for i in range(6)]
        low, high = symmetric.extreme_eigenvalues(A, semidefinite=True)
        ev = sorted(mpmath.eigsy(mpmath.matrix(A), eigvals_only=True))
        assert low > 0 and abs(low - ev[0]) <= mpmath.mpf(10) ** -36 and abs(high - ev[-1]) <= mpmath.mpf(10) ** -36


def _cholesky_in_mpf(A):
    """symmetric.cholesky as mpf expressions (fdot, sqrt, operators): the reference for its raw-value loops."""
    n = len(A)
    floor = max(mpmath.fsum(abs(A[i][j]) for i in range(n)) for j in range(n)) * mp.eps
    L = [[mpmath.mpf(0)] * n for _ in range(n)]
    for j in range(n):
        s = A[j][j] - mpmath.fdot(L[j][:j], L[j][:j])
        if not s > floor:
            return None
        L[j][j] = mpmath.sqrt(s)
        for i in range(j + 1, n):
            L[i][j] = (A[i][j] - mpmath.fdot(L[i][:j], L[j][:j])) / L[j][j]
    return L


def _inverse_in_mpf(L):
    n = len(L)
    K = [[mpmath.mpf(0)] * n for _ in range(n)]
    for j in range(n):
        K[j][j] = 1 / L[j][j]
        for i in range(j + 1, n):
            K[i][j] = -mpmath.fdot(L[i][j:i], [K[k][j] for k in range(j, i)]) / L[i][i]
    return [[mpmath.fdot([K[k][i] for k in range(max(i, j), n)], [K[k][j] for k in range(max(i, j), n)])
             for j in range(n)] for i in range(n)]


@pytest.mark.parametrize("dps", [20, 60, 120])
def test_cholesky_and_inverse_on_raw_values_are_the_mpf_expressions(dps):
    rng = random.Random(dps + 7)
    with mp.workdps(dps):
        for trial in range(60):
            n = rng.choice([1, 2, 3, 6, 9])
            A = _spd(rng, n, rng.randint(0, 40) if trial % 3 == 0 else None, 1 if trial % 7 == 0 else 0)
            L, ref = symmetric.cholesky(A), _cholesky_in_mpf(A)
            assert (L is None) == (ref is None), trial
            if L is None:
                with pytest.raises(ZeroDivisionError):
                    symmetric.spd_inverse(A)
                continue
            assert L == ref, trial
            Q, Qref = symmetric.spd_inverse(A), _inverse_in_mpf(ref)
            assert Q == Qref and symmetric.spd_inverse(A, L) == Qref, trial
            assert symmetric.spd_inverse_diagonal(A) == [Qref[i][i] for i in range(n)]


def test_laguerre_goes_on_in_mpf_where_the_integers_cannot_resolve_the_polynomial(monkeypatch):
    """Eigenvalues of 10⁻³⁸…10⁻²⁰ and 1 at 40 digits: near the smallest, p(x) lies below the integers' resolution even
    with the most fractional bits allowed (4·prec + 64), so the iteration goes on in mpf (_laguerre_mpf) — and both
    extremes are eigsy's to the working precision of the matrix's norm."""
    calls = []
    real = symmetric._laguerre_mpf
    monkeypatch.setattr(symmetric, "_laguerre_mpf", lambda *a: calls.append(1) or real(*a))
    with mp.workdps(40):
        for seed in range(3):
            rng = random.Random(seed)
            values = [mpmath.mpf(10) ** -e for e in (38, 35, 30, 30, 20, 0)]
            Qm = mpmath.qr(mpmath.matrix([[mpmath.mpf(rng.randint(-1000, 1000)) / 1000 for _ in range(6)] for _ in range(6)]))[0]
            M = Qm * mpmath.diag(values) * Qm.T
            A = [[(M[i, j] + M[j, i]) / 2 for j in range(6)] for i in range(6)]
            lo, hi = symmetric.extreme_eigenvalues(A, semidefinite=True)
            with mp.workdps(160):
                ref = sorted(mp.eigsy(mpmath.matrix(A), eigvals_only=True))
            assert abs(lo - ref[0]) <= 100 * mp.eps and abs(hi - ref[-1]) <= 100 * mp.eps, seed
    assert calls, "the mpf route was not taken"
