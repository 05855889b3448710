"""Single-image space resection: Gauss–Newton (lecture Q7–Q8) and separate determination (Q9).

Source: [L] Q7–Q8 (collinearity (1), linearisation (2), least squares) and Q9 (9.1)–(9.3), the
lecture (SOURCES.md); described in DESIGN.md, "Space resection".

Conventions
-----------
* Unknowns: the centre (X_S, Y_S, Z_S) in object units, the three angles of the case's
  convention in radians, and optionally f, x0, y0 (image units).  Observations: image
  coordinates (x, y) of control points with known object coordinates, each with a weight
  (default 1; the same weight for x and y).  Collinearity, its Jacobian and the P3P quartic
  come from eo_reference._generated (SymPy); the rotation of a pose is R = object ← camera.
* Gauss–Newton: each step solves the weighted normal equations N·δ = Jᵀ·P·v (v = observed −
  computed) — as Newton's step (N − S)·δ = Jᵀ·P·v, S = Σ w·v·∇²(x, y) from derived second
  derivatives, where N − S is positive definite and the step no longer than twice Gauss–Newton's
  (:func:`linearised_step`); iteration stops when max|δ| ≤ 10^(8 − digits)·(1 + max|p|), the threshold set by
  the working precision, or after :data:`MAX_ITERATIONS` (``not-converged``).  At the end:
  σ0 = √(vᵀPv / r) with redundancy r = 2n − u, the covariance σ0²·N⁻¹, standard deviations and
  correlations (from N⁻¹, so that they are defined on error-free data too), residuals per point,
  and the condition number of N after scaling it to unit diagonal.
* No guess needed: with ``initial`` null the start is the best P3P pose (Grunert's quartic — its roots
  in integers, :func:`_real_roots` and :func:`_deflated_roots` — and the rotation between the two
  triangles' frames, :func:`_triad_rotation`) over well-spread triples, judged by the weighted
  reprojection error of all points.  With exactly three points every P3P pose that
  refines to an exact fit is returned and the answer is flagged ambiguous.
* Separate determination (lecture Q9): the centre from the equal-angle equations (9.1) over all
  n(n−1)/2 pairs (image rays taken from the principal point, the audit's correction of (9.1)),
  solved by Gauss–Newton, whose normal equations over the pairs are summed per point
  (:func:`q9_normal`: O(n), the same estimator); then the rotation as the orthogonal best fit of the unit rays
  (9.3) by SVD; then the angles by the registry's formulas (for lecture-first-system these are
  the lecture's α = atan2(a3, c3), ω = asin(−b3), κ = atan2(b1, b2)).
"""

from __future__ import annotations

import itertools
import math
import operator
from dataclasses import dataclass
from fractions import Fraction
from typing import Sequence

import mpmath
from mpmath import mp
from mpmath.libmp import fone, from_man_exp, fzero, mpf_add, mpf_div, mpf_mul, mpf_mul_int, mpf_neg, mpf_rdiv_int, \
    mpf_sign, mpf_sqrt, mpf_sub, mpf_sum

from . import rotation, symmetric
from ._generated import collinearity as gen
from ._generated import newton as newton_gen
from ._generated import resection as closed
from .angles import ExactAngle, angle_value
from .errors import EOError
from .precision import Info, fraction_of, short_text, ten_power, to_mpf

MAX_ITERATIONS = 100
START_TRIPLES = 4            # P3P is tried on this many best-spread triples (largest object triangles)
START_DIGITS = 25            # the closed-form start is computed at this precision (then refined)
NEAR_REAL = mpmath.mpf(10) ** -3   # the ill-conditioned search also starts from complex roots this close to real
EXACT_START = 17             # … and recomputed at the working precision where it fits every point to 10^-17
ILL_CONDITIONED = mpmath.mpf(10) ** 10   # scaled condition number above which a warning is given

# --- stated limits and thresholds (docs/limits.md) ------------------------------------------
MAX_POINTS = 5000            # Gauss–Newton/Newton at <= 50 digits: O(n) per iteration, at two precisions (~15 s)
MAX_POINTS_SEPARATE = 1000   # separate at <= 50 digits: Gauss–Newton first, then (9.1) summed per point (q9_normal), O(n)
BUDGET_DIGITS = 50           # above this, the limits shrink as (BUDGET_DIGITS/digits)² (work grows ~ digits²)
MIN_POINTS_SEPARATE = 4      # with 3 points the P3P poses are ambiguous: the equal-angle equations have several roots
FOCAL_RATIO = Fraction(10) ** 6      # image coordinates may reach at most 10^6·f from the principal point, …
PARALLEL_RATIO = Fraction(10) ** 12  # … and must reach at least f/10^12 (else every ray is parallel to the axis)
WEIGHT_RATIO = Fraction(10) ** 12    # largest weight / smallest weight
OBJECT_MAX = Fraction(10) ** 15      # |object coordinate| at most this (object units) …
OBJECT_SPREAD_MIN = Fraction(1, 10**12)   # … the points' spread (largest distance from their centroid) at least this …
OBJECT_OFFSET_RATIO = Fraction(10) ** 15  # … and max |coordinate| / spread at most this


@dataclass(frozen=True)
class ControlPoint:
    id: str
    image: tuple[Fraction, Fraction]
    object: tuple[Fraction, Fraction, Fraction]
    weight: Fraction = Fraction(1)


@dataclass(frozen=True)
class ResectionCase:
    convention: str
    f: Fraction
    x0: Fraction
    y0: Fraction
    points: Sequence[ControlPoint]
    initial_position: tuple[Fraction, Fraction, Fraction] | None = None
    initial_angles: tuple[ExactAngle, ExactAngle, ExactAngle] | None = None
    interior: bool = False


def _fns(convention: str):
    conv = rotation.convention(convention)
    if conv["camera"] is None:
        raise EOError("bad-case", f"convention: {convention!r} is a rotation convention without a camera model; "
                      f"use one of {', '.join(gen.CAMERA_CONVENTIONS)}")
    n = convention.replace("-", "_")
    return conv, getattr(gen, f"image_from_object_{n}"), getattr(gen, f"image_D_params_{n}")


def _sub(a, b):
    return [x - y for x, y in zip(a, b)]


def _dot(a, b):
    return mpmath.fsum(x * y for x, y in zip(a, b))


class _Fixed:
    """A column of numbers as integers m_i with value m_i·2^e, for the sums of the normal equations.

    :meth:`of` keeps ``bits`` bits of the column's largest entry (smaller entries keep their bits above
    2^e); with ``bits`` = prec + 64 + 2·log2(rows) the truncation, summed over every row, is below
    2^−(prec+40)·max|a|·max|b| for Σ a_i·b_i (max|w·a|·max|b| ≤ 2^20·√(N_ii·N_jj) within the weight ratio
    10^12): far below the rounding of the sum at the working precision;
    :meth:`times`, :meth:`pairs` and the sums are exact integer arithmetic; :meth:`dot` and :meth:`total`
    round once, to the working precision, so that no digit depends on the order of the points."""

    __slots__ = ("m", "e")

    def __init__(self, m: list, e: int):
        self.m, self.e = m, e

    @staticmethod
    def of(col, bits: int) -> "_Fixed":
        """``col``: mpf, numbers mpf() reads, or mpmath's raw value tuples (``x._mpf_``)."""
        raw = [x if type(x) is tuple else x._mpf_ if hasattr(x, "_mpf_") else mpmath.mpf(x)._mpf_ for x in col]
        tops = [e + bc for _, man, e, bc in raw if man]
        if not tops:
            return _Fixed([0] * len(raw), 0)
        e0 = max(tops) - bits
        out = []
        for sign, man, e, _ in raw:
            k = e - e0
            m = man << k if k >= 0 else man >> -k
            out.append(-m if sign else m)
        return _Fixed(out, e0)

    def times(self, other: "_Fixed") -> "_Fixed":
        return _Fixed([a * b for a, b in zip(self.m, other.m)], self.e + other.e)

    def pairs(self, other: "_Fixed") -> "_Fixed":
        """Σ over each pair of rows (x and y of a point) of the products: one entry per point."""
        a, b = self.m, other.m
        return _Fixed([a[i] * b[i] + a[i + 1] * b[i + 1] for i in range(0, len(a), 2)], self.e + other.e)

    def dot(self, other: "_Fixed") -> mpmath.mpf:
        return mp.make_mpf(self.dot_raw(other))

    def dot_raw(self, other: "_Fixed") -> tuple:
        """:meth:`dot` as mpmath's raw value (the exact sum rounded once: :func:`_exact`'s number)."""
        prec, rnd = mp._prec_rounding
        return from_man_exp(sum(map(operator.mul, self.m, other.m)), self.e + other.e, prec, rnd)

    def total(self) -> mpmath.mpf:
        return _exact(sum(self.m), self.e)


def _times(c, x: tuple) -> tuple:
    """c·x as the mpf product c * mpf(x) computes it (raw values; c an mpf or an exact int of the generated
    derivatives)."""
    prec, rnd = mp._prec_rounding
    return mpf_mul_int(x, c, prec, rnd) if type(c) is int else mpf_mul(c._mpf_, x, prec, rnd)


def _exact(man: int, exp: int) -> mpmath.mpf:
    """man·2^exp rounded once to the working precision."""
    prec, rnd = mp._prec_rounding
    return mp.make_mpf(from_man_exp(man, exp, prec, rnd))


#: the order of the second angle derivatives in the generated camera_rotation_D_* (k ≤ l)
PAIRS = ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))


class _Rotation:
    """M = Rᵀ (camera ← object) at one pose, ∂M/∂t_k, ∂²M/∂t_k∂t_l (in :data:`PAIRS` order) and the
    angular rates a_k with Mᵀ·∂M/∂t_k = [a_k]× (eo_reference._generated.newton, derivations/newton.py)."""

    def __init__(self, D, rates):
        mats = [[list(row[3 * i:3 * i + 3]) for i in range(3)] for row in D]
        self.M, self.dM, self.d2M = mats[0], mats[1:4], mats[4:10]
        self.rates = [list(r) for r in rates]


def _congruence(W, X):
    """T·X·Tᵀ, T the identity but for its angle block (rows and columns 3–5), whose rows are W = (a_1, a_2,
    a_3): sums over reduced design rows → the normal matrix of the unknowns; exactly symmetric.  Only the
    upper triangle is computed (then mirrored), each entry as the rows-then-columns product would give it."""
    u = len(X)
    Y = [list(r) for r in X]
    # the mpf expressions' own libmp calls, in their order (the same numbers), on raw values
    prec, rnd = mp._prec_rounding
    MUL, ADD = mpf_mul, mpf_add
    make = mp.make_mpf
    Xr = [[x._mpf_ for x in r] for r in X]
    Wr = [[w._mpf_ if hasattr(w, "_mpf_") else mpmath.mpf(w)._mpf_ for w in r] for r in W]   # the rates may be exact ints
    X3, X4, X5 = Xr[3], Xr[4], Xr[5]
    for k in range(3):
        w0, w1, w2 = Wr[k]
        for i in range(3):                       # positions × angles
            Xi = Xr[i]
            Y[i][3 + k] = make(ADD(ADD(MUL(Xi[3], w0, prec, rnd), MUL(Xi[4], w1, prec, rnd), prec, rnd),
                                   MUL(Xi[5], w2, prec, rnd), prec, rnd))
        A = [ADD(ADD(MUL(w0, X3[j], prec, rnd), MUL(w1, X4[j], prec, rnd), prec, rnd), MUL(w2, X5[j], prec, rnd), prec, rnd)
             for j in range(3, u)]               # row 3+k of T·X, columns 3…
        for l in range(k, 3):                   # angles × angles
            v0, v1, v2 = Wr[l]
            Y[3 + k][3 + l] = make(ADD(ADD(MUL(A[0], v0, prec, rnd), MUL(A[1], v1, prec, rnd), prec, rnd),
                                       MUL(A[2], v2, prec, rnd), prec, rnd))
        Y[3 + k][6:] = [make(a) for a in A[3:]]  # angles × interior
    for i in range(u):
        for j in range(i):
            Y[i][j] = Y[j][i]
    return Y


def _apply(W, r):
    """T·r for T of :func:`_congruence`."""
    out = list(r)
    for k in range(3):
        out[3 + k] = W[k][0] * r[3] + W[k][1] * r[4] + W[k][2] * r[5]
    return out


def _norm(a):
    return mpmath.sqrt(_dot(a, a))


def _camera_vector(conv: dict, xi, eta, f):
    cam = conv["camera"]
    r = [mpmath.mpf(0)] * 3
    r[cam["xi"]], r[cam["eta"]], r[cam["depth"]] = xi, eta, cam["depth_sign"] * f
    return r


def _mat_vec(R, v):
    return [_dot(R[i], v) for i in range(3)]


def _transpose(R):
    return [[R[j][i] for j in range(3)] for i in range(3)]


def _svd_rotation(H):
    """The rotation R maximising trace(R·H) (Kabsch/Wahba), H = Σ w·p·qᵀ (3×3) — R·q ≈ p."""
    U, _, W = mpmath.svd_r(mpmath.matrix(H))
    # H = U·diag·W; R = U·D·W with D fixing det R = +1
    d = mpmath.det(U * W)
    D = mpmath.diag([1, 1, 1 if d > 0 else -1])
    R = U * D * W
    return [[R[i, j] for j in range(3)] for i in range(3)]


def _cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _triad(A):
    """Orthonormal frame of a triangle: e1 along A1 − A0, e3 normal to the triangle, e2 = e3 × e1 (columns)."""
    u, w = _sub(A[1], A[0]), _sub(A[2], A[0])
    lu = _norm(u)
    e1 = [c / lu for c in u]
    n = _cross(u, w)
    ln = _norm(n)
    e3 = [c / ln for c in n]
    e2 = _cross(e3, e1)
    return [[e1[i], e2[i], e3[i]] for i in range(3)]


def _triad_rotation(Q, P, FP=None):
    """The rotation taking triangle Q onto the congruent triangle P (R·(Q_k − Q_0) = P_k − P_0): R = F_P·F_Qᵀ
    (``FP``: _triad(P), where known)."""
    FP, FQ = FP or _triad(P), _triad(Q)
    return [[_dot(FP[i], FQ[j]) for j in range(3)] for i in range(3)]


def _check_geometry(P):
    """``degenerate-geometry`` when the points coincide or are collinear, judged on the eigenvalues
    λ1 ≤ λ2 ≤ λ3 of their scatter matrix.  Decided first from its invariants — the trace t (λ3 ≤ t ≤ 3·λ3)
    and the sum c2 of its principal 2×2 minors (λ2·λ3 ≤ c2 ≤ 3·λ2·λ3, so λ2/λ3 lies within c2/(3t²) and
    9·c2/t²) — and from the eigenvalues themselves only where those bounds straddle a threshold."""
    n = len(P)
    c = [mpmath.fsum(p[i] for p in P) / n for i in range(3)]
    cols = [[p[i] - c[i] for p in P] for i in range(3)]
    M = [[mpmath.fdot(cols[i], cols[j]) for j in range(3)] for i in range(3)]
    scale = max(abs(x) for p in P for x in p) ** 2      # relative: the units of the object are the case's
    tiny = ten_power(-(mp.dps // 2))
    # coincident: a spread below 10^(-dps/2) of the largest coordinate (the stated limit OBJECT_OFFSET_RATIO
    # at 30 digits); the scatter's eigenvalues are squares of lengths, hence tiny²
    t = M[0][0] + M[1][1] + M[2][2]
    c2 = (M[0][0] * M[1][1] - M[0][1] ** 2) + (M[0][0] * M[2][2] - M[0][2] ** 2) + (M[1][1] * M[2][2] - M[1][2] ** 2)
    coincident = True if t <= scale * tiny ** 2 else (False if t > 3 * scale * tiny ** 2 else None)
    collinear = None
    if coincident is False:
        collinear = True if 9 * c2 <= tiny * t * t else (False if c2 > 3 * tiny * t * t else None)
    if coincident is None or (coincident is False and collinear is None):    # near a threshold: the eigenvalues
        smallest, largest = symmetric.extreme_eigenvalues(M, semidefinite=True)
        middle = t - smallest - largest             # the middle one from the trace
        coincident, collinear = largest <= scale * tiny ** 2, middle <= largest * tiny
    if coincident:
        raise EOError("degenerate-geometry", "the control points coincide")
    if collinear:
        raise EOError("degenerate-geometry", "the control points are collinear: the pose is not determined")


class _Problem:
    """The case at the working precision."""

    def __init__(self, case: ResectionCase, checked: bool = False, geometry_checked: bool = False):
        """``checked``: validate_case has run; ``geometry_checked``: the same case re-read at a lower precision
        for the start (its geometry was checked at the working precision, where a small spread far from the
        origin still shows)."""
        if not checked:
            validate_case(case)
        self.case = case
        self.conv, self.forward, self.jacobian = _fns(case.convention)
        n_ = case.convention.replace("-", "_")
        self.rotation_D = getattr(newton_gen, f"camera_rotation_D_{n_}")
        self.rates = getattr(newton_gen, f"angular_rates_{n_}")
        cam = self.conv["camera"]
        self.layout = (cam["xi"], cam["eta"], cam["depth"])
        self.depth_sign = cam["depth_sign"]
        self._one, self._zero = mpmath.mpf(1), mpmath.mpf(0)
        self._projected: dict = {}       # project()'s answers by (precision, pose)
        self._fits: dict = {}            # fit()'s answers by (precision, pose)
        self.exact_start = None          # the closed-form start refined at the working precision (error-free data)
        self._triples = None             # (precision, triples())
        self._coarse = None              # the case at START_DIGITS (closed_form_starts)
        self._quartics: dict = {}        # _p3p_quartic's answers by (precision, triple)
        self.last_step = None            # (precision, pose reached, N, vᵀPv, residuals, max|δ|) of the last _step
        self.ids = [p.id for p in case.points]
        self.obs = [[to_mpf(v) for v in p.image] for p in case.points]
        self.P = [[to_mpf(v) for v in p.object] for p in case.points]
        self.w = [to_mpf(p.weight) for p in case.points]
        # the same numbers as mpmath's raw values (sign, mantissa, exponent, bits), for the loops over the points
        # (project, sums): each operation is the mpf operator's own libmp call, without the mpf objects
        self._raw = [((x._mpf_, y._mpf_), (P[0]._mpf_, P[1]._mpf_, P[2]._mpf_)) for (x, y), P in zip(self.obs, self.P)]
        self.f, self.x0, self.y0 = to_mpf(case.f), to_mpf(case.x0), to_mpf(case.y0)
        self.u = 9 if case.interior else 6
        n = len(self.P)
        if 2 * n < self.u:
            raise EOError("too-few-points", f"{self.u} unknowns need at least {(self.u + 1) // 2} points, got {n}")
        if any(w <= 0 for w in self.w):
            raise EOError("bad-case", "points: weights must be positive")
        if not geometry_checked:
            _check_geometry(self.P)

    def interior(self, p):
        return (p[6], p[7], p[8]) if self.case.interior else (self.f, self.x0, self.y0)

    def camera_rotation(self, p):
        """M = Rᵀ (camera ← object) at p, from the convention's generated matrix."""
        R = rotation.matrix_from_angles(self.case.convention, p[3:6])
        return [list(r) for r in R] if self.conv["transpose"] else _transpose(R)

    def rotation(self, p) -> "_Rotation":
        """M = Rᵀ (camera ← object), its angle derivatives and angular rates at p: once per iteration."""
        return _Rotation(self.rotation_D(*p[3:6]), self.rates(*p[3:6]))

    def project(self, p, M=None) -> tuple[list, list[bool]]:
        """Residuals (v_x, v_y) = observed − computed of every point and whether it lies in front of the
        camera, by collinearity ([L] Q5, (1)): u = M·(P − S), x = x0 + depth_sign·f·u_ξ/u_δ (M once).

        Remembered per pose (and precision): a start, a solution or a rival is projected by several checks
        (the start's fit, the points in front, the rival starts' comparison) — the same numbers once."""
        key = (mp.prec, tuple(p)) if M is None else None
        if key is not None and key in self._projected:
            return self._projected[key]
        out = self._project(p, M)
        if key is not None:
            self._projected[key] = out
        return out

    def _project(self, p, M=None) -> tuple[list, list[bool]]:
        f, x0, y0 = self.interior(p)
        M = M or self.camera_rotation(p)
        ix, iy, idp = self.layout
        sign = self.depth_sign
        k = (sign * f)._mpf_
        x0, y0 = x0._mpf_, y0._mpf_
        S0, S1, S2 = (c._mpf_ for c in p[:3])
        (Mx0, Mx1, Mx2), (My0, My1, My2), (Md0, Md1, Md2) = ([m._mpf_ for m in M[i]] for i in (ix, iy, idp))
        prec, rnd = mp._prec_rounding
        MUL, ADD, SUB = mpf_mul, mpf_add, mpf_sub
        make = mp.make_mpf
        res, front = [], []
        # the operations of x − x0 − k·((M_ξ·d)·(1/u_δ)) in mpf, one by one (those of sums(): the same residuals)
        for (x, y), (P0, P1, P2) in self._raw:
            d0, d1, d2 = SUB(P0, S0, prec, rnd), SUB(P1, S1, prec, rnd), SUB(P2, S2, prec, rnd)
            ud = ADD(ADD(MUL(Md0, d0, prec, rnd), MUL(Md1, d1, prec, rnd), prec, rnd), MUL(Md2, d2, prec, rnd), prec, rnd)
            q = mpf_rdiv_int(1, ud, prec, rnd)
            ux = ADD(ADD(MUL(Mx0, d0, prec, rnd), MUL(Mx1, d1, prec, rnd), prec, rnd), MUL(Mx2, d2, prec, rnd), prec, rnd)
            uy = ADD(ADD(MUL(My0, d0, prec, rnd), MUL(My1, d1, prec, rnd), prec, rnd), MUL(My2, d2, prec, rnd), prec, rnd)
            res.append((make(SUB(SUB(x, x0, prec, rnd), MUL(k, MUL(ux, q, prec, rnd), prec, rnd), prec, rnd)),
                        make(SUB(SUB(y, y0, prec, rnd), MUL(k, MUL(uy, q, prec, rnd), prec, rnd), prec, rnd))))
            front.append(sign * mpf_sign(ud) > 0)
        return res, front

    def residuals(self, p):
        return self.project(p)[0]

    def vtpv(self, residuals) -> mpmath.mpf:
        """vᵀPv of the residuals [(v_x, v_y), …], summed as :meth:`sums` sums it (exactly, rounded once)."""
        v = [c for xy in residuals for c in xy]
        bits = mp.prec + 64 + 2 * len(v).bit_length()
        V = _Fixed.of(v, bits)
        if not all(w == 1 for w in self.w):
            V2 = _Fixed.of([w for w in self.w for _ in (0, 1)], bits).times(V)
            return V2.dot(V)
        return V.dot(V)

    def in_front(self, p) -> list[bool]:
        return self.project(p)[1]

    def normal(self, p, newton: bool = False):
        """[L] Q8: the normal matrix N = AᵀPA, the right-hand side g = AᵀPv and vᵀPv at p (mpmath
        matrices; with ``newton`` also H): :meth:`sums`."""
        out = self.sums(p, newton)
        return (mpmath.matrix(out[0]), mpmath.matrix(out[1]), out[2]) + ((mpmath.matrix(out[3]),) if newton else ())

    def sums(self, p, newton: bool = False, residuals: list | None = None, front: list | None = None):
        """[L] Q8: the normal matrix N = AᵀPA, the right-hand side g = AᵀPv and vᵀPv at p (lists).

        With ``newton``, also H = N − S, the Hessian of vᵀPv/2, S = Σ w·(v_x·∇²x + v_y·∇²y) the
        second-order residual term: returns (N, g, vᵀPv) or (N, g, vᵀPv, H).  A list given as
        ``residuals`` receives every point's (v_x, v_y) (the numbers of :meth:`project`), one given as
        ``front`` whether each point lies in front of the camera (:meth:`project`'s second answer).

        Per iteration, once: M = Rᵀ, its angle derivatives and the angular rates a_k (derived:
        eo_reference._generated.newton).  Per point, only the camera vector u = M·d (d = P − S) and
        what follows from it: with c = depth_sign·f/u_δ, ξ̂ = u_ξ/u_δ and b = c·(ξ̂·M_δ − M_ξ) (M_ξ, M_δ rows
        of M) the design row of x is ∂x/∂S = b, ∂x/∂t_k = a_k·(b × d) (derivations/newton.py: ∂M/∂t_k·d =
        M·(a_k × d)), ∂x/∂(f, x0, y0) = (depth_sign·ξ̂, 1, 0); y alike with η.  The sums run over
        the rows r = (b, b × d, …) ("reduced" rows; the a_k are applied to the sums once, N = T·N_r·Tᵀ),
        each summed exactly in integers and rounded once (:class:`_Fixed`), so that no digit depends
        on the order of the points.

        Newton's S (from ∇²x = J_uᵀ·∇²_u x·J_u + Σ_c ∂x/∂u_c·∇²u_c, u-Hessian of the projection proved in
        derivations/newton.py): the first part is −(C + Cᵀ) in reduced rows, C = Σ w·(v_x·r_x + v_y·r_y)·ζᵀ,
        ζ = (−M_δ, d × M_δ)/u_δ the reduced gradient of log u_δ; the second contracts Λ = Σλ and Q = Σλ·dᵀ,
        λ = w·c·(v_x·(e_ξ − ξ̂e_δ) + v_y·(e_η − η̂e_δ)), with the derived ∂M/∂t_k (position × angle block:
        −(∂M/∂t_k)ᵀΛ) and ∂²M/∂t_k∂t_l (angle block: Σ (∂²M/∂t_k∂t_l)_ab·Q_ab); with f unknown,
        ∂²x/∂f∂p_j = (∂x/∂p_j)/f gives S_fj = g_j/f."""
        f, x0, y0 = self.interior(p)
        rot = self.rotation(p)
        M = rot.M
        ix, iy, idp = self.layout
        sign = self.depth_sign
        interior = self.case.interior
        weighted = not all(w == 1 for w in self.w)
        # the per-point operations on mpmath's raw values, each the mpf operator's own libmp call (the same
        # rounding, bit for bit; tests/test_resection_newton.py confirms the sums by independent routes)
        prec, rnd = mp._prec_rounding
        MUL, ADD, SUB = mpf_mul, mpf_add, mpf_sub
        k = (sign * f)._mpf_
        x0r, y0r = x0._mpf_, y0._mpf_
        S0, S1, S2 = (c._mpf_ for c in p[:3])
        (Mx0, Mx1, Mx2), (My0, My1, My2), (Md0, Md1, Md2) = ([m._mpf_ for m in M[i]] for i in (ix, iy, idp))
        nM0, nM1, nM2 = mpf_neg(Md0), mpf_neg(Md1), mpf_neg(Md2)
        design = []                              # reduced design rows: x of point 1, y of point 1, x of point 2, …
        v = []
        zeta, lam, ds = [], [], []               # Newton: ζ, λ/w (camera axes) and d, per point
        for (x, y), (P0, P1, P2) in self._raw:
            d0, d1, d2 = SUB(P0, S0, prec, rnd), SUB(P1, S1, prec, rnd), SUB(P2, S2, prec, rnd)
            ud = ADD(ADD(MUL(Md0, d0, prec, rnd), MUL(Md1, d1, prec, rnd), prec, rnd), MUL(Md2, d2, prec, rnd), prec, rnd)
            q = mpf_rdiv_int(1, ud, prec, rnd)
            if front is not None:
                front.append(sign * mpf_sign(ud) > 0)
            xh = MUL(ADD(ADD(MUL(Mx0, d0, prec, rnd), MUL(Mx1, d1, prec, rnd), prec, rnd), MUL(Mx2, d2, prec, rnd),
                         prec, rnd), q, prec, rnd)
            yh = MUL(ADD(ADD(MUL(My0, d0, prec, rnd), MUL(My1, d1, prec, rnd), prec, rnd), MUL(My2, d2, prec, rnd),
                         prec, rnd), q, prec, rnd)
            vx = SUB(SUB(x, x0r, prec, rnd), MUL(k, xh, prec, rnd), prec, rnd)
            vy = SUB(SUB(y, y0r, prec, rnd), MUL(k, yh, prec, rnd), prec, rnd)
            c = MUL(k, q, prec, rnd)
            bx0 = MUL(c, SUB(MUL(xh, Md0, prec, rnd), Mx0, prec, rnd), prec, rnd)
            bx1 = MUL(c, SUB(MUL(xh, Md1, prec, rnd), Mx1, prec, rnd), prec, rnd)
            bx2 = MUL(c, SUB(MUL(xh, Md2, prec, rnd), Mx2, prec, rnd), prec, rnd)
            by0 = MUL(c, SUB(MUL(yh, Md0, prec, rnd), My0, prec, rnd), prec, rnd)
            by1 = MUL(c, SUB(MUL(yh, Md1, prec, rnd), My1, prec, rnd), prec, rnd)
            by2 = MUL(c, SUB(MUL(yh, Md2, prec, rnd), My2, prec, rnd), prec, rnd)
            rx = (bx0, bx1, bx2, SUB(MUL(bx1, d2, prec, rnd), MUL(bx2, d1, prec, rnd), prec, rnd),
                  SUB(MUL(bx2, d0, prec, rnd), MUL(bx0, d2, prec, rnd), prec, rnd),
                  SUB(MUL(bx0, d1, prec, rnd), MUL(bx1, d0, prec, rnd), prec, rnd))
            ry = (by0, by1, by2, SUB(MUL(by1, d2, prec, rnd), MUL(by2, d1, prec, rnd), prec, rnd),
                  SUB(MUL(by2, d0, prec, rnd), MUL(by0, d2, prec, rnd), prec, rnd),
                  SUB(MUL(by0, d1, prec, rnd), MUL(by1, d0, prec, rnd), prec, rnd))
            if interior:                         # ∂/∂(f, x0, y0)
                rx += (mpf_mul_int(xh, sign, prec, rnd), fone, fzero)
                ry += (mpf_mul_int(yh, sign, prec, rnd), fzero, fone)
            design.append(rx)
            design.append(ry)
            v.append(vx)
            v.append(vy)
            if newton:
                z0, z1, z2 = MUL(nM0, q, prec, rnd), MUL(nM1, q, prec, rnd), MUL(nM2, q, prec, rnd)
                zeta.append((z0, z1, z2, SUB(MUL(z1, d2, prec, rnd), MUL(z2, d1, prec, rnd), prec, rnd),
                             SUB(MUL(z2, d0, prec, rnd), MUL(z0, d2, prec, rnd), prec, rnd),
                             SUB(MUL(z0, d1, prec, rnd), MUL(z1, d0, prec, rnd), prec, rnd)))
                lx, ly = MUL(c, vx, prec, rnd), MUL(c, vy, prec, rnd)
                la = [None] * 3
                la[ix], la[iy] = lx, ly
                la[idp] = mpf_neg(ADD(MUL(lx, xh, prec, rnd), MUL(ly, yh, prec, rnd), prec, rnd))
                lam.append(la)
                ds.append((d0, d1, d2))
        rows = [list(col) for col in zip(*design)]
        if newton:
            z_cols, lam, dcols = [list(col) for col in zip(*zeta)], [list(col) for col in zip(*lam)], [list(col) for col in zip(*ds)]
        if residuals is not None:     # the residuals (v_x, v_y) of every point, as :meth:`project` computes them
            make = mp.make_mpf
            residuals.extend((make(a), make(b)) for a, b in zip(v[0::2], v[1::2]))
        u = self.u
        # the sums, in integers (:class:`_Fixed`): weights, products and sums exact, each rounded once
        bits = mp.prec + 64 + 2 * len(v).bit_length()
        R = [_Fixed.of(col, bits) for col in rows]
        V = _Fixed.of(v, bits)
        if weighted:
            w2 = _Fixed.of([w for w in self.w for _ in (0, 1)], bits)
            WR, WV = [w2.times(col) for col in R], w2.times(V)
        else:
            WR, WV = R, V
        Nr = [[None] * u for _ in range(u)]
        for i in range(u):
            for j in range(i, u):
                Nr[i][j] = Nr[j][i] = WR[i].dot(R[j])
        gr = [WR[i].dot(V) for i in range(u)]
        vtpv = WV.dot(V)
        W = rot.rates
        N, g = _congruence(W, Nr), _apply(W, gr)
        if not newton:
            return N, g, vtpv
        # from here on the mpf expressions of the second-order term, each operation its own libmp call on raw
        # values in the same order (the same numbers as those expressions; H itself is confirmed by independent
        # routes, tests/test_resection_newton.py)
        Hr = [[x._mpf_ for x in r] for r in Nr]
        Z = [_Fixed.of(col, bits) for col in z_cols]
        E = [WV.pairs(R[i]) for i in range(6)]     # per point w·(v_x·r_x + v_y·r_y)
        for i in range(6):
            for j in range(6):
                cij = E[i].dot_raw(Z[j])
                Hr[i][j] = ADD(Hr[i][j], cij, prec, rnd)
                Hr[j][i] = ADD(Hr[j][i], cij, prec, rnd)
        make = mp.make_mpf
        H = [[x._mpf_ for x in r] for r in _congruence(W, [[make(x) for x in r] for r in Hr])]
        L = [_Fixed.of(col, bits) for col in lam]
        if weighted:
            w1 = _Fixed.of(self.w, bits)
            L = [w1.times(col) for col in L]
        D = [_Fixed.of(col, bits) for col in dcols]
        L0, L1, L2 = (col.total()._mpf_ for col in L)
        Q = [L[a].dot_raw(D[b]) for a in range(3) for b in range(3)]      # Q_ab at 3·a + b
        for kk, dM in enumerate(rot.dM):          # positions × angles: −(∂M/∂t_k)ᵀ·Λ
            for j in range(3):
                s = mpf_neg(ADD(ADD(_times(dM[0][j], L0), _times(dM[1][j], L1), prec, rnd), _times(dM[2][j], L2),
                                prec, rnd))
                H[j][3 + kk] = SUB(H[j][3 + kk], s, prec, rnd)
                H[3 + kk][j] = SUB(H[3 + kk][j], s, prec, rnd)
        for (kk, ll), d2M in zip(PAIRS, rot.d2M):  # angles × angles: Σ (∂²M/∂t_k∂t_l)_ab·Q_ab (fsum: mpf_sum)
            s = mpf_sum([_times(d2M[a][b], Q[3 * a + b]) for a in range(3) for b in range(3)], prec, rnd)
            H[3 + kk][3 + ll] = SUB(H[3 + kk][3 + ll], s, prec, rnd)
            if kk != ll:
                H[3 + ll][3 + kk] = SUB(H[3 + ll][3 + kk], s, prec, rnd)
        H = [[make(x) for x in r] for r in H]
        if interior:                               # f × (positions, angles): g_j / f
            for j in range(6):
                s = g[j] / f
                H[6][j] -= s
                H[j][6] -= s
        return N, g, vtpv, H

    def second_order(self, p):
        """S = Σ w·v·∇²(x, y) (u×u), the second-order residual term: N − H of :meth:`normal`."""
        N, _, _, H = self.normal(p, newton=True)
        return N - H

    # --- the start ------------------------------------------------------------------------
    def bearing(self, i: int):
        """The unit camera-frame ray of point i (from the principal point)."""
        x, y = self.obs[i]
        r = _camera_vector(self.conv, x - self.x0, y - self.y0, self.f)
        L = _norm(r)
        return [c / L for c in r]

    def bearings(self):
        return [self.bearing(i) for i in range(len(self.obs))]

    def pose_from_rotation(self, R, S):
        published = _transpose(R) if self.conv["transpose"] else R
        sol = rotation.angles_from_matrix(self.case.convention, published)
        p = list(S) + list(sol.solutions[0])
        if self.case.interior:
            p += [self.f, self.x0, self.y0]
        return p

    def _p3p_quartic(self, idx):
        """(:meth:`_p3p_setup`, the quartic's coefficients) of the triple ``idx``, once per precision (the search
        and the refinement of its exact root both solve it)."""
        key = (mp.prec, tuple(idx))
        if key not in self._quartics:
            j, P, k = self._p3p_setup(idx)
            self._quartics[key] = (j, P, k), tuple(closed.p3p_quartic(*k))
        return self._quartics[key]

    def _p3p_setup(self, idx):
        """The triple's bearings j, points P and the quartic's inputs (a², b², c², cos α, cos β, cos γ)."""
        j = [self.bearing(i) for i in idx]
        P = [self.P[i] for i in idx]
        a2 = _dot(_sub(P[1], P[2]), _sub(P[1], P[2]))
        b2 = _dot(_sub(P[0], P[2]), _sub(P[0], P[2]))
        c2 = _dot(_sub(P[0], P[1]), _sub(P[0], P[1]))
        ca, cb, cg = _dot(j[1], j[2]), _dot(j[0], j[2]), _dot(j[0], j[1])
        return j, P, (a2, b2, c2, ca, cb, cg)

    @staticmethod
    def _p3p_distances(quartic, v, tiny):
        """The distances of the triple's points from the centre for the quartic's root v (Grunert's u), or None."""
        a2, b2, c2, ca, cb, cg = quartic
        if v <= 0 or abs(ca * v - cg) <= tiny:
            return None
        u = closed.p3p_u(a2, b2, c2, ca, cb, cg, v)[0]
        den = 1 + u * u - 2 * u * cg
        if u <= 0 or den <= 0:
            return None
        s1 = mpmath.sqrt(c2 / den)
        return [s1, u * s1, v * s1]

    def _p3p_pose(self, j, P, quartic, v, tiny, frame: list | None = None):
        """The pose of the quartic's root v (Grunert's u, the distances, the triads), or None.  ``frame``: a list
        that keeps the object triangle's frame _triad(P) for the triple's other roots (computed here, once)."""
        s = self._p3p_distances(quartic, v, tiny)
        if s is None:
            return None
        Q = [[s[k] * c for c in j[k]] for k in range(3)]
        if frame is not None and not frame:
            frame.append(_triad(P))
        R = _triad_rotation(Q, P, frame[0] if frame else None)
        S = _sub(P[0], _mat_vec(R, Q[0]))
        return self.pose_from_rotation(R, S)

    def p3p_poses(self, idx, near_real: bool = False, quick: bool = False):
        """The P3P poses of the triple ``idx`` one by one, each with its quartic root: (pose, v).

        ``near_real`` (every search of the closed-form starts): also the pose of the real part of a complex pair whose imaginary part is at most
        :data:`NEAR_REAL` of its size — near the danger cylinder the true pose is a double root, which the
        data's rounding splits into such a pair (solver fuzz, finding 12).

        ``quick`` (with ``near_real``; the search at START_DIGITS): a quartic's roots from :func:`_real_roots` (in
        integers) and, where two are real, the two of the quadratic left by dividing those out —
        :func:`_deflated_roots`; mpmath's polyroots where that does not account for every root (no real root or
        an odd count: a root of even multiplicity has no sign change), where one of them is not a root to the
        working precision (:func:`_roots_hold`) and for a lower degree."""
        (j, P, k), coeffs = self._p3p_quartic(idx)
        coeffs = list(coeffs)
        while coeffs and coeffs[0] == 0:      # a vanishing leading coefficient: a lower degree (polyroots
            coeffs.pop(0)                      # would divide by it: ZeroDivisionError without a text)
        if len(coeffs) < 2:
            return
        roots = _deflated_roots(coeffs, _real_roots(coeffs)) if quick and near_real and len(coeffs) == 5 else None
        if roots is not None and not _roots_hold(coeffs, roots):
            roots = None
        if roots is None:
            try:
                roots = mpmath.polyroots(coeffs, maxsteps=100, extraprec=mp.prec)
            except mpmath.libmp.NoConvergence:
                return
        tiny = ten_power(-(mp.dps // 2))
        frame = []           # the object triangle's frame, once, at the first root with distances (a collinear
        for root in roots:   # triple has none: its frame would divide by its zero area)
            if abs(mpmath.im(root)) > (NEAR_REAL if near_real else tiny) * (1 + abs(root)):
                continue
            if near_real and mpmath.im(root) < 0:     # one pose per pair
                continue
            v = mpmath.re(root)
            pose = self._p3p_pose(j, P, k, v, tiny, frame)
            if pose is not None:
                yield pose, v

    def p3p_refined(self, idx, v) -> list[mpmath.mpf] | None:
        """The P3P pose of the triple ``idx`` whose quartic root is near ``v`` (from a lower precision), at the
        working precision: the root refined by Newton's iteration on the quartic (quadratic from there)."""
        (j, P, k), coeffs = self._p3p_quartic(idx)
        v = mpmath.mpf(v)
        last = None
        for _ in range(12):
            q, dq = mpmath.polyval(coeffs, v, derivative=True)
            if dq == 0:
                return None
            step = abs(q / dq)
            if last is not None and step >= last:     # rounding noise: v is the root to the working precision
                break
            v -= q / dq
            last = step
            if step <= abs(v) * mp.eps:
                break
        return self._p3p_pose(j, P, k, v, ten_power(-(mp.dps // 2)))

    def _coarse_problem(self) -> "_Problem":
        """The case re-read at START_DIGITS (call it there), once: the start's precision (its geometry was checked
        at the working precision, where a small spread far from the origin still shows)."""
        if self._coarse is None:
            self._coarse = _Problem(self.case, checked=True, geometry_checked=True)
        return self._coarse

    def rms(self, p):
        res = self.residuals(p)
        return mpmath.sqrt(mpmath.fsum(vx * vx + vy * vy for vx, vy in res) / len(res))

    def extent(self):
        """The image's size: the largest |image coordinate| plus f (the unit of image residuals)."""
        return max(abs(v) for xy in self.obs for v in xy) + abs(self.f)

    def cost(self, p):
        """(points behind the camera, vᵀPv) at p."""
        return self.fit(p)[0]

    def start_cost(self, start):
        """:meth:`cost` of a closed-form start as the search that found it computed it (at START_DIGITS, on the
        problem read there: :meth:`closed_form_starts` fitted every candidate, and :meth:`fit` remembers it); of any other
        pose at the working precision.  It ranks starts, which need no more digits than they were found with."""
        coarse = self._coarse
        if coarse is not None and mp.dps > START_DIGITS:
            with mp.workdps(START_DIGITS):
                if (mp.prec, tuple(start)) in coarse._fits:
                    return coarse.cost(start)
        return self.cost(start)

    def fit(self, p):
        """(:meth:`cost`, the rms image residual) from one projection (remembered with it, per pose and precision:
        a start is ranked by the search and again among the rivals)."""
        key = (mp.prec, tuple(p))
        if key not in self._fits:
            self._fits[key] = self._fit(p)
        return self._fits[key]

    def _fit(self, p):
        res, front = self.project(p)
        behind = sum(1 for ok in front if not ok)
        sq = [vx * vx + vy * vy for vx, vy in res]
        return (behind, mpmath.fsum(w * e for w, e in zip(self.w, sq))), mpmath.sqrt(mpmath.fsum(sq) / len(res))

    def triples(self):
        if self._triples is None or self._triples[0] != mp.prec:
            self._triples = (mp.prec, self._spread_triples())
        return self._triples[1]

    def _spread_triples(self):
        n = len(self.P)
        if n <= 7:
            chosen = list(range(n))
        else:   # farthest-point sampling from the centroid: a deterministic, well-spread subset
            c = [mpmath.fsum(p[i] for p in self.P) / n for i in range(3)]

            def dist2(a, b):
                d0, d1, d2 = a[0] - b[0], a[1] - b[1], a[2] - b[2]
                return d0 * d0 + d1 * d1 + d2 * d2
            chosen = [max(range(n), key=lambda i: (dist2(self.P[i], c), -i))]
            nearest = [dist2(P, self.P[chosen[0]]) for P in self.P]   # squared distance to the nearest chosen point
            while len(chosen) < 7:
                nxt = max((i for i in range(n) if i not in chosen), key=lambda i: (nearest[i], -i))
                chosen.append(nxt)
                nearest = [min(a, dist2(P, self.P[nxt])) for a, P in zip(nearest, self.P)]
        triples = list(itertools.combinations(sorted(chosen), 3))
        # the area |(P_b − P_a) × (P_c − P_a)| by _norm(_cross(_sub, _sub))'s libmp calls, each difference once
        prec, rnd = mp._prec_rounding
        MUL, SUB = mpf_mul, mpf_sub
        diffs: dict = {}

        def diff(a, b):
            if (a, b) not in diffs:
                diffs[a, b] = [SUB(self.P[b][i]._mpf_, self.P[a][i]._mpf_, prec, rnd) for i in range(3)]
            return diffs[a, b]

        def area(t):
            (u0, u1, u2), (w0, w1, w2) = diff(t[0], t[1]), diff(t[0], t[2])
            c0 = SUB(MUL(u1, w2, prec, rnd), MUL(u2, w1, prec, rnd), prec, rnd)
            c1 = SUB(MUL(u2, w0, prec, rnd), MUL(u0, w2, prec, rnd), prec, rnd)
            c2 = SUB(MUL(u0, w1, prec, rnd), MUL(u1, w0, prec, rnd), prec, rnd)
            squares = [MUL(c0, c0, prec, rnd), MUL(c1, c1, prec, rnd), MUL(c2, c2, prec, rnd)]
            return mp.make_mpf(mpf_sqrt(mpf_sum(squares, prec, rnd), prec, rnd))
        triples.sort(key=lambda t: (-area(t), t))
        return triples[:START_TRIPLES]

    def user_start(self) -> list[mpmath.mpf] | None:
        if self.case.initial_position is None:
            return None
        p = [to_mpf(v) for v in self.case.initial_position] + [a.radians() for a in self.case.initial_angles]
        if self.case.interior:
            p += [self.f, self.x0, self.y0]
        return p

    def starts(self) -> list[list[mpmath.mpf]]:
        user = self.user_start()
        return [user] if user is not None else self.closed_form_starts()

    def closed_form_starts(self, every: bool = False) -> list[list[mpmath.mpf]]:
        """The P3P poses over well-spread triples, best first (see the module doc).  ``every``: the poses of
        every triple (:data:`START_TRIPLES`), at the working precision, with no early stop and no refinement."""
        # A start needs no more than START_DIGITS: Gauss–Newton converges quadratically from it at the
        # working precision (the same problem, re-read at that precision, is refined from there).
        outer = mp.dps
        # ``every`` works at the working precision: near a double root of the quartic (a telephoto plane) a real
        # root's imaginary part at 25 digits exceeds the 10^(−dps/2) that tells it from a complex one, and the
        # pose that fits exactly is lost (solver fuzz, finding 12)
        low = outer if every else min(outer, START_DIGITS)
        with mp.workdps(low):
            # checked at the working precision
            coarse = self if outer <= low else self._coarse_problem()
            candidates, fits, origins = [], [], []
            extent = coarse.extent()
            # error-free data (a pose fits every point to 10^-EXACT_START of the extent: the start's own
            # precision limits it, not the data): its quartic root is refined at the working precision, where
            # the pose is the solution already and one iteration confirms it; the other poses are not needed
            # (only the best start is iterated from with more than three points).  Noisy data keep the start.
            refine = outer > START_DIGITS and len(coarse.P) > 3 and not every
            exact = None
            for t in coarse.triples():
                for pose, v in coarse.p3p_poses(t, near_real=True, quick=not every):
                    candidates.append(pose)
                    origins.append((t, v))
                    fits.append(coarse.fit(pose))
                    (behind, _), rms = fits[-1]
                    if refine and behind == 0 and rms <= extent / 10**EXACT_START:
                        exact = len(fits) - 1
                        break
                # a pose that already reprojects every point to 1e-4 of the image extent is a good enough
                # start; other triples are tried only when no pose of those so far does
                if not every and (exact is not None or any(cost[0] == 0 and rms <= extent / 10**4 for cost, rms in fits)):
                    break
            if not candidates:
                raise EOError("degenerate-geometry", "no closed-form start: the control points do not determine a pose "
                              "(all behind the camera, or on a critical configuration)")
            scored = sorted(((fit[0], k) for k, fit in enumerate(fits)), key=lambda t: (t[0], t[1]))
            if scored[0][0][0] == len(coarse.P):
                raise EOError("degenerate-geometry", "every closed-form pose puts the control points behind the camera")
            if exact is not None:   # first: the pose refined below
                scored = [(fits[exact][0], exact)] + [t for t in scored if t[1] != exact]
            ordered = [candidates[k] for _, k in scored]
        out = [[mpmath.mpf(v) for v in c] for c in ordered]
        if exact is not None:
            refined = self.p3p_refined(*origins[exact])
            if refined is not None:
                got = self.cost(refined)
                if got[0] == 0 and got[1] <= fits[exact][0][1]:   # it fits at least as well as the coarse pose
                    out[0] = self.exact_start = refined
        return out


def _deflated_roots(coeffs, real: list) -> list | None:
    """Every root of the quartic ``coeffs`` (highest degree first, the first nonzero) from its ``real`` roots
    (:func:`_real_roots`, each once): those and, with two found, the two roots of the quadratic left by
    dividing out (v − r₁)(v − r₂) — a complex pair (mpc) or two real roots that have no sign change between
    them (a double root split by less than the working precision); None for any other count (a quartic with
    no sign change, an odd count or another degree), where the caller finds the roots by mpmath.polyroots."""
    if len(coeffs) != 5 or len(real) not in (2, 4):
        return None
    if len(real) == 4:
        return list(real)
    r1, r2 = real
    s, q = r1 + r2, r1 * r2
    a = coeffs[0]                                   # synthetic division by v² − s·v + q
    b = coeffs[1] + s * a
    c = coeffs[2] + s * b - q * a
    disc = b * b - 4 * a * c
    if disc >= 0:
        w = mpmath.sqrt(disc)
        return [r1, r2, (-b - w) / (2 * a), (-b + w) / (2 * a)]
    re, im = -b / (2 * a), mpmath.sqrt(-disc) / abs(2 * a)
    return [r1, r2, mpmath.mpc(re, im), mpmath.mpc(re, -im)]


#: the backward error :func:`_roots_hold` allows a quick root, in units of the working precision's eps (the golden cases'
#: 2,352 start quartics: median 0.13, 99 % 9.9, 99.9 % 258; the 5 above it take polyroots)
ROOT_BACKWARD_ULPS = 2**8


def _roots_hold(coeffs, roots) -> bool:
    """Whether every one of ``roots`` is a root of ``coeffs`` to the working precision: |p(z)| ≤
    ROOT_BACKWARD_ULPS·eps·Σ|c_i|·|z|^(n−i) (z is an exact root of coefficients moved by that share).  The integer
    real roots are resolved in a unit above the largest root, so a root many orders smaller keeps few of its bits,
    and dividing out a pair that holds a huge root leaves a quadratic with fewer still (the quartic's leading
    coefficient nearly 0: a camera near a triple's equal-angle surface); there mpmath's polyroots is used."""
    bound = ROOT_BACKWARD_ULPS * mp.eps
    size = [abs(c) for c in coeffs]
    return all(abs(mpmath.polyval(coeffs, z)) <= bound * mpmath.polyval(size, abs(z)) for z in roots)


def _real_roots(coeffs) -> list:
    """The real roots of the polynomial ``coeffs`` (highest degree first, mpf, the first nonzero), ascending, to
    about the working precision — in integers: with v = 2^k·y (|roots| < 2^k, Fujiwara's bound) and the
    coefficients of y scaled to at most one, as integers with F = prec + 64 fractional bits, every root is
    isolated between consecutive roots of the derivative (recursively; Gauss–Lucas keeps them inside the
    bound) where the polynomial changes sign, and found there by Newton's iteration kept inside the bracket
    by bisection, to 2^−prec of the unit (at most :data:`_ROOT_STEPS` steps).  A root of even multiplicity (no sign
    change) is not found; the caller (:func:`_deflated_roots`, then :meth:`_Problem.p3p_poses`) then falls back to
    mpmath's polyroots."""
    lead = coeffs[0]
    deg = len(coeffs) - 1
    # Fujiwara's bound |root| ≤ 2·max |a_i/a_0|^(1/i), as a power of two (mag: |x| < 2^mag, within one)
    k = 2 + max((-(-int(mpmath.mag(c / lead)) // i) for i, c in enumerate(coeffs[1:], 1) if c != 0), default=0)
    scaled = [mpmath.ldexp(c, k * (deg - i)) for i, c in enumerate(coeffs)]
    e = int(mpmath.mag(max(abs(c) for c in scaled)))
    F = mp.prec + 64
    C = [_to_fixed(c, F - e) for c in scaled]
    return [mpmath.ldexp(mpmath.mpf(y), k - F) for y in _fixed_roots(C, F)]


def _to_fixed(v, shift: int) -> int:
    """⌊v·2^shift⌋ towards zero (v an mpf)."""
    sign, man, exp, _ = v._mpf_
    m = int(man) << (exp + shift) if exp + shift >= 0 else int(man) >> -(exp + shift)
    return -m if sign else m


def _fixed_value(C, x: int, F: int) -> tuple[int, int]:
    """(p(x), p′(x)) of the integer polynomial C at x, F fractional bits (Horner)."""
    p, q = C[0], 0
    for c in C[1:]:
        q = ((q * x) >> F) + p
        p = ((p * x) >> F) + c
    return p, q


#: Newton's steps (with bisection) per root in :func:`_fixed_roots`: quadratic convergence needs ~log2(bits)
#: once inside its basin; a root that takes more (a nearly double one) is left where it is — the caller's fit
#: test then refuses it — so that the cost stays bounded at any precision
_ROOT_STEPS = 200


def _fixed_roots(C, F: int) -> list[int]:
    """The real roots in (−1, 1) of the integer polynomial C (F fractional bits), ascending (:func:`_real_roots`)."""
    deg = len(C) - 1
    if deg < 1:
        return []
    one, tol = 1 << F, 1 << (F - mp.prec)
    crit = _fixed_roots([c * (deg - i) for i, c in enumerate(C[:-1])], F) if deg > 1 else []
    pts = [-one] + [x for x in crit if -one < x < one] + [one]
    vals = [_fixed_value(C, x, F)[0] for x in pts]
    out = []
    for a, b, fa, fb in zip(pts, pts[1:], vals, vals[1:]):
        if fa == 0:
            if a != -one and (not out or out[-1] != a):
                out.append(a)
            continue
        if fb == 0 or (fa < 0) == (fb < 0):
            continue
        x = (a + b) // 2
        for _ in range(_ROOT_STEPS):
            fx, dx = _fixed_value(C, x, F)
            if fx == 0:
                break
            if (fx < 0) == (fa < 0):
                a = x
            else:
                b = x
            nx = x - (fx << F) // dx if dx != 0 else (a + b) // 2
            if not a < nx < b:
                nx = (a + b) // 2
            if abs(nx - x) <= tol or b - a <= tol:     # within the working precision of the unit: done
                x = nx
                break
            x = nx
        out.append(x)
    return out


#: Newton's step is taken where H is positive definite and the step is at most this many times as long
#: as the Gauss–Newton step (the quadratic model of vᵀPv is trusted there); else the Gauss–Newton step
NEWTON_TRUST = 2


def _cholesky_solve(A, b):
    """x with A·x = b for a symmetric positive definite A (lists, Cholesky); None when A is not
    positive definite (a pivot ≤ 0)."""
    # on mpmath's raw values: each step the mpf expression's own libmp calls, in its order (fsum of the
    # rounded products: mpf_sum), so the same numbers as (A[j][j] − fsum(L[j][k]·L[j][k] …)) and so on
    prec, rnd = mp._prec_rounding
    MUL, SUB, DIV = mpf_mul, mpf_sub, mpf_div
    n = len(b)
    A = [[a._mpf_ for a in row] for row in A]
    b = [c._mpf_ for c in b]
    L = [[fzero] * n for _ in range(n)]
    for j in range(n):
        Lj = L[j]
        s = SUB(A[j][j], mpf_sum([MUL(Lj[k], Lj[k], prec, rnd) for k in range(j)], prec, rnd), prec, rnd)
        if mpf_sign(s) <= 0:
            return None
        d = Lj[j] = mpf_sqrt(s, prec, rnd)
        for i in range(j + 1, n):
            Li = L[i]
            Li[j] = DIV(SUB(A[i][j], mpf_sum([MUL(Li[k], Lj[k], prec, rnd) for k in range(j)], prec, rnd), prec, rnd),
                        d, prec, rnd)
    y = [fzero] * n
    for i in range(n):
        y[i] = DIV(SUB(b[i], mpf_sum([MUL(L[i][k], y[k], prec, rnd) for k in range(i)], prec, rnd), prec, rnd),
                   L[i][i], prec, rnd)
    x = [fzero] * n
    for i in reversed(range(n)):
        x[i] = DIV(SUB(y[i], mpf_sum([MUL(L[k][i], x[k], prec, rnd) for k in range(i + 1, n)], prec, rnd), prec, rnd),
                   L[i][i], prec, rnd)
    return [mp.make_mpf(c) for c in x]


def linearised_step(prob: "_Problem", p: list, newton: bool = False) -> tuple:
    """[L] Q8, one correction: the normal equations N·δ = g at the pose p, solved; returns
    (N, g, vᵀPv, δ, p + δ).

    ``newton``: Newton's step H·δ = g instead (H = N − S, S the second-order residual term,
    :meth:`_Problem.normal`) where H is positive definite and that step is at most
    :data:`NEWTON_TRUST` times as long as the Gauss–Newton one.  Gauss–Newton converges only linearly
    where the residuals are not small (its rate grows with them); Newton's step quadratically."""
    N, g, vtpv, delta, nxt = _step(prob, p, newton)
    return mpmath.matrix(N), mpmath.matrix(g), vtpv, mpmath.matrix(delta), nxt


def _step(prob: "_Problem", p: list, newton: bool = False, residuals: list | None = None) -> tuple:
    """:func:`linearised_step` on lists (N, g, vᵀPv, δ, p + δ): the iteration's own form (``residuals``: as
    :meth:`_Problem.sums`)."""
    res = residuals if residuals is not None else []
    out = prob.sums(p, newton=newton, residuals=res)
    N, g, vtpv = out[:3]
    delta = _solved(N, g, out[3] if newton else None)
    nxt = [a + d for a, d in zip(p, delta)]
    prob.last_step = (mp.prec, tuple(nxt), N, vtpv, res, max(abs(x) for x in delta))
    return N, g, vtpv, delta, nxt


def _solved(N, g, H=None) -> list:
    """The Gauss–Newton correction N·δ = g, or with H Newton's H·δ = g where H is positive definite and that
    step is at most :data:`NEWTON_TRUST` times as long (:func:`linearised_step`)."""
    delta = _cholesky_solve(N, g)
    if delta is None:
        raise EOError("degenerate-geometry", "the normal matrix is singular: the points do not determine the pose")
    if H is not None:
        step = _cholesky_solve(H, g)
        if step is not None and max(abs(x) for x in step) <= NEWTON_TRUST * max(abs(x) for x in delta):
            delta = step
    return delta


def _confirm_step(prob: "_Problem", p: list, newton: bool, residuals: list, front: list) -> tuple:
    """One correction of the certification's higher run (:func:`gauss_newton` ``confirm``), which starts at the
    lower run's solution: (N, vᵀPv, δ, p + δ, L).

    Newton's step (``newton``, the first correction) is taken where H is positive definite and the step is
    within 10^(−dps/4) of the scale — from the lower run's least-squares pose it is of the order of that run's
    rounding, so the comparison with the Gauss–Newton step (:func:`_step`'s trust rule, a second solve) is not
    needed; anything else takes :func:`_step`'s route.  A Gauss–Newton correction is solved with the Cholesky
    factor L of N (symmetric.cholesky), which the statistics reuse for N⁻¹ (L None: :func:`_cholesky_solve`)."""
    out = prob.sums(p, newton=newton, residuals=residuals, front=front)
    N, g, vtpv = out[:3]
    L = None
    if newton:
        delta = _cholesky_solve(out[3], g)
        near = ten_power(-(mp.dps // 4)) * (1 + max(abs(a) for a in p))
        if delta is None or max(abs(x) for x in delta) > near:
            delta = _solved(N, g, out[3])
    else:
        L = symmetric.cholesky(N)
        delta = symmetric.cholesky_solve(L, g) if L is not None else _solved(N, g)
    return N, vtpv, delta, [a + d for a, d in zip(p, delta)], L


def gauss_newton(prob: _Problem, p: list[mpmath.mpf], newton: bool = True,
                 confirm: list | None = None, keep: list | None = None) -> tuple[list[mpmath.mpf], int, list[mpmath.mpf], bool]:
    """[L] Q8: iterate the linearised least squares from p. Returns (p, iterations, history, converged).

    Stops when max|δ| ≤ 10^(8 − dps)·(1 + max|p|).  ``newton`` (the default): each correction is
    Newton's where the quadratic model is trusted (:func:`linearised_step`), so that noisy data
    converge quadratically too (Gauss–Newton alone: linearly, 11–17 iterations at 60 digits); the
    fixed point is the same, g = AᵀPv = 0 (∇vᵀPv = 0), so is the least-squares pose.

    ``confirm`` (a list; the certification's higher run, from the lower run's pose): every correction after
    the first is Gauss–Newton's — the first one's Newton step has brought p to the square of the lower run's
    error, far below what the lower run can certify, where the two steps differ by less than that — and the
    list receives the last correction's (N, vᵀPv, residuals, the Cholesky factor of N or None, the points in
    front) for the statistics (:func:`_statistics`) and the final check (:func:`_warm`): :func:`_confirm_step`.
    ``keep`` (a list) receives the normal matrix N of the last correction (at the pose before the last step)."""
    history = []
    for it in range(1, MAX_ITERATIONS + 1):
        if confirm is not None:
            res, front = [], []
            N, vtpv, delta, p, L = _confirm_step(prob, p, newton and it == 1, res, front)
            confirm[:] = [(N, vtpv, res, L, front)]
        else:
            N, _, vtpv, delta, p = _step(prob, p, newton)
        if keep is not None:
            keep[:] = [N]
        step = max(abs(delta[i]) for i in range(prob.u))
        history.append(step)
        if step <= ten_power(8 - mp.dps) * (1 + max(abs(a) for a in p)):
            return p, it, history, True
    return p, MAX_ITERATIONS, history, False


def _unknown_names(prob: _Problem) -> list[str]:
    names = ["X_S", "Y_S", "Z_S", *prob.conv["angles"]]
    return names + (["f", "x0", "y0"] if prob.case.interior else [])


def _statistics(prob: _Problem, p, sums: tuple | None = None, carry: dict | None = None) -> dict:
    """σ0, covariance, correlations, condition number, residuals at p.  ``sums``: (N, vᵀPv, residuals[, the
    Cholesky factor of N or None]) already computed (at p, or at a pose closer to it than the working precision
    resolves in what is published);
    ``carry`` (:func:`solve`'s): receives the extreme eigenvalues of the scaled N under ``"spectrum"``, and
    where it holds them (the lower run's) the iteration for them starts beside them."""
    L = None
    if sums is None:
        sums = _sums_of_last_step(prob, p)
    if sums is None:
        res = []
        N, _, vtpv = prob.sums(p, residuals=res)
    else:
        N, vtpv, res = sums[:3]
        L = sums[3] if len(sums) > 3 else None
    n = len(prob.P)
    r = 2 * n - prob.u
    try:
        Q = symmetric.spd_inverse(N, L)
    except ZeroDivisionError:       # converged, but the normal matrix is singular there (e.g. f, x0, y0 from a plane)
        raise _rank_verdict(prob, p, "at the solution") from None
    sigma0 = mpmath.sqrt(vtpv / r) if r > 0 else None
    names = _unknown_names(prob)
    std = {k: sigma0 * mpmath.sqrt(Q[i][i]) for i, k in enumerate(names)} if sigma0 is not None else None
    std_arcsec = {k: v * 648000 / mpmath.pi for k, v in std.items() if k in prob.conv["angles"]} if std else None
    # Q is exactly symmetric, so (i, j) and (j, i) are the same operations: the upper triangle, mirrored
    u = len(names)
    # Q_ij / √(Q_ii·Q_jj) on raw values, the mpf expression's libmp calls
    prec, rnd = mp._prec_rounding
    Qr = [[x._mpf_ for x in row] for row in Q]
    rho = [[None] * u for _ in range(u)]
    for i in range(u):
        for j in range(i, u):
            rho[i][j] = rho[j][i] = mp.make_mpf(mpf_div(Qr[i][j], mpf_sqrt(mpf_mul(Qr[i][i], Qr[j][j], prec, rnd),
                                                                           prec, rnd), prec, rnd))
    corr = {a: {b: rho[i][j] for j, b in enumerate(names)} for i, a in enumerate(names)}
    scaled = _unit_diagonal(N, prob.u)
    smallest, largest = symmetric.extreme_eigenvalues(scaled, semidefinite=True,
                                                      near=carry.get("spectrum") if carry else None)
    if carry is not None:
        carry["spectrum"] = (smallest, largest)
    if not smallest > 0:            # N positive definite to its Cholesky test, yet a smallest eigenvalue of 0
        raise _rank_verdict(prob, p, "at the solution")
    cond = largest / smallest
    return {
        "sigma0": sigma0, "redundancy": str(r), "std": std, "std_arcsec": std_arcsec, "correlations": corr, "condition_number": cond,
        "residuals": {pid: {"vx": vx, "vy": vy} for pid, (vx, vy) in zip(prob.ids, res)},
    }


def _sums_of_last_step(prob: _Problem, p) -> tuple | None:
    """(N, vᵀPv, residuals) for the statistics at p: N of the correction that reached p (:func:`_step`) where that
    correction was at most 10^(3 − dps) of the scale — p then differs from the pose N was summed at by a few
    units of the working precision's last place, and N (hence N⁻¹, the correlations, the condition number) by a
    relative 10^(3 − dps), less than its own rounding moves the published statistics; the residuals and vᵀPv,
    which change to first order with the pose, at p itself (:meth:`_Problem.project` with the rotation of
    :meth:`_Problem.sums`, and :meth:`_Problem.vtpv`: the numbers sums() would give).
    Error-free data: one correction from the refined closed-form start.  None otherwise (noisy data end with a
    correction of the square of the previous error, ~10⁻⁵⁰: everything is summed at p)."""
    last = prob.last_step
    if last is None or last[0] != mp.prec or last[1] != tuple(p):
        return None
    if last[5] > ten_power(3 - mp.dps) * (1 + max(abs(a) for a in p)):
        return None
    res = prob.project(p, M=prob.rotation(p).M)[0]     # with sums()'s M: its residuals, bit for bit
    return last[2], prob.vtpv(res), res


def _pose_result(prob: _Problem, p) -> dict:
    names = prob.conv["angles"]
    published = rotation.matrix_from_angles(prob.case.convention, p[3:6])
    # report the angles in the registry's principal range
    sol = rotation.angles_from_matrix(prob.case.convention, published)
    angles = sol.solutions[0]
    out = {
        "position": dict(zip("XYZ", p[:3])),
        "angles": {k: angle_value(a) for k, a in zip(names, angles)},
        "rotation_matrix": [list(row) for row in published],
    }
    if prob.case.interior:
        out["interior"] = {"f": p[6], "x0": p[7], "y0": p[8]}
    return out


def _same_pose(a, b, scale) -> bool:
    tol = ten_power(-(mp.dps // 2))
    return (max(abs(x - y) for x, y in zip(a[:3], b[:3])) <= tol * scale
            and all(abs(mpmath.sin((x - y) / 2)) <= tol for x, y in zip(a[3:6], b[3:6])))


def solve(case: ResectionCase, method: str = "gauss-newton", warm: list | None = None, full: bool = True,
          checked: bool = False, carry: dict | None = None) -> dict:
    """Resection at the working precision (certify the result). ``method``: gauss-newton | separate.

    ``full=False``: the pose and σ0 only, no covariance, correlations, condition number or residuals
    (what the golden families publish; the same digits).

    ``warm``: a pose (exact rationals, e.g. the same case's solution at a lower precision) to start from
    instead of the closed-form start; the answer is the same fixed point, reached in fewer iterations.
    Not used with three points (every P3P pose is followed there).

    ``checked``: the caller has run :func:`validate_case` on ``case`` (with its digits).

    ``carry``: what the certification's two runs pass on (:func:`resect_certified`): the first run leaves the
    extreme eigenvalues of its scaled normal matrix there; with ``carry["confirm"]`` (the second run, ``warm``
    the first run's pose) the geometry is not checked again (it passed at the first run's looser thresholds),
    the corrections after the first are Gauss–Newton's (:func:`gauss_newton`), the statistics reuse the last
    correction's sums and start the eigenvalues beside the first run's: all of it moves the second run's
    values by far less than the first run's error, which decides the certified digits."""
    if method not in ("gauss-newton", "separate"):
        raise EOError("usage", f"unknown method {method!r}; use gauss-newton or separate")
    if not checked:
        validate_case(case, method)
    confirm = bool(carry and carry.get("confirm"))
    prob = _Problem(case, checked=True, geometry_checked=confirm)
    scale = 1 + max(abs(x) for P in prob.P for x in P)
    if len(prob.P) == 3 and not case.interior and case.initial_position is None:
        starts = prob.closed_form_starts()
        solutions = []
        for s in starts:
            p, it, hist, ok = gauss_newton(prob, s)
            if ok and prob.cost(p)[0] == 0 and not any(_same_pose(p, q[0], scale) for q in solutions):
                solutions.append((p, it, hist))
        if not solutions:
            raise EOError("not-converged", "no P3P pose refines to a fit of the three points")
        solutions.sort(key=lambda s: [short_text(v, 20) for v in s[0][:3]])
        p, it, hist = solutions[0]
        out = _assemble(prob, p, it, hist, method="gauss-newton")
        out["ambiguous"] = len(solutions) > 1
        out["solutions"] = [_pose_result(prob, s[0]) for s in solutions]
        return out
    start, p, it, hist, notes = _warm(prob, warm, carry if confirm else None) if warm is not None else (None,) * 5
    if start is None:
        start, p, it, hist, notes = _refine(prob)
    if carry is not None and not confirm:
        carry["residuals_vanish"] = _residuals_vanish(prob, p)
    if method == "gauss-newton":
        out = _assemble(prob, p, it, hist, method, full, carry)
    else:
        try:
            out = separate(prob, start, p, full)
        except EOError as exc:
            # a user's start that Gauss–Newton refined to the best fit may still lie where the equal-angle
            # equations (9.1) have another root or a singular matrix (e.g. mirrored through the points)
            if exc.code not in ("degenerate-geometry", "not-converged") or start != prob.user_start():
                raise
            out = separate(prob, prob.closed_form_starts()[0], p, full)
            notes = list(notes) + [_start_warning("the equal-angle iteration (9.1) from the initial position failed "
                                                  f"({exc.message})")]
    out["start"] = Info(notes)
    out[POSE_KEY] = Info([fraction_of(v) for v in p])
    return out


def _residuals_vanish(prob: _Problem, p) -> bool:
    """Whether every residual at p is at most 10^(5 − dps) of the image extent: then Newton's second-order
    term S (proportional to the residuals) changes a correction δ of the next precision's run, started at p,
    by at most ~10^(5 − dps)·|δ| — below that run's own rounding for |δ| ≈ 10^(−dps) — so that run's
    Gauss–Newton step is Newton's (:func:`_warm`)."""
    bound = ten_power(5 - mp.dps) * prob.extent()
    return all(abs(vx) <= bound and abs(vy) <= bound for vx, vy in prob.residuals(p))


#: the key under which :func:`solve` leaves its least-squares pose (exact rationals, an :class:`Info`
#: leaf: not published) for a warm start at the next precision
POSE_KEY = "_pose"


def _warm(prob: _Problem, warm: list, carry: dict | None = None):
    """Gauss–Newton (Newton's step where it converges only linearly) from a lower precision's solution;
    (None, …) when that does not end at a pose facing every point (then the cold route is taken).
    ``carry``: the certification's second run (:func:`solve`); it receives the last correction's sums."""
    start = [to_mpf(v) for v in warm]
    last = [] if carry is not None else None
    newton = not (carry or {}).get("residuals_vanish", False)
    try:
        p, it, hist, ok = gauss_newton(prob, start, newton=newton, confirm=last)
    except EOError:
        return (None,) * 5
    # the points in front: at p (the certification's second run: at the last correction's pose, whose sums
    # decided it; the correction is far below the first run's rounding, which found every point in front)
    if not ok or not all(last[0][4] if last else prob.in_front(p)):
        return (None,) * 5
    if last:
        carry["sums"] = last[0][:4]
    return start, p, it, hist, []


def max_points(method: str, digits: int = BUDGET_DIGITS) -> int:
    """The most control points solved by ``method`` at ``digits`` (docs/limits.md)."""
    shrink = Fraction(BUDGET_DIGITS, max(digits, BUDGET_DIGITS)) ** 2
    # both are O(n): separate runs Gauss–Newton first (its difference from it is published), then the
    # (9.1) iteration, whose sums over all pairs are sums over points (q9_normal), in plain mpf: a lower limit
    base = MAX_POINTS_SEPARATE if method == "separate" else MAX_POINTS
    return max(int(base * shrink), 6)


def validate_case(case: ResectionCase, method: str = "gauss-newton", digits: int = BUDGET_DIGITS) -> None:
    """Refuse, before any division, what the oracle cannot solve honestly (thresholds: module constants).

    ``too-large`` (points), ``too-few-points`` (separate with 3), ``out-of-range`` (f, weights,
    scales), ``bad-case`` (a weight that is not positive), ``degenerate-geometry`` (every image point
    on the principal point).
    """
    n = len(case.points)
    limit = max_points(method, digits)
    if n > limit:
        raise EOError("too-large", f"points: {n} control points; {method} at {digits} digits solves at most {limit} "
                      "(docs/limits.md)")
    if method == "separate" and n < MIN_POINTS_SEPARATE:
        raise EOError("too-few-points", f"the separate determination needs at least {MIN_POINTS_SEPARATE} points, got {n} "
                      "(with 3 the equal-angle equations have several solutions; use gauss-newton, which lists them)")
    if n == 0:
        raise EOError("too-few-points", "no control points")
    if case.f <= 0:
        raise EOError("out-of-range", f"camera.f: the principal distance must be positive, got {_brief(case.f)} "
                      "(the convention's depth sign sets the direction of the camera axis)")
    extent = max(max(abs(p.image[0] - case.x0), abs(p.image[1] - case.y0)) for p in case.points)
    if extent > FOCAL_RATIO * case.f:
        raise EOError("out-of-range", f"camera.f = {_brief(case.f)} is below 1/{FOCAL_RATIO} of the image coordinates "
                      f"(up to {_brief(extent)} from the principal point): a field of view beyond 179.9998°")
    if extent == 0:
        raise EOError("degenerate-geometry", "every image point lies on the principal point: one ray, no pose")
    if extent * PARALLEL_RATIO < case.f:
        raise EOError("out-of-range", f"camera.f = {_brief(case.f)} exceeds 10^12 times the image coordinates "
                      f"(at most {_brief(extent)}): every ray is parallel to the camera axis to 12 digits")
    for i, p in enumerate(case.points):
        if p.weight <= 0:
            raise EOError("bad-case", f"points[{i}].weight: weights must be positive, got {_brief(p.weight)}")
    weights = [p.weight for p in case.points]
    if max(weights) > WEIGHT_RATIO * min(weights):
        raise EOError("out-of-range", f"points: the weights span {_brief(max(weights) / min(weights))}; at most "
                      f"10^12 between the largest and the smallest (one point would outweigh the rest to the working precision)")
    coords = [c for p in case.points for c in p.object]
    big = max(abs(c) for c in coords)
    if big > OBJECT_MAX:
        raise EOError("out-of-range", f"points: an object coordinate of {_brief(big)}; at most 10^15 in magnitude "
                      "(express the object in a larger unit, or reduce the coordinates to a nearby origin)")
    # the spread around the centroid, exactly, in integers over the common denominator of the coordinates
    den = math.lcm(*(c.denominator for p in case.points for c in p.object))
    ints = [[c.numerator * (den // c.denominator) for c in p.object] for p in case.points]
    sums = [sum(q[i] for q in ints) for i in range(3)]
    spread2 = Fraction(max(sum((n * q[i] - sums[i]) ** 2 for i in range(3)) for q in ints), (n * den) ** 2)
    if n > 1 and spread2 != 0 and (spread2 < OBJECT_SPREAD_MIN ** 2 or big ** 2 > OBJECT_OFFSET_RATIO ** 2 * spread2):
        raise EOError("out-of-range", f"points: the control points spread over {_brief(spread2, sqrt=True)} object units "
                      f"around coordinates up to {_brief(big)}; the spread must be at least 10^-12 and at least "
                      "10^-15 of the largest coordinate (reduce the coordinates to a nearby origin, or change the unit)")


def _brief(q: Fraction, sqrt: bool = False) -> str:
    with mp.workdps(15):
        v = to_mpf(q)
        return short_text(mpmath.sqrt(v) if sqrt else v, 6)


def _start_problem(prob: _Problem, p) -> str | None:
    """Why a user start cannot be iterated from (or None): on a control point, not facing every point."""
    spread = max(_norm(_sub(P, prob.P[0])) for P in prob.P)
    tiny = ten_power(-(mp.dps // 2))
    near = min(range(len(prob.P)), key=lambda i: _norm(_sub(prob.P[i], p[:3])))
    if _norm(_sub(prob.P[near], p[:3])) <= tiny * spread:
        return f"the initial position lies on control point {prob.ids[near]!r}"
    Md = prob.camera_rotation(p)[prob.layout[2]]        # the depths, before project() divides by them
    depth = [abs(_dot(Md, _sub(P, p[:3]))) for P in prob.P]
    flat = min(range(len(prob.P)), key=depth.__getitem__)
    if depth[flat] <= tiny * spread:
        return f"control point {prob.ids[flat]!r} lies in the camera's principal plane (depth 0) at the initial pose"
    behind = sum(1 for ok in prob.in_front(p) if not ok)
    if behind:
        return f"{behind} of {len(prob.P)} control points lie behind the camera at the initial pose (upside down?)"
    return None


def _start_warning(reason: str) -> dict:
    return {"code": "start-replaced", "message": f"{reason}; the closed-form (P3P) start was used instead"}


def _refine(prob: _Problem):
    """Gauss–Newton from the user's start if it is sound and reaches the best fit, else from the closed form.

    Returns (start, p, iterations, history, notes); ``notes`` are warnings (``start-replaced``).
    The user's minimum is compared with the minimum reached by the closed-form route
    (:func:`_closed_route`), not with the closed-form start: a start near the truth of an
    ill-conditioned configuration may stop in a local minimum that fits better than the closed-form
    start but worse than where that start leads (solver fuzz, finding 12).
    """
    user = prob.user_start()
    reason = None
    mine = None
    if user is not None:
        reason = _start_problem(prob, user)
        if reason is None:
            try:
                p, it, hist, ok = gauss_newton(prob, user)
            except EOError as exc:
                if exc.code != "degenerate-geometry":
                    raise
                ok, reason = False, "the normal matrix became singular on the way from the initial pose"
            else:
                if not ok:
                    reason = f"no convergence in {MAX_ITERATIONS} iterations from the initial pose"
                elif not all(prob.in_front(p)):
                    reason = "the iteration from the initial pose ended at the mirror pose (points behind the camera)"
                elif prob.interior(p)[0] <= 0:
                    reason = ("the iteration from the initial pose ended at a principal distance ≤ 0 (the mirror "
                              "solution: the camera turned round and f negated fits the same images)")
            if reason is None:
                mine = (user, p, it, hist)
    try:
        route = _closed_route(prob)
    except EOError:
        if mine is not None:      # the closed form fails where the user's start succeeded: keep it
            return (*mine, [])
        raise
    if mine is not None:
        got, best = prob.cost(mine[1]), prob.cost(route[1])
        if got[0] == 0 and not _better_fit(prob, best[1], got[1]):
            return (*mine, [])
        reason = (f"the iteration from the initial pose ended at a worse fit (vᵀPv = {short_text(got[1], 3)}) than "
                  f"the one from the closed-form start ({short_text(best[1], 3)})")
    return (*route, [_start_warning(reason)] if reason else [])


def _better_fit(prob: _Problem, a, b) -> bool:
    """Whether vᵀPv = ``a`` is a better fit than ``b``: lower by at least 10⁻⁶ of ``b`` and by more than the
    rounding floor 10^(−3·dps/2)·Σw·extent² in vᵀPv's own unit (weights × image units²).  Below the floor both are
    exact fits to the working precision and their difference is rounding noise: an absolute 10^(−dps) accepted
    any pose with weights of 1e-300, a relative test alone swapped an exact fit for a distant P3P pose's
    (solver fuzz, findings 11 and 12)."""
    # residuals are computed to ~10^(−dps) of the image extent, so vᵀPv to ~10^(−2·dps)·Σw·extent²; the floor
    # 10^(−3·dps/2) lies between that noise and a fit to half the digits (10^(−dps), used before, let a local
    # minimum of 1e-25 stand for an exact fit with Σw = 1e12 at 40 digits: solver fuzz, finding 15)
    floor = ten_power(-(3 * mp.dps) // 2) * mpmath.fsum(prob.w) * prob.extent() ** 2
    return a < b * (1 - mpmath.mpf(10) ** -6) and b - a > floor


def _closed_route(prob: _Problem):
    """Gauss–Newton from the best closed-form start, its rivals (:func:`_least_of_rival_minima`) and, where
    the solution is ill-conditioned, every P3P pose (:func:`_least_over_every_start`): (start, p, it, hist).
    A singular normal matrix from the closed-form start is ``degenerate-geometry`` only when the
    design has deficient rank there (:func:`_rank_verdict`), else ``not-converged``."""
    closed = prob.closed_form_starts()
    start = closed[0]
    last = []
    try:
        # from the refined start of error-free data Gauss–Newton's step is Newton's (the second-order term is
        # proportional to the residuals, ≤ 10^-17 of the image there), and costs half as much
        p, it, hist, ok = gauss_newton(prob, start, newton=start is not prob.exact_start, keep=last)
    except EOError as exc:
        if exc.code != "degenerate-geometry":
            raise
        raise _rank_verdict(prob, start) from None
    if not ok:
        raise EOError("not-converged", f"no convergence in {MAX_ITERATIONS} iterations; last corrections "
                      + ", ".join(short_text(h, 3) for h in hist[-5:]))
    behind = sum(1 for ok in prob.in_front(p) if not ok)
    if behind:
        raise EOError("degenerate-geometry", f"{behind} of {len(prob.P)} control points lie behind the camera at the "
                      "solution reached from the closed-form start (the collinearity equations also fit the mirror "
                      "image through S)")
    if prob.interior(p)[0] <= 0:
        raise EOError("degenerate-geometry", f"the solution reached from the closed-form start has the principal "
                      f"distance f = {short_text(prob.interior(p)[0], 6)} ≤ 0: the camera turned round with f negated fits "
                      "the same images, and the points do not tell the two apart")
    tried = [start]
    first = p
    start, p, it, hist = _least_of_rival_minima(prob, closed, start, p, it, hist, tried)
    # the last correction's N serves (the pose moved by less than rounding noise of the condition's digits)
    if possibly_ill_conditioned(prob, p, last[0] if p is first else None):
        start, p, it, hist = _least_over_every_start(prob, tried, start, p, it, hist)
    return start, p, it, hist


#: a closed-form start whose vᵀPv is within this factor of the best start's is iterated from too
RIVAL_START_FACTOR = 10**4


def _least_of_rival_minima(prob: _Problem, closed, start, p, it, hist, tried: list | None = None):
    """The least vᵀPv over the minima reached from the rival closed-form starts.

    A plane seen through a narrow field has two poses (the mirror of its tilt) that reproject the points
    almost equally well; the P3P start that fits best may lie in the basin of the one that does not fit
    (found by the solver fuzz: a telephoto plane from exact data converged to vᵀPv = 8.6e-17 from the best
    start, to 2e-62 from the second, 23 times worse at the start).  So every other closed-form start with no
    point behind the camera and vᵀPv within :data:`RIVAL_START_FACTOR` of the best start's is iterated from
    as well, and the least vᵀPv reached (at least 10⁻⁶ lower, relative) wins.  Generic geometry has no
    such rival (the other P3P branches misproject the other points), so it costs nothing there.
    ``tried`` (a list) receives every start iterated from."""
    first = prob.start_cost(start)
    if first[0] != 0:
        return start, p, it, hist
    bound = first[1] * RIVAL_START_FACTOR
    best = prob.cost(p)[1]
    for rival in closed[1:]:
        got = prob.start_cost(rival)
        if got[0] != 0 or got[1] > bound:
            continue
        if tried is not None:
            tried.append(rival)
        reached = _minimum_from(prob, rival)
        if reached is not None and _better_fit(prob, reached[0], best):
            best, (start, p, it, hist) = reached[0], (rival, *reached[1:])
    return start, p, it, hist


def _minimum_from(prob: _Problem, start):
    """(vᵀPv, p, iterations, history) of Gauss–Newton from ``start`` where it converges to a pose facing every
    point with f > 0; else None."""
    try:
        q, it, hist, ok = gauss_newton(prob, start)
    except EOError:
        return None
    if not ok or not all(prob.in_front(q)) or prob.interior(q)[0] <= 0:
        return None
    return prob.cost(q)[1], q, it, hist


def possibly_ill_conditioned(prob: _Problem, p, N: list | None = None) -> bool:
    """Whether the scaled condition number κ of N at ``p`` may exceed :data:`ILL_CONDITIONED`, from one Cholesky
    factorisation: with N scaled to unit diagonal (trace u), λ_max ≤ u and 1/λ_min ≤ tr(N⁻¹), so
    κ ≤ u·tr(N⁻¹); True also where N is not numerically positive definite.  ``N``: the normal matrix at p
    (or at a pose within the last converged correction of it), if known."""
    N = prob.sums(p)[0] if N is None else N
    u = prob.u
    if not all(N[i][i] > 0 for i in range(u)):
        return True
    try:
        diagonal = symmetric.spd_inverse_diagonal(_unit_diagonal(N, u))
    except ZeroDivisionError:
        return True
    return u * mpmath.fsum(diagonal) > ILL_CONDITIONED


def _unit_diagonal(N, u: int) -> list:
    """D·N·D with D = diag(1/√N_ii) (N_ii > 0): N scaled to unit diagonal — the numbers of N[i][j]·d[i]·d[j] with
    d[i] = 1/mpmath.sqrt(N[i][i]), on raw values."""
    prec, rnd = mp._prec_rounding
    d = [mpf_rdiv_int(1, mpf_sqrt(N[i][i]._mpf_, prec, rnd), prec, rnd) for i in range(u)]
    make = mp.make_mpf
    return [[make(mpf_mul(mpf_mul(N[i][j]._mpf_, d[i], prec, rnd), d[j], prec, rnd)) for j in range(u)] for i in range(u)]


def _least_over_every_start(prob: _Problem, tried: list, start, p, it, hist):
    """Where the solution is ill-conditioned: Gauss–Newton from every P3P pose of every triple
    (:meth:`_Problem.closed_form_starts` with ``every``) with no point behind the camera, not only from the
    best start and its rivals, and the least vᵀPv reached (lower by at least 10⁻⁶, relative) is kept.

    Found by the solver fuzz (finding 12): on a telephoto plane the exact fit was reached only from the
    second triple's poses, on the danger cylinder only from the third triple's, while the first triple's
    best pose (which ends the search of :meth:`closed_form_starts`) led to a local minimum 10¹³ times worse.
    Well-conditioned solutions skip it (:func:`possibly_ill_conditioned`)."""
    scale = 1 + max(abs(x) for P in prob.P for x in P)
    best = prob.cost(p)[1]
    try:
        every = prob.closed_form_starts(every=True)
    except EOError:     # none in front at the working precision: the solution reached stands
        return start, p, it, hist
    for s in every:
        if prob.cost(s)[0] != 0 or any(_same_pose(s, t, scale) for t in tried):
            continue
        tried.append(s)
        reached = _minimum_from(prob, s)
        if reached is not None and _better_fit(prob, reached[0], best):
            # the minimum is also the start reported on (the separate method's (9.1) iteration starts there): the
            # P3P pose that led to it may fit far worse than the best start (8.9e4 against 1e-9 in the solver fuzz)
            best, (start, p, it, hist) = reached[0], (reached[1], *reached[1:])
    return start, p, it, hist


def design_rank(prob: _Problem, p) -> tuple[int, mpmath.mpf]:
    """Numerical rank of the weighted design at ``p`` and the scaled condition number of its normal matrix.

    The normal matrix N = JᵀPJ is scaled to unit diagonal; an eigenvalue counts when it exceeds
    10^(−dps/2) of the largest (rank of J = rank of N).
    """
    N, _, _ = prob.normal(p)
    u = prob.u
    diag = [N[i, i] for i in range(u)]
    if any(d <= 0 for d in diag):
        return sum(1 for d in diag if d > 0), mpmath.inf
    d = [1 / mpmath.sqrt(x) for x in diag]
    scaled = mpmath.matrix([[N[i, j] * d[i] * d[j] for j in range(u)] for i in range(u)])
    ev = sorted(abs(e) for e in mp.eigsy(scaled, eigvals_only=True))
    tiny = ten_power(-(mp.dps // 2))
    rank = sum(1 for e in ev if e > ev[-1] * tiny)
    return rank, (ev[-1] / ev[0] if ev[0] > 0 else mpmath.inf)


def _rank_verdict(prob: _Problem, start, where: str = "at the closed-form start") -> EOError:
    rank, cond = design_rank(prob, start)
    if rank < prob.u:
        return EOError("degenerate-geometry", f"the design matrix has rank {rank} < {prob.u} {where}: "
                       "the points do not determine the pose" + (" and the interior orientation" if prob.case.interior else ""))
    return EOError("not-converged", f"the normal matrix became numerically singular during the iteration although the "
                   f"design has full rank {prob.u} {where} (scaled condition number "
                   f"{short_text(cond, 3)}): raise --digits")


def _assemble(prob, p, iterations, history, method, full: bool = True, carry: dict | None = None) -> dict:
    """The published result at p.  ``carry``: :func:`solve`'s (the certification's runs)."""
    out = {"convention": prob.case.convention, "method": method, **_pose_result(prob, p),
           "iterations": Info(str(iterations)), "converged": True,
           "history": Info([short_text(h) for h in history])}
    sums = carry.get("sums") if carry else None
    if full:
        out.update(_statistics(prob, p, sums, carry))
    else:   # σ0 alone, by the same operations as in _statistics (the golden families compare no more); vᵀPv
        # from the residuals alone, not the normal matrix: with sums()' M, sums()' numbers bit for bit
        # (Problem.project, Problem.vtpv; tests/test_resection_cost.py)
        vtpv = sums[1] if sums else prob.vtpv(prob.project(p, M=prob.rotation(p).M)[0])
        r = 2 * len(prob.P) - prob.u
        out.update(sigma0=mpmath.sqrt(vtpv / r) if r > 0 else None, redundancy=str(r))
    out["unknowns"] = _unknown_names(prob)
    return out


def q9_normal(P, rays, S) -> tuple[list, list]:
    """The Gauss–Newton normal equations (N, g) of the (9.1) residuals over all n(n−1)/2 pairs, in O(n).

    With u_a = (P_a − S)/|P_a − S|, J_a = ∂u_a/∂S (symmetric, J_a·u_a = 0) and F_ab = r_a·r_b − u_a·u_b,
    the pair gradient is ∇F_ab = −(J_a·u_b + J_b·u_a) (derivations/resection.py proves it), and the
    pair (a, a) contributes nothing, so with U = Σ u_b·u_bᵀ, M = Σ u_b·r_bᵀ, T_ijl = Σ (J_a)_ij·(u_a)_l:

        N = Σ_(a<b) ∇F_ab·∇F_abᵀ = Σ_a J_a·U·J_a + X,   X_ik = Σ_jl T_ijl·T_klj
        g = −Σ_(a<b) F_ab·∇F_ab = Σ_a J_a·(M·r_a − U·u_a)

    — the same estimator as the literal pair loop (tests/test_separate_linear.py compares them),
    at O(n) cost instead of O(n²)."""
    # on mpmath's raw values: each operation the mpf expression's own libmp call, in its order (products
    # rounded, then added; a dot product fsum's exact sum of the rounded products, rounded once), so the
    # numbers are those of the mpf expressions bit for bit (tests/test_separate_linear.py)
    prec, rnd = mp._prec_rounding
    MUL, ADD, SUB, SUM = mpf_mul, mpf_add, mpf_sub, mpf_sum
    R3 = range(3)

    def dot(a, b):
        return SUM([MUL(x, y, prec, rnd) for x, y in zip(a, b)], prec, rnd)
    U = [[fzero] * 3 for _ in R3]
    M = [[fzero] * 3 for _ in R3]
    T = [[[fzero] * 3 for _ in R3] for _ in R3]
    per_point = []
    for A, ray in zip(P, rays):
        q = [x._mpf_ for x in closed.q9_point(*S, *A)]
        u, J, r = q[:3], (q[3:6], q[6:9], q[9:12]), [x._mpf_ for x in ray]
        for i in R3:
            ui, Ui, Mi, Ti, Ji = u[i], U[i], M[i], T[i], J[i]
            for j in R3:
                Ui[j] = ADD(Ui[j], MUL(ui, u[j], prec, rnd), prec, rnd)
                Mi[j] = ADD(Mi[j], MUL(ui, r[j], prec, rnd), prec, rnd)
                Jij, Tij = Ji[j], Ti[j]
                for l in R3:
                    Tij[l] = ADD(Tij[l], MUL(Jij, u[l], prec, rnd), prec, rnd)
        per_point.append((u, J, r))
    N = [[fzero] * 3 for _ in R3]
    g = [fzero] * 3
    columns = [[U[k][j] for k in R3] for j in R3]
    for u, J, r in per_point:
        w = [SUB(dot(M[i], r), dot(U[i], u), prec, rnd) for i in R3]
        JU = [[dot(J[i], columns[j]) for j in R3] for i in R3]
        for i in R3:
            g[i] = ADD(g[i], dot(J[i], w), prec, rnd)
            for k in range(i, 3):
                N[i][k] = ADD(N[i][k], dot(JU[i], J[k]), prec, rnd)     # (J·U·J)_ik, J symmetric: column k of J is row k
    for i in R3:
        for k in range(i, 3):
            N[i][k] = ADD(N[i][k], SUM([MUL(T[i][j][l], T[k][l][j], prec, rnd) for j in R3 for l in R3], prec, rnd),
                          prec, rnd)
            N[k][i] = N[i][k]
    make = mp.make_mpf
    return [[make(x) for x in row] for row in N], [make(x) for x in g]


def _off_the_points(prob: _Problem, S, spread, it: int) -> list:
    """The distances |P_a − S|; ``not-converged`` when S is within 10^(−dps/2) of the points' spread of one of
    them, where u_a = (P_a − S)/|P_a − S| is undefined (and mpmath would divide by an exact zero)."""
    dist = [_norm(_sub(P, S)) for P in prob.P]
    near = min(range(len(dist)), key=dist.__getitem__)
    if dist[near] <= ten_power(-(mp.dps // 2)) * spread:
        raise EOError("not-converged", f"the equal-angle iteration (9.1) reached control point {prob.ids[near]!r} "
                      f"(iteration {it}), where its ray is undefined")
    return dist


def separate_converged(history: list, floors: list, scale) -> bool:
    """Whether the (9.1) iteration stops after the corrections ``history`` (``floors``: the rounding floors of
    the last two, :func:`separate_floor`, the first None at the first step; ``scale`` = 1 + max|S|).

    It stops when the last correction is at most 10^(8 − dps)·scale (the threshold of Gauss–Newton), or when
    the last two corrections are each at most their rounding floor and both floors are at most
    10^(−dps/2)·scale (the centre then changes by rounding noise only, and it is known to at least half the
    working digits; a coarser floor is ``not-converged``).  A floor may be None where it was not computed (a
    correction above 10^(−dps/2)·scale, which cannot pass).  DESIGN.md, "Space resection";
    docs/fuzz-solver.md, finding 7."""
    step = history[-1]
    if step <= ten_power(8 - mp.dps) * scale:
        return True
    half = ten_power(-(mp.dps // 2)) * scale
    previous, last = floors
    return (len(history) >= 2 and previous is not None and last is not None
            and history[-2] <= previous <= half and step <= last <= half)


def separate_floor(P, S, N, dist: list | None = None) -> mpmath.mpf:
    """The rounding floor of a (9.1) correction δ = N⁻¹·g at the centre S (N the matrix of :func:`q9_normal`).

    g = Σ_a J_a·w_a with ‖J_a‖ = 1/|P_a − S| and w_a = M·r_a − U·u_a, whose sums over the n points
    (|entries| ≤ n) carry rounding errors of about n·10^(−dps); through N⁻¹ that is

        β = 10^(−dps) · ‖N⁻¹‖∞ · n · Σ_a 1/|P_a − S|

    — far above 10^(−dps)·|S| when the pair angles are small (a narrow field of view: the cosines of
    (9.1) hold the geometry in their last digits).  A correction below β is rounding noise.
    ``dist``: the distances |P_a − S|, if known."""
    Ni = mpmath.inverse(N)
    norm = max(mpmath.fsum(abs(Ni[i, j]) for j in range(3)) for i in range(3))
    dist = dist if dist is not None else [_norm(_sub(A, S)) for A in P]
    return ten_power(-mp.dps) * norm * len(P) * mpmath.fsum(1 / d for d in dist)


def separate(prob: _Problem, start: list[mpmath.mpf], gn: list[mpmath.mpf], full: bool = True) -> dict:
    """Lecture Q9: centre from (9.1) over all pairs (summed per point, :func:`q9_normal`), then the
    rotation by SVD (9.3), then the angles."""
    if prob.case.interior:
        raise EOError("usage", "the separate determination solves the exterior orientation only (no f, x0, y0)")
    rays = prob.bearings()
    n = len(prob.P)
    S = list(start[:3])
    history = []
    converged = False
    floor = None        # the rounding floor of the previous correction (:func:`separate_floor`)
    spread = max(_norm(_sub(P, prob.P[0])) for P in prob.P)
    for it in range(1, MAX_ITERATIONS + 1):
        dist = _off_the_points(prob, S, spread, it)
        N, g = q9_normal(prob.P, rays, S)
        try:
            Nm = mpmath.matrix(N)
            delta = mpmath.lu_solve(Nm, mpmath.matrix(g))
            step = max(abs(delta[i]) for i in range(3))
            # the floor matters only for a correction within 10^(-dps/2) of the scale (separate_converged)
            below = (separate_floor(prob.P, S, Nm, dist)
                     if step <= ten_power(-(mp.dps // 2)) * (1 + max(abs(v) for v in S)) else None)
        except ZeroDivisionError:
            raise EOError("degenerate-geometry", "the equal-angle equations do not determine the centre") from None
        S = [S[i] + delta[i] for i in range(3)]
        history.append(step)
        if separate_converged(history, [floor, below], 1 + max(abs(v) for v in S)):
            converged = True
            break
        floor = below
    if not converged:
        raise EOError("not-converged", "the equal-angle equations (9.1) did not converge; last corrections "
                      + ", ".join(short_text(h, 3) for h in history[-5:])
                      + (f" (their rounding floor {short_text(floor, 3)})" if floor is not None else ""))
    # (9.3): rotation as the orthogonal best fit of unit rays, object ← camera
    dist = _off_the_points(prob, S, spread, it)
    H = [[mpmath.fsum(w * (P[i] - S[i]) / d * r[k] for w, P, d, r in zip(prob.w, prob.P, dist, rays))
          for k in range(3)] for i in range(3)]
    R = _svd_rotation(H)
    p = prob.pose_from_rotation(R, S)
    out = _assemble(prob, p, it, history, "separate", full)
    out["pairs"] = str(n * (n - 1) // 2)
    out["difference_from_gauss_newton"] = {
        "position": max(abs(a - b) for a, b in zip(p[:3], gn[:3])),
        "angles": max(abs(mpmath.sin((a - b) / 2)) * 2 for a, b in zip(p[3:6], gn[3:6])),
    }
    return out


def resect_certified(case: ResectionCase, method: str = "gauss-newton", digits: int = 50) -> dict:
    """Solve, certify at two precisions, render; warn ``ill-conditioned`` where digits are lost.

    Ill-conditioned cases keep only their certified digits (possibly fewer than 30): the
    warning names the condition number and the fewest digits published.
    """
    from .output import render
    from .precision import MIN_CERTIFIED_DIGITS, certify

    validate_case(case, method, digits)
    warm: list = []
    carry: dict = {}

    def compute():   # the higher-precision run starts from the lower one's pose (and what else it carries)
        out = solve(case, method, warm[-1] if warm else None, checked=True, carry=carry)
        pose = out.pop(POSE_KEY, None)
        if pose is not None:
            warm.append(pose.value)
            carry["confirm"] = True
        return out

    result = certify(compute, digits, minimum=1)
    fewest = _fewest_digits(result)
    warnings = []
    cond = result["condition_number"]
    if cond.value > ILL_CONDITIONED or fewest < MIN_CERTIFIED_DIGITS:
        warnings.append({"code": "ill-conditioned", "message":
                         f"scaled condition number {short_text(cond.value, 3)}; the fewest certified significant digits "
                         f"of a published value: {fewest} (points near the critical cylinder, or too little spread)"})
    warnings = list(result.pop("start", None) or []) + warnings
    out = render(result)
    arcsec = out.pop("std_arcsec", None) or {}
    if out.get("std"):
        out["std"] = {k: {"value": v, "unit": STD_UNITS.get(k, "rad"), **({"arcsec": arcsec[k]} if k in arcsec else {})}
                      for k, v in out["std"].items()}
    out["warnings"] = warnings
    return out


#: the unit of each unknown's standard deviation (angles are solved in radians)
STD_UNITS = {"X_S": "object length unit", "Y_S": "object length unit", "Z_S": "object length unit",
             "f": "image length unit", "x0": "image length unit", "y0": "image length unit"}


def _fewest_digits(obj, skip=("residuals", "sigma0", "std", "std_arcsec", "difference_from_gauss_newton", "correlations")) -> int:
    from .precision import ABSOLUTE_FLOOR_EXPONENT, Certified

    if isinstance(obj, Certified):
        return obj.digits if obj.place > ABSOLUTE_FLOOR_EXPONENT else 10**6
    if isinstance(obj, dict):
        vals = [_fewest_digits(v, skip) for k, v in obj.items() if k not in skip]
        return min(vals) if vals else 10**6
    if isinstance(obj, (list, tuple)):
        vals = [_fewest_digits(v, skip) for v in obj]
        return min(vals) if vals else 10**6
    return 10**6
