"""Small symmetric matrices as lists of mpf rows: Cholesky, the inverse of a positive definite matrix,
the extreme eigenvalues (the resection's covariance, condition number and geometry check).

Plain lists at the working precision (no mpmath matrix objects: for 3×3 to 9×9 their element access
costs more than the arithmetic).  The extreme eigenvalues come from the tridiagonal form (Householder
reflections, backward stable like mpmath's ``eigsy``) by Laguerre's iteration on its characteristic
polynomial, which converges cubically and, from outside the spectrum (Gershgorin's bounds), monotonically
to the largest or the smallest eigenvalue: the absolute error is of the order of the working precision
times the matrix's norm, as with ``eigsy``.  tests/test_symmetric.py confirms them against ``eigsy`` and
the inverse against mpmath's LU inverse.
"""

from __future__ import annotations

import math

import mpmath
from mpmath import mp
from mpmath.libmp import fzero, mpf_abs, mpf_div, mpf_gt, mpf_mul, mpf_neg, mpf_rdiv_int, mpf_sqrt, mpf_sub, mpf_sum

from .precision import ten_power


def cholesky(A):
    """The lower triangular L with L·Lᵀ = A (lists), or None when a pivot is ≤ ``floor`` = ‖A‖₁·eps (A not
    numerically positive definite: mpmath's LU refuses a pivot below the same bound)."""
    n = len(A)
    # each step the mpf expression's own libmp calls on raw values (fsum: mpf_sum; fdot: the exact products'
    # mpf_sum), so the numbers of max(fsum(|A_ij|))·eps, (A[j][j] − fdot(L[j][:j], L[j][:j])), sqrt and
    # (A[i][j] − fdot(…)) / d; tests/test_symmetric.py compares them with those expressions
    prec, rnd = mp._prec_rounding
    A = [[a._mpf_ if hasattr(a, "_mpf_") else mpmath.mpf(a)._mpf_ for a in row] for row in A]
    floor = mpf_mul(max((mpf_sum([mpf_abs(A[i][j], prec, rnd) for i in range(n)], prec, rnd) for j in range(n)),
                        key=mp.make_mpf), mp.eps._mpf_, prec, rnd)
    L = [[fzero] * n for _ in range(n)]
    for j in range(n):
        Lj = L[j]
        s = mpf_sub(A[j][j], _fdot(Lj[:j], Lj[:j]), prec, rnd)
        if not mpf_gt(s, floor):
            return None
        d = Lj[j] = mpf_sqrt(s, prec, rnd)
        for i in range(j + 1, n):
            L[i][j] = mpf_div(mpf_sub(A[i][j], _fdot(L[i][:j], Lj[:j]), prec, rnd), d, prec, rnd)
    make = mp.make_mpf
    return [[make(x) for x in row] for row in L]


def _fdot(a, b):
    """mpmath.fdot(a, b) of raw values, as a raw value: the exact products summed and rounded once (mpf_sum)."""
    prec, rnd = mp._prec_rounding
    return mpf_sum([mpf_mul(x, y) for x, y in zip(a, b)], prec, rnd)


def cholesky_solve(L, b):
    """x with L·Lᵀ·x = b, L from :func:`cholesky` (forward and back substitution)."""
    n = len(b)
    y = [None] * n
    for i in range(n):
        y[i] = (b[i] - mpmath.fdot(L[i][:i], y[:i])) / L[i][i]
    x = [None] * n
    for i in reversed(range(n)):
        x[i] = (y[i] - mpmath.fdot([L[k][i] for k in range(i + 1, n)], x[i + 1:])) / L[i][i]
    return x


def spd_inverse(A, L=None):
    """A⁻¹ of a symmetric positive definite A (lists) from its Cholesky factor: A⁻¹ = L⁻ᵀ·L⁻¹ (exactly
    symmetric).  ZeroDivisionError when A is not numerically positive definite (as mpmath.inverse).
    ``L``: :func:`cholesky` of A, if already computed."""
    K = _inverse_factor(A, L)
    n = len(A)
    Q = [[None] * n for _ in range(n)]
    for i in range(n):
        for j in range(i, n):
            Q[i][j] = Q[j][i] = _inverse_entry(K, i, j)
    return Q


def spd_inverse_diagonal(A) -> list:
    """The diagonal of :func:`spd_inverse` (A) alone, the same numbers."""
    K = _inverse_factor(A)
    return [_inverse_entry(K, i, i) for i in range(len(A))]


def _inverse_entry(K, i: int, j: int) -> mpmath.mpf:
    """(Kᵀ·K)_ij, i ≤ j, K lower triangular (raw values): fdot over the rows j… where both columns can be nonzero."""
    rows = range(j, len(K))
    return mp.make_mpf(_fdot([K[k][i] for k in rows], [K[k][j] for k in rows]))


def _inverse_factor(A, L=None):
    """K = L⁻¹ (lower triangular, raw values), L the Cholesky factor of A (given, or :func:`cholesky`):
    the numbers of 1/L[j][j] and −fdot(L[i][j:i], K[j:i][j])/L[i][i]; ZeroDivisionError when A is not
    numerically positive definite."""
    L = L if L is not None else cholesky(A)
    if L is None:
        raise ZeroDivisionError("matrix is numerically singular")
    prec, rnd = mp._prec_rounding
    n = len(A)
    L = [[x._mpf_ for x in row] for row in L]
    K = [[fzero] * n for _ in range(n)]
    for j in range(n):
        K[j][j] = mpf_rdiv_int(1, L[j][j], prec, rnd)
        for i in range(j + 1, n):
            K[i][j] = mpf_div(mpf_neg(_fdot(L[i][j:i], [K[k][j] for k in range(j, i)])), L[i][i], prec, rnd)
    return K


def tridiagonal(A):
    """(d, e): the diagonal and off-diagonal of a tridiagonal matrix similar to the symmetric A
    (Householder reflections), computed in integers: every entry with 64 bits beyond the working precision
    below a power-of-two bound of the largest |A_ij| (exact products and sums, each quotient and square root
    truncated once), so that the reduction's error is far below the working precision's rounding of ‖A‖ —
    the backward error that decides the eigenvalues' accuracy."""
    n = len(A)
    if n == 1:
        return [A[0][0]], []
    top = max(abs(x) for r in A for x in r)
    if top == 0:
        return [mpmath.mpf(0)] * n, [mpmath.mpf(0)] * (n - 1)
    k0 = int(mpmath.mag(top))
    F = mp.prec + 64
    B = [[_fixed(x, F - k0) for x in r] for r in A]
    d, e = [], []
    for k in range(n - 2):
        x = [B[i][k] for i in range(k + 1, n)]
        norm = math.isqrt(sum(c * c for c in x))
        d.append(B[k][k])
        if norm == 0:
            e.append(0)
            continue
        alpha = -norm if x[0] > 0 else norm
        v = list(x)
        v[0] -= alpha
        vv = sum(c * c for c in v)
        e.append(alpha)
        if vv == 0:
            continue
        m = n - k - 1
        sub = [B[k + 1 + i][k + 1:] for i in range(m)]
        p = [((2 * sum(a * b for a, b in zip(sub[i], v))) << F) // vv for i in range(m)]
        c = (sum(a * b for a, b in zip(v, p)) << F) // vv
        q = [p[i] - ((c * v[i]) >> F) for i in range(m)]
        for i in range(m):
            row = B[k + 1 + i]
            for j in range(i, m):
                row[k + 1 + j] = B[k + 1 + j][k + 1 + i] = sub[i][j] - ((v[i] * q[j] + q[i] * v[j]) >> F)
    d.extend([B[n - 2][n - 2], B[n - 1][n - 1]])
    e.append(B[n - 1][n - 2])
    return ([mpmath.ldexp(mpmath.mpf(c), k0 - F) for c in d], [mpmath.ldexp(mpmath.mpf(c), k0 - F) for c in e])


def _fixed(v, shift: int) -> int:
    """⌊v·2^shift⌋ towards zero, an integer (v an mpf)."""
    sign, man, exp, _ = v._mpf_
    k = exp + shift
    m = int(man) << k if k >= 0 else int(man) >> -k
    return -m if sign else m


def _characteristic(D, E, X, F: int) -> tuple:
    """p, p′, p″ of det(T − x·I) for the tridiagonal T (diagonal D, squared off-diagonal E) at x, all as
    integers with F fractional bits (D, X: ·2^F; E: ·2^F in the squared unit): the three-term recurrence
    p_i = t_i·p_(i−1) − e²_(i−1)·p_(i−2) and its derivatives, in exact integer products, each truncated once
    to F bits (an absolute error of ~n·2^−F in the unit, far below the working precision's rounding of the
    same recurrence in floating point, where its terms cancel near an eigenvalue)."""
    one = 1 << F
    p0, p1 = one, D[0] - X                  # p_i = det of the leading i×i block of T − x·I
    q0, q1 = 0, -one                        # p_i'
    r0, r1 = 0, 0                           # p_i''
    for i in range(1, len(D)):
        t, s = D[i] - X, E[i - 1]
        p0, p1 = p1, (t * p1 - s * p0) >> F
        q0, q1 = q1, ((t * q1 - s * q0) >> F) - p0
        r0, r1 = r1, ((t * r1 - s * r0) >> F) - 2 * q0
    return p1, q1, r1


def _laguerre(d, e2, x, sign):
    """The eigenvalue of the tridiagonal (d, e² = e2) nearest to x, x outside the spectrum on the side
    ``sign`` (+1 above, −1 below): Laguerre's iteration, monotone from there.  None when the first step
    leaves the side (x was not outside).

    The characteristic polynomial and its derivatives are evaluated in integers (:func:`_characteristic`) in
    the unit c = 2^k above every |d_i|, |e_i| and |x| (so that every t_i and e²_i is at most a few units),
    with F = 64 bits more than the working precision, and Laguerre's step from them in the same integers (in
    the unit c it is c⁻¹ times the step in x, exactly: a power of two); x moves in mpf.

    The integers' resolution is absolute, 2^−F of the unit, and p(x) vanishes as x nears the eigenvalue: where
    p(x) has fewer than prec + 8 + log2(n) bits at F, F grows by what is missing (the step then has those bits), up
    to 4·prec + 64; beyond that (p(x) is tiny for another reason: eigenvalues of 10⁻³⁸…10⁻³⁰ of the unit at 40
    digits) the iteration goes on in mpf, with relative precision (:func:`_laguerre_mpf`)."""
    n = len(d)
    big = max(abs(x), max(abs(v) for v in d))
    top = max([big] + [mpmath.sqrt(v) for v in e2])
    if top == 0:
        return x
    k = int(mpmath.mag(top))
    need, limit = mp.prec + 8 + n.bit_length(), 4 * mp.prec + 64
    F = mp.prec + 64
    D, E = _in_unit(d, e2, k, F)
    for it in range(200):
        P, Q, R = _characteristic(D, E, _fixed(x, F - k), F)
        while abs(P).bit_length() < need and F < limit:      # p(x) not known to the working precision at F
            F = min(limit, F + need - abs(P).bit_length() + 64)
            D, E = _in_unit(d, e2, k, F)
            P, Q, R = _characteristic(D, E, _fixed(x, F - k), F)
        if abs(P).bit_length() < need:
            found = _laguerre_mpf(d, e2, x, sign)
            return x if found is None and it > 0 else found
        # Laguerre's step n/(G ± √((n−1)(n·H − G²))), G = p′/p, H = G² − p″/p, in the same integers
        G = (Q << F) // P
        G2 = (G * G) >> F
        disc = (n - 1) * (n * (G2 - (R << F) // P) - G2)
        root = math.isqrt(disc << F) if disc > 0 else 0
        den = G + root if G > 0 else G - root
        if den == 0:
            return x
        fixed_step = (n << (2 * F)) // den
        if fixed_step * sign < 0:      # monotone from outside the spectrum: a step back is rounding noise there
            return None if it == 0 else x
        step = mpmath.ldexp(mpmath.mpf(fixed_step), k - F)
        x = x - step
        if abs(step) <= big * mp.eps:
            return x
    return x


def _in_unit(d, e2, k: int, F: int) -> tuple[list[int], list[int]]:
    """The diagonal d and the squared off-diagonal e2 in the unit 2^k with F fractional bits (:func:`_fixed`)."""
    return [_fixed(v, F - k) for v in d], [_fixed(v, F - 2 * k) for v in e2]


def _laguerre_mpf(d, e2, x, sign):
    """:func:`_laguerre` in mpf (relative precision), where the integers' absolute resolution leaves the
    characteristic polynomial too few bits: its value at x is a product of n factors, and a normal matrix
    whose eigenvalues are 10⁻¹⁷…1 of the unit has det(N − 0·I) ≈ 10⁻⁶⁰, below 2^−(prec+64) at 40 digits,
    although its smallest eigenvalue is resolved (solver fuzz: the integer route returned 0 for it, and the
    condition number divided by it)."""
    n = len(d)
    big = max(abs(x), max(abs(v) for v in d))
    for it in range(200):
        p0, p1 = mpmath.mpf(1), d[0] - x            # p_i = det of the leading i×i block of T − x·I
        q0, q1 = mpmath.mpf(0), mpmath.mpf(-1)      # p_i'
        r0, r1 = mpmath.mpf(0), mpmath.mpf(0)       # p_i''
        for i in range(1, n):
            t, s = d[i] - x, e2[i - 1]
            p0, p1 = p1, t * p1 - s * p0
            q0, q1 = q1, t * q1 - p0 - s * q0
            r0, r1 = r1, t * r1 - 2 * q0 - s * r0
        if p1 == 0:
            return x
        G = q1 / p1
        H = G * G - r1 / p1
        disc = (n - 1) * (n * H - G * G)
        root = mpmath.sqrt(disc) if disc > 0 else mpmath.mpf(0)
        den = G + root if G > 0 else G - root
        if den == 0:
            return x
        step = n / den
        if step * sign < 0:      # monotone from outside the spectrum: a step back is rounding noise there
            return None if it == 0 else x
        x = x - step
        if abs(step) <= big * mp.eps:
            return x
    return x


def extreme_eigenvalues(A, semidefinite: bool = False, near: tuple | None = None):
    """(smallest, largest) eigenvalue of the symmetric A (lists).  ``semidefinite``: A is known to be
    positive semidefinite (a scatter or normal matrix), so that 0 lies below the spectrum — the
    iteration for the smallest starts there (else at Gershgorin's bound, also when 0 proves inside).
    ``near``: (smallest, largest) of nearly the same matrix at a lower precision: each iteration starts
    just outside it (10^−(dps/3) of the largest away; where that proves inside, as without ``near``)."""
    d, e = tridiagonal(A)
    e2 = [v * v for v in e]
    n = len(d)
    if n == 1:
        return d[0], d[0]
    a = [abs(v) for v in e]
    rad = [(a[i - 1] if i > 0 else 0) + (a[i] if i < n - 1 else 0) for i in range(n)]
    # above the spectrum: Gershgorin's bound and the Frobenius norm (≥ the largest |eigenvalue|)
    frobenius = mpmath.sqrt(mpmath.fdot(d, d) + 2 * mpmath.fsum(e2))
    upper = min(max(d[i] + rad[i] for i in range(n)), frobenius)
    low = high = None
    if near is not None:
        gap = abs(near[1]) * ten_power(-(mp.dps // 3))
        low, high = _laguerre(d, e2, near[0] - gap, -1), _laguerre(d, e2, near[1] + gap, 1)
    if low is None and semidefinite:
        low = _laguerre(d, e2, mpmath.mpf(0), -1)
    if low is None:   # from Gershgorin's bound, a first step back means the bound is the eigenvalue (to rounding)
        bound = min(d[i] - rad[i] for i in range(n))
        low = _laguerre(d, e2, bound, -1)
        low = bound if low is None else low
    if high is None:
        high = _laguerre(d, e2, upper, 1)
        high = upper if high is None else high
    return low, high
