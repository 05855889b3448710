"""Batch float64 space resection: many problems at once, vectorised over problems.

A library call (:func:`resect_batch` on arrays, :func:`resect_inputs` on golden-style input
dicts) and the numpy candidate's fast path for the ``resection`` family.  Imports nothing from
reference/; the collinearity, its Jacobian, the rotation matrices and Grunert's quartic are the
numpy twins of the generated code (candidates/_generated), evaluated on arrays over problems and
points (the problem axis last where the other axes are short: numpy loops over the last axis).

Method, per problem (all problems of one convention in one group, padded to the largest point
count with zero weights; the refinement's linearisations in buckets of point counts):

1. Geometry: refuse fewer than three points (``too-few-points``), coincident or collinear
   points (``degenerate-geometry``).
2. Closed-form start: Grunert's P3P on the largest triangle among the first seven points (the
   :data:`START_TRIPLES` largest where no pose of the first fits), the real roots of all quartics at
   once in closed form (:func:`quartic_real_roots`, companion eigenvalues where it is not accurate), each
   pose by triad alignment; every pose scored by (points behind the camera, reprojection cost).
3. Refinement: Levenberg–Marquardt (a Gauss–Newton step, damped only when it fails to lower
   the cost) from the :data:`REFINED_STARTS` best distinct starts, on the active problems only,
   until the step is at the float64 floor (error-free data: one linearisation, the step predicted to
   reach an exact fit and its cost at the rounding floor); in the camera frame (the pose as centre and rotation
   matrix, each step a camera-frame translation and small rotation, the generated
   ``image_D_increment``: a few operations per point where the angles' Jacobian takes many).  N, g and
   the cost are sums over the points entry by entry (einsum), each step solved by an LDLᵀ written over
   the batch (6×6 matrices stored batch-last: no per-matrix LAPACK call), the state compacted as
   problems finish; the best and the rival start of every problem are rows of one refinement.
4. Decision: the lowest-cost converged minimum is the answer.  A problem is refused, never
   guessed, when no start converges (``not-converged``), when the answer has a point behind the
   camera or a normal matrix (in the published centre and angles, at the last linearisation) too
   ill-conditioned for float64 to fix the pose (scaled condition number above :data:`MAX_CONDITION`; ``degenerate-geometry``), or when a second, distinct
   minimum fits as well as the first to float64's resolution of the cost (``ambiguous``, sent
   as ``degenerate-geometry`` on the conformance protocol: the points do not determine a
   unique pose).

:data:`REASONS` names every refusal; the protocol code of each is in :data:`PROTOCOL_CODE`.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations

import numpy as np

from .._generated import collinearity as COL
from .._generated import resection as RES
from .._generated import rotation as ROT

REG = ROT.REGISTRY

START_TRIPLES = 4          # P3P on this many largest triangles
START_POOL = 7             # ... chosen among the first this many points
REFINED_STARTS = 2         # distinct starts refined per problem (to detect a second minimum) ...
RIVAL_START = 100.0        # ... the second when its start cost is within this factor of the first's
MAX_ITERATIONS = 40
MAX_CONDITION = 1e12       # scaled condition number of N beyond which float64 cannot fix the pose
STEP_FLOOR = 4e-15         # converged when every correction is below this × (1 + |parameter|)
BUCKET = 4                 # problems are solved in arrays of point counts rounded up to a multiple of this
AMBIGUOUS_COST = 1e-9      # two minima whose costs agree to this (relative) are not told apart

#: refusal reason -> meaning
REASONS = {
    "too-few-points": "fewer than three points",
    "degenerate-geometry": "coincident or collinear points, or no start in front of the camera",
    "behind": "a point lies behind the camera at the least-squares pose",
    "ill-conditioned": f"scaled condition number of the normal matrix above {MAX_CONDITION:g}",
    "not-converged": f"no start converged within {MAX_ITERATIONS} iterations",
    "ambiguous": "two distinct minima fit equally well to float64 resolution",
}
#: the conformance protocol's code for each reason (the oracle's codes)
PROTOCOL_CODE = {"too-few-points": "too-few-points", "degenerate-geometry": "degenerate-geometry",
                 "behind": "degenerate-geometry", "ill-conditioned": "degenerate-geometry",
                 "not-converged": "not-converged", "ambiguous": "degenerate-geometry"}


@dataclass
class BatchResult:
    """Per problem: ``params`` (X_S, Y_S, Z_S, angle1..3 in radians, the convention's principal
    solution), ``sigma0``, ``iterations`` and ``refusal`` (None for an answer, else a key of
    :data:`REASONS`)."""

    params: np.ndarray
    sigma0: np.ndarray
    iterations: np.ndarray
    refusal: list


def _take(x, idx):
    return x if idx is None else x[idx]


def _ldl(A):
    """LDLᵀ factors of symmetric matrices A (k, k, M), the batch on the last axis (every operation then runs
    over the M problems at once; numpy's stacked LAPACK calls cost a call per matrix): L (unit, below the
    diagonal) and D (on it) in one array, and whether every pivot is positive and finite (A positive
    definite to float64)."""
    F = np.array(A, dtype=float, order="C")
    k = F.shape[0]
    for j in range(k):
        d = F[j, j]
        if j + 1 < k:
            with np.errstate(all="ignore"):
                l = F[j + 1:, j] / d
            F[j + 1:, j + 1:] -= l[:, None] * F[j, None, j + 1:]
            F[j + 1:, j] = l
    D = F[np.arange(k), np.arange(k)]
    return F, np.isfinite(F).all(axis=(0, 1)) & (D > 0).all(axis=0)


def _ldl_solve(F, b):
    """x (k, M) with A·x = b (k, M), A's factors F from :func:`_ldl`."""
    y = np.array(b, dtype=float, order="C")
    k = len(y)
    for j in range(k - 1):
        y[j + 1:] -= F[j + 1:, j] * y[j]
    y /= F[np.arange(k), np.arange(k)]
    for j in range(k - 1, 0, -1):
        y[:j] -= F[j, :j] * y[j]
    return y


def _trace_of_inverse(F):
    """tr(A⁻¹) (M,) from A's factors F (:func:`_ldl`): A⁻¹ = L⁻ᵀD⁻¹L⁻¹, so tr = Σ_j |row j of L⁻¹|² / d_j."""
    k = F.shape[0]
    X = np.zeros_like(F)
    X[np.arange(k), np.arange(k)] = 1.0
    for j in range(k - 1):     # L⁻¹ by forward substitution on the identity
        X[j + 1:] -= F[j + 1:, j, None] * X[j, None]
    return np.sum(np.sum(X * X, axis=1) / F[np.arange(k), np.arange(k)], axis=0)


def _components(obs, P, mask=None):
    """X, Y, Z, x, y of points P (B, n, 3) and images obs (B, n, 2), each a contiguous (B, n) array; where ``mask`` is
    False (padding) a copy of the problem's first point."""
    out = [np.ascontiguousarray(P[..., k]) for k in range(3)] + [np.ascontiguousarray(obs[..., k]) for k in range(2)]
    if mask is not None and not mask.all():
        pad = ~mask
        for c in out:
            np.copyto(c, c[:, :1], where=pad)
    return out


def _cols(x, idx):
    return x if idx is None else x[:, idx]


def _vsub(a, b):
    """Vectors as lists of their three components (arrays of any one shape)."""
    return [x - y for x, y in zip(a, b)]


def _vdot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _vcross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _vunit(a):
    n = 1 / np.sqrt(_vdot(a, a))
    return [x * n for x in a]


def _vtriad(V):
    """Orthonormal frames [e1, e2, e3] (each a component list) of triangles V = [vertex 0, 1, 2]."""
    d1, d2 = _vsub(V[1], V[0]), _vsub(V[2], V[0])
    e1, e3 = _vunit(d1), _vunit(_vcross(d1, d2))
    return [e1, _vcross(e3, e1), e3]


def _horner(c, z):
    """Value and derivative of the monic polynomials x⁴ + c[0]·x³ + … + c[3] at z (4, …), c a sequence of
    coefficient arrays of z's trailing shape (broadcast on the leading axis: numpy's inner loops stay long)."""
    v, d = np.ones_like(z), np.zeros_like(z)
    for ck in c:
        d = d * z + v
        v = v * z + ck
    return v, d


def quartic_real_roots(monic):
    """The real roots of x⁴ + m₀x³ + m₁x² + m₂x + m₃ (``monic`` a sequence of the four coefficient arrays m₀…m₃,
    of any one shape), all at once, in real arithmetic: the four values (4, …) and which of them are real
    roots (4, …) (a complex pair's imaginary part at most 1e-6·(1 + |root|) counts as real, as a double root
    is found to √ε).

    Ferrari's closed form: the resolvent cubic's largest real root m (≥ 0: the cubic is −q²/8 at 0) by
    Cardano or, with three real roots, Viète's cosine, one Newton step on it; the depressed quartic's
    factors y² ± √(2m)·y + … give the roots, a factor with a negative discriminant a complex pair; two
    Newton corrections of every real root.  A quartic whose resolvent root does not satisfy its cubic to
    1e-12 of its scale, whose real roots do not reproduce it to 1e-9 of its scale, or whose Newton
    corrections moved a root by more than 1e-7 of its size (near a multiple root) is solved as its companion
    matrix's eigenvalues instead, as before."""
    b, c, d, e = (np.asarray(x, float) for x in monic)
    with np.errstate(all="ignore"):
        bb = b * b
        p = c - 3 / 8 * bb
        q = d - b * c / 2 + bb * b / 8
        r = e - b * d / 4 + bb * c / 16 - 3 / 256 * bb * bb
        # the resolvent m³ + p m² + (p²/4 − r) m − q²/8, depressed by m = t − p/3: t³ + P t + Q
        P = -p * p / 12 - r
        Q = -p * p * p / 108 + p * r / 3 - q * q / 8
        disc = Q * Q / 4 + P * P * P / 27
        one = disc > 0                        # one real root (Cardano), else three (Viète)
        u = np.cbrt(-Q / 2 - np.copysign(np.sqrt(np.where(one, disc, 0.0)), Q))
        t_one = np.where(u != 0, u - P / (3 * np.where(u != 0, u, 1.0)), 0.0)
        rho = np.sqrt(np.maximum(-P / 3, 0.0))
        cos3 = np.clip(-Q / (2 * np.where(rho > 0, rho * rho * rho, 1.0)), -1.0, 1.0)
        m = np.where(one, t_one, 2 * rho * np.cos(np.arccos(cos3) / 3)) - p / 3
        c1, c0 = p * p / 4 - r, -q * q / 8
        fm = ((m + p) * m + c1) * m + c0
        dm = (3 * m + 2 * p) * m + c1
        m = np.where(dm != 0, m - fm / np.where(dm != 0, dm, 1.0), m)
        fm = ((m + p) * m + c1) * m + c0
        am = np.abs(m)
        rsize = ((am + np.abs(p)) * am + np.abs(c1)) * am + np.abs(c0)
        w = np.sqrt(2 * m)
        h = 2 * q / np.where(w > 0, w, 1.0)
        A1, A2 = -(2 * p + 2 * m + h), -(2 * p + 2 * m - h)
        s1, s2 = np.sqrt(np.abs(A1)), np.sqrt(np.abs(A2))
        r1, r2 = np.where(A1 >= 0, s1, 0.0), np.where(A2 >= 0, s2, 0.0)
        z = np.stack([(w + r1) / 2, (w - r1) / 2, (-w + r2) / 2, (-w - r2) / 2]) - b / 4
        im1, im2 = np.where(A1 < 0, s1 / 2, 0.0), np.where(A2 < 0, s2 / 2, 0.0)
        imag = np.stack([im1, im1, im2, im2])
        real = imag <= 1e-6 * (1 + np.sqrt(z * z + imag * imag))
        z0 = z
        for _ in range(2):
            v, dv = _horner((b, c, d, e), z)
            z = np.where(dv != 0, z - v / np.where(dv != 0, dv, 1.0), z)
        v, _ = _horner((b, c, d, e), z)
        size = _horner([np.abs(x) for x in (b, c, d, e)], np.abs(z))[0]
        good = (np.abs(v) <= 1e-9 * size) & (np.abs(z - z0) <= 1e-7 * (1 + np.abs(z0)))
        bad = ~(np.abs(fm) <= 1e-12 * rsize) | ~(w > 0) | ~(good | ~real).all(axis=0)
    if bad.any():
        comp = np.zeros((int(bad.sum()), 4, 4))
        comp[:, 0, :] = -np.stack([x[bad] for x in (b, c, d, e)], axis=-1)
        comp[:, 1, 0] = comp[:, 2, 1] = comp[:, 3, 2] = 1.0
        comp[~np.isfinite(comp)] = 0.0
        ev = np.linalg.eigvals(comp).T
        z[:, bad], real[:, bad] = ev.real, np.abs(ev.imag) <= 1e-6 * (1 + np.abs(ev))
    return z, real


def angles_of_batch(name: str, M: np.ndarray) -> np.ndarray:
    """The registry's principal angles (radians, last axis) of published matrices M[..., 3, 3]."""
    e = REG[name]["extraction"]

    def entry(spec):
        r, k, s = spec
        return s * M[..., r, k]

    m = entry(e["middle"])
    s1, c1 = entry(e["first"][0]), entry(e["first"][1])
    s3, c3 = entry(e["third"][0]), entry(e["third"][1])
    g = np.hypot(s1, c1)
    t2 = np.arctan2(g, m) if e["proper"] else np.arctan2(m, g)
    return np.stack([np.arctan2(s1, c1), t2, np.arctan2(s3, c3)], axis=-1)


class _Group:
    """Problems of one convention, padded to the same point count."""

    def __init__(self, name, f, x0, y0, obs, P, mask, comps=None):
        """``comps``: (X, Y, Z, x, y), each (B, n) contiguous, when the caller has them (then obs and P are not read)."""
        self.name, self.reg = name, REG[name]
        n_ = name.replace("-", "_")
        self.jac = getattr(COL, f"image_D_params_{n_}")
        self.inc = getattr(COL, f"image_D_increment_{n_}")
        self.img = getattr(COL, f"image_of_camera_{n_}")
        self.rates = getattr(COL, f"increment_D_angles_{n_}")
        self.mat = getattr(ROT, self.reg["matrix_function"])
        self.f, self.x0, self.y0 = f, x0, y0          # (B,)
        self.w = mask.astype(float)                   # (B,n)
        self.n = mask.sum(axis=1)
        if comps is None:
            comps = _components(obs, P)
        self.XYZ, (self.ox, self.oy) = tuple(comps[:3]), comps[3:]                  # (B,n) each
        self.ox0, self.oy0 = self.ox - x0[:, None], self.oy - y0[:, None]        # image − principal point
        # for the normal equations: f and the image 0 at padding, so that a padded point's rows are 0 (the
        # derived image and Jacobian are f times a function of v: tests/test_batch_resection.py)
        f_pt = np.where(mask, f[:, None], 0.0)
        lx0, ly0 = np.where(mask, self.ox0, 0.0), np.where(mask, self.oy0, 0.0)
        # ... points first, problems last (n, B): X, Y, Z, f, x − x0, y − y0 (numpy's inner loops then run over the
        # problems, and each sum over the points adds rows)
        self.pts = tuple(np.ascontiguousarray(x.T) for x in self.XYZ + (f_pt, lx0, ly0))
        self.padded = not mask.all()
        ex, ey = 4e-16 * (np.abs(self.ox) + f[:, None]), 4e-16 * (np.abs(self.oy) + f[:, None])
        self.floor = np.einsum("bn,bn->b", self.w, ex * ex + ey * ey)

    # --- model: p (B, 6) or (B, K, 6); residuals (…, 2n) as [x residuals | y residuals] ------------
    def _lead(self, x, p):
        return x if p.ndim == 2 else x[:, None]

    def _args(self, p, idx):
        f, x0, y0 = (self._lead(v[idx][:, None], p) for v in (self.f, self.x0, self.y0))
        return [p[..., k, None] for k in range(6)] + [f, x0, y0] + [self._lead(c[idx], p) for c in self.XYZ]

    def object_from_camera(self, p):
        """R (…, 3, 3), object ← camera, of poses p (…, 6)."""
        M = np.array(self.mat(p[..., 3], p[..., 4], p[..., 5]), dtype=float)   # (3, 3, …)
        M = np.moveaxis(M, (0, 1), (-2, -1))
        return np.swapaxes(M, -1, -2) if self.reg["transpose"] else M

    def behind(self, p, idx, R=None):
        R = self.object_from_camera(p) if R is None else R
        c = self.reg["camera"]
        X, Y, Z = (self._lead(v[idx], p) for v in self.XYZ)
        col = R[..., :, c["depth"]]
        depth = ((X - p[..., 0, None]) * col[..., 0, None] + (Y - p[..., 1, None]) * col[..., 1, None]
                 + (Z - p[..., 2, None]) * col[..., 2, None])
        return np.sum((c["depth_sign"] * depth <= 0) & (self._lead(self.w[idx], p) > 0), axis=-1)

    def lin(self, p, idx):
        """N = AᵀPA (B,6,6), g = AᵀPv (B,6) and the cost vᵀPv (B,) at poses p (B,6).

        One evaluation of the generated Jacobian per point gives both A and v: the collinearity equations
        are x − x0 = f·(ratio), so x = x0 + f·∂x/∂f (and so for y), the f column of the same Jacobian."""
        n = self.w.shape[1]
        J = self.jac(*self._args(p, idx))
        At = np.empty((len(idx), 7, 2 * n))     # rows: the six columns of A, then v
        for k in range(6):
            At[:, k, :n] = J[0][k]
            At[:, k, n:] = J[1][k]
        f = self.f[idx][:, None]
        np.subtract(self.ox[idx], self.x0[idx][:, None] + f * J[0][6], out=At[:, 6, :n])
        np.subtract(self.oy[idx], self.y0[idx][:, None] + f * J[1][6], out=At[:, 6, n:])
        if self.padded:
            At *= np.concatenate([self.w, self.w], axis=1)[idx][:, None, :]           # weights 0 or 1: w·w = w
        M = At @ np.swapaxes(At, 1, 2)                # [[N, g], [gᵀ, vᵀPv]]
        return M[:, :6, :6], M[:, :6, 6], M[:, 6, 6]

    def camera(self, S, R, idx):
        """The camera-frame vectors v = Rᵀ(P − S) (three (n, M) arrays, points first) of poses S (M,3), R (M,3,3)
        object ← camera (problems idx; None: all of the group)."""
        d = [_cols(c, idx) - S[:, k] for k, c in enumerate(self.pts[:3])]
        return [R[:, 0, k] * d[0] + R[:, 1, k] * d[1] + R[:, 2, k] * d[2] for k in range(3)]

    def first_points(self, k):
        """The group of the same problems on their first k points (views; what :meth:`score` and :func:`_floor` read)."""
        g = object.__new__(_Group)
        g.__dict__.update(self.__dict__)
        g.XYZ = tuple(c[:, :k] for c in self.XYZ)
        g.ox, g.oy, g.ox0, g.oy0, g.w = (x[:, :k] for x in (self.ox, self.oy, self.ox0, self.oy0, self.w))
        g.n = self.w[:, :k].sum(axis=1)
        g.padded = not (g.w > 0).all()
        g.floor = None      # not kept
        return g

    def subset(self, idx, points=None):
        """The group of problems idx on their first ``points`` points (None: all), with what :meth:`lin_increment`
        and :meth:`refine` read (gathered once)."""
        g = object.__new__(_Group)
        g.__dict__.update(self.__dict__)
        k = slice(points)
        g.f, g.floor = self.f[idx], self.floor[idx]
        g.pts = tuple(x[k, idx] for x in self.pts)
        g.x0 = g.y0 = g.ox = g.oy = g.ox0 = g.oy0 = g.w = g.XYZ = g.n = None      # not gathered
        return g

    def lin_increment(self, S, R, idx, cost_only=False, batch_last=False):
        """As :meth:`lin` (or the cost alone), in the camera-frame increment (t, w) of the pose (S, R): the
        pose (S + R·t, R·exp([w]×)); the generated ``image_D_increment`` gives image and Jacobian at once.
        ``idx``: the problems (None: all of the group); ``batch_last``: N (6, 6, M), g (6, M)."""
        # at a padded point f = 0 and the observed image 0: its residual and Jacobian rows are 0 (weight 0)
        fp, lx0, ly0 = (_cols(x, idx) for x in self.pts[3:])                    # (n, M)
        out = (self.img if cost_only else self.inc)(*self.camera(S, R, idx), fp)
        rx, ry = lx0 - out[0], ly0 - out[1]
        if cost_only:
            return np.einsum("nb,nb->b", rx, rx) + np.einsum("nb,nb->b", ry, ry)
        # [A | v]ᵀ[A | v] entry by entry: Σ over points of products of the x rows, plus those of the y rows
        # (entries the derivation makes 0 skipped)
        m, shape = len(S), rx.shape
        T = np.zeros((7, 7, m))
        for rows in (list(out[2:8]) + [rx], list(out[8:14]) + [ry]):
            live = [k for k in range(7) if not (np.isscalar(rows[k]) and rows[k] == 0)]
            full = {k: rows[k] if getattr(rows[k], "shape", None) == shape else np.broadcast_to(rows[k], shape) for k in live}
            for a_, k in enumerate(live):
                for l in live[a_:]:
                    T[k, l] += np.einsum("nb,nb->b", full[k], full[l])
        for k in range(7):
            for l in range(k):
                T[k, l] = T[l, k]
        if batch_last:     # (6, 6, M), (6, M), (M,)
            return T[:6, :6], T[:6, 6], T[6, 6]
        M = np.moveaxis(T, -1, 0)
        return M[:, :6, :6], M[:, :6, 6], M[:, 6, 6]

    def normal_in_angles(self, N, p, R):
        """The normal matrix in the published parameters (X_S, Y_S, Z_S, angles), Jᵀ·N·J (6, 6, M), from N (6, 6, M)
        in the camera-frame increment at poses p (M,6) with rotations R (M,3,3): J = diag(Rᵀ, E), E the generated
        rotation rates of the angles (the chain rule: (t, w) = (Rᵀ·dS, E·dangles)).  Batch-last, the block
        structure of J used entry by entry (no stacked 6×6 products)."""
        E = self.rates(p[:, 3], p[:, 4], p[:, 5])                                  # 3 × 3 of (M,) or scalars
        Rt = R.transpose(1, 2, 0)                                                   # Rt[c][k] = R[c, k]: J[k][c] = R[c][k]
        live = lambda e: not (np.isscalar(e) and e == 0)                             # noqa: E731
        NJ = np.empty_like(N)
        for c in range(3):
            NJ[:, c] = N[:, 0] * Rt[c, 0] + N[:, 1] * Rt[c, 1] + N[:, 2] * Rt[c, 2]
            NJ[:, 3 + c] = sum(N[:, 3 + k] * E[k][c] for k in range(3) if live(E[k][c]))
        out = np.empty_like(N)
        for r in range(3):
            out[r] = NJ[0] * Rt[r, 0] + NJ[1] * Rt[r, 1] + NJ[2] * Rt[r, 2]
            out[3 + r] = sum(NJ[3 + k] * E[k][r] for k in range(3) if live(E[k][r]))
        return out

    @staticmethod
    def moved(S, R, delta):
        """The pose (S + R·t, R·exp([w]×)) for delta = (t, w) (M, 6): the rotation by the quaternion (1, w/2)
        (the same rotation to second order in w; exact as a rotation matrix)."""
        E = ROT.matrix_from_quaternion(1.0, *(delta[:, 3 + k] / 2 for k in range(3)))
        Q = np.empty((len(delta), 3, 3))
        for i in range(3):
            for j in range(3):
                Q[:, i, j] = E[i][j]
        t = delta[:, :3]
        return S + R[:, :, 0] * t[:, 0, None] + R[:, :, 1] * t[:, 1, None] + R[:, :, 2] * t[:, 2, None], R @ Q

    # --- the closed-form start, for all problems at once ---------------------------------------
    def rays(self, k=None):
        """Unit image rays in the camera frame of the first k points (all: None), as three components (B, k)."""
        c = self.reg["camera"]
        r = [None] * 3
        r[c["xi"]], r[c["eta"]] = self.ox0[:, :k], self.oy0[:, :k]
        r[c["depth"]] = np.broadcast_to(c["depth_sign"] * self.f[:, None], r[c["xi"]].shape)
        return _vunit(r)

    def triples(self):
        """Every triangle among the first :data:`START_POOL` points (T, 3) and a measure of its size per problem
        (T, B), 16·area² (a monotone function of the area), -1 where a vertex is padding.

        From the squared edge lengths a, b, c at one vertex (the 21 pairs computed once, not per triangle):
        16·area² = 4ab − (a + b − c)² (Heron's formula).  Points on the leading axes, problems last."""
        B, n = self.w.shape
        k = min(n, START_POOL)
        triples = np.array(list(combinations(range(k), 3)))                        # (T,3)
        D = None
        for c in self.XYZ:
            ct = np.ascontiguousarray(c[:, :k].T)                                   # (k, B)
            d = ct[:, None] - ct[None, :]
            d *= d
            D = d if D is None else np.add(D, d, out=D)
        D = D.reshape(k * k, B)
        i, j, l = triples.T
        a, b = D[i * k + j], D[i * k + l]
        t = a + b - D[j * k + l]
        area = 4 * a * b - t * t
        if not self.padded:
            return triples, area
        wt = self.w[:, :k].T > 0
        return triples, np.where(wt[i] & wt[j] & wt[l], area, -1.0)

    @staticmethod
    def largest(triples, area, first_only):
        """The largest triangle (R, 1, 3), or the :data:`START_TRIPLES` largest (R, T', 3) in order of area (ties:
        the first in ``triples``), of problems with triangle sizes area (T, R), and whether each is a triangle at all."""
        if first_only:
            order = np.argmax(area, axis=0)[:, None]
        else:
            order = np.argsort(-area, axis=0, kind="stable")[:START_TRIPLES].T        # (R,T')
        return triples[order], np.take_along_axis(area.T, order, axis=1) > 0

    def p3p(self, rows, tsel, okt):
        """P3P poses of triangles tsel (R, T, 3) of problems rows (R,): centres (3, K, R), rotations object ← camera
        (3, 3, K, R) and validity (K, R), K = 4T candidates (root-major: k = root·T + triangle), the problem axis
        last.  Vectors are kept as their three components, arrays over (root, triangle, problem), so that every
        step is one operation over all of them, each broadcast on leading axes (numpy's inner loops run over the
        problems: a short last axis, as the four roots would be, costs several times as much per element)."""
        Rn, T = tsel.shape[:2]
        ts = tsel.transpose(1, 0, 2)                                                 # (T, R, 3)
        bi = rows[None, :]
        Pv = [[X[bi, ts[..., i]] for X in self.XYZ] for i in range(3)]              # vertex i: 3 × (T,R)
        jv = [[self._rays[k][bi, ts[..., i]] for k in range(3)] for i in range(3)]
        a2 = _vdot(_vsub(Pv[1], Pv[2]), _vsub(Pv[1], Pv[2]))
        b2 = _vdot(_vsub(Pv[0], Pv[2]), _vsub(Pv[0], Pv[2]))
        c2 = _vdot(_vsub(Pv[0], Pv[1]), _vsub(Pv[0], Pv[1]))
        ca, cb, cg = _vdot(jv[1], jv[2]), _vdot(jv[0], jv[2]), _vdot(jv[0], jv[1])
        with np.errstate(all="ignore"):
            co = RES.p3p_quartic(a2, b2, c2, ca, cb, cg)                              # 5 × (T,R), v⁴ … v⁰
            lead = co[0]
            big = np.abs(co[0])
            for x in co[1:]:
                big = np.maximum(big, np.abs(x))
            good = okt.T & (np.abs(lead) > 1e-13 * big)
            inv = 1 / np.where(good, lead, 1.0)
            monic = [np.where(np.isfinite(y), y, 0.0) for y in (x * inv for x in co[1:])]
            v, real = quartic_real_roots(monic)                                       # (4,T,R)
            ok = good & real & (v > 0)
            u = RES.p3p_u(a2, b2, c2, ca, cb, cg, v)[0]
            den = 1 + u * u - 2 * u * cg
            ok &= (u > 0) & (den > 0) & (np.abs(ca * v - cg) > 1e-12)
            s1 = np.sqrt(c2 / np.where(ok, den, 1.0))
            Qv = [[s * r for r in jv[i]] for i, s in enumerate((s1, u * s1, v * s1))]   # camera frame
            T1, T2 = _vtriad(Pv), _vtriad(Qv)                                        # columns e1, e2, e3
            R = np.stack([T1[0][a] * T2[0][b] + T1[1][a] * T2[1][b] + T1[2][a] * T2[2][b] for a in range(3) for b in range(3)])
            S = np.stack([Pv[0][a] - (R[3 * a] * Qv[0][0] + R[3 * a + 1] * Qv[0][1] + R[3 * a + 2] * Qv[0][2]) for a in range(3)])
            K = 4 * T
            R, S, ok = R.reshape(3, 3, K, Rn), S.reshape(3, K, Rn), ok.reshape(K, Rn)
            ok &= np.isfinite(S.sum(axis=0) + R.sum(axis=(0, 1)))                  # a NaN or inf in any entry
        return np.where(ok, S, 0.0), np.where(ok, R, 0.0), ok

    def starts(self, scorer: "_Group"):
        """Candidate poses of the first triangle: (centres (3, K, B), rotations object ← camera (3, 3, K, B), cost
        (inf where not a pose) and points behind on ``scorer``'s points (K, B)); the problems that needed more
        triangles (indices) and their candidates of all triangles (the same four arrays over those problems).

        As the oracle: the largest triangle first; the other triangles only for problems where no pose of
        the first is in front of every point and reprojects them to 1e-4 of the image extent."""
        B = len(self.w)
        self._rays = self.rays(START_POOL)       # the triangles' vertices are among these
        triples, area = self.triples()
        rows = np.arange(B)
        tsel, okt = self.largest(triples, area, True)
        S, R, ok = self.p3p(rows, tsel, okt)
        cst, beh = scorer.score(S, R, ok, rows)
        extent = np.maximum(np.abs(self.ox), np.abs(self.oy)).max(axis=1) + self.f
        rms2 = cst / np.maximum(scorer.n, 1)
        fits = ((beh == 0) & (rms2 <= (extent * 1e-4) ** 2)).any(axis=0)
        more = np.flatnonzero(~fits)
        if not (len(more) and len(triples) > 1):
            return (S, R, cst, beh), np.zeros(0, int), None
        tsel, okt = self.largest(triples, area[:, more], False)
        S2, R2, o2 = self.p3p(more, tsel[:, 1:], okt[:, 1:])
        s2, b2 = scorer.score(S2, R2, o2, more)
        # the problems that need them: the first triangle's candidates and those of the next ones
        extra = tuple(np.concatenate([x[..., more], y], axis=-2) for x, y in ((S, S2), (R, R2), (cst, s2), (beh, b2)))
        return (S, R, cst, beh), more, extra

    def score(self, S, R, ok, rows):
        """Cost and points behind the camera (K, R) of poses: centres S (3, K, R), rotations R (3, 3, K, R), of
        problems rows, from the camera-frame vectors and the generated image of the camera vector (no angles).
        Points on the leading axis: (points, K, problems)."""
        c = self.reg["camera"]
        with np.errstate(all="ignore"):
            at = None if len(rows) == len(self.w) else rows                                     # rows: all, in order, or some
            col = lambda x: np.ascontiguousarray(_take(x, at).T)[:, None, :]                    # noqa: E731  (n, 1, R)
            d = [col(X) - S[k] for k, X in enumerate(self.XYZ)]                                 # (n, K, R)
            v = [R[0, j] * d[0] + R[1, j] * d[1] + R[2, j] * d[2] for j in range(3)]
            out = self.img(*v, _take(self.f, at))
            rx, ry = col(self.ox0) - out[0], col(self.oy0) - out[1]
            e = rx * rx
            e += ry * ry
            front = c["depth_sign"] * v[c["depth"]] > 0
            if self.padded:
                w = col(self.w)
                cst = (e * w).sum(axis=0)
                beh = np.sum(~front & (w > 0), axis=0)
            else:
                cst = e.sum(axis=0)
                beh = e.shape[0] - np.count_nonzero(front, axis=0)
        return np.where(ok & np.isfinite(cst), cst, np.inf), beh

    # --- refinement --------------------------------------------------------------------------
    def refine(self, S, R, idx):
        """Levenberg–Marquardt from poses S (M,3), R (M,3,3) (object ← camera) for problems idx (M,), in the
        camera-frame increment of :meth:`lin_increment`: (S, R, cost, iterations, converged, N), N the
        normal matrix (camera-frame increment) at the last linearisation, batch-last (6, 6, M).

        A step is kept when it lowers the cost, or when it is undamped and small (Gauss–Newton contracts
        near the solution without lowering the cost at every step when residuals are large); near the
        solution the damping is dropped.  Converged on an undamped step with every correction below
        :data:`STEP_FLOOR` (translations × (1 + |centre|), rotations in radians), or with δᵀNδ below the
        rounding floor of the residuals, or when the contraction of the last two undamped steps leaves less
        than that floor to go.

        One iteration for all the problems (steps, decisions, bookkeeping over all of them at once); each
        linearisation in buckets of point counts (:class:`_Buckets`: a problem on as many points as its bucket's
        largest count, not the group's)."""
        M = len(idx)
        sub = _Buckets(self, idx)     # the problems' data gathered once, rows in bucket order; below, indices into them
        S, R = S[sub.order], R[sub.order]
        with np.errstate(all="ignore"):
            N, g, cost = sub.lin(np.arange(M), S, R)                          # (6,6,M), (6,M), (M,)
        its = np.zeros(M, dtype=int)
        done = np.zeros(M, dtype=bool)
        S_out, R_out, c_out, N_out = np.full((M, 3), np.nan), np.full((M, 3, 3), np.nan), np.full(M, np.nan), np.full((6, 6, M), np.nan)
        # the state of the active problems, compacted as problems finish: loc indexes the M problems
        loc = np.flatnonzero(np.isfinite(cost))
        if len(loc) < M:
            S, R, N, g, cost = S[loc], R[loc], N[:, :, loc], g[:, loc], cost[loc]
        else:
            N, g = np.array(N), np.array(g)
        floor = sub.floor[loc]        # Σ w·e², e ≈ 2 ulp of |observation| + f: the rounding in the residuals
        lam = np.zeros(len(loc))
        prev = np.full(len(loc), np.inf)
        diag = (np.arange(6), np.arange(6))
        for _ in range(MAX_ITERATIONS):
            m = len(loc)
            if not m:
                break
            with np.errstate(all="ignore"):
                if lam.any():
                    Nd = N.copy()
                    Nd[diag] *= 1 + lam
                else:          # undamped (most steps): _ldl factors a copy of N itself
                    Nd = N
                F, ok = _ldl(Nd)
                ok &= np.isfinite(g).all(axis=0)
                delta = np.where(ok, _ldl_solve(F, g), 0.0)                 # (6, m)
                if not ok.all():     # not positive definite to float64 (a singular N): LU, as numpy solves it, or no step
                    for k in np.flatnonzero(~ok & np.isfinite(Nd).all(axis=(0, 1)) & np.isfinite(g).all(axis=0)):
                        try:
                            delta[:, k] = np.linalg.solve(Nd[:, :, k], g[:, k])
                            ok[k] = np.isfinite(delta[:, k]).all()
                        except np.linalg.LinAlgError:
                            delta[:, k] = 0.0
                tS, tR = self.moved(S, R, delta.T)
            its[loc] += 1
            ad = np.abs(delta)
            step = np.maximum(np.maximum.reduce(ad[:3] / (1 + np.abs(tS.T))), np.maximum.reduce(ad[3:]))
            gn = lam == 0
            pred = np.sum(g * delta, axis=0)   # δᵀNδ of an undamped step
            # ... or when the contraction r seen over the last two undamped steps puts what is left
            # (≈ pred·r²/(1 − r)²) below that floor, without one more linearisation to confirm it
            with np.errstate(all="ignore"):
                r2 = pred / prev
                left = pred * r2 / (1 - np.sqrt(r2)) ** 2
            final = ok & gn & ((step <= STEP_FLOOR) | (pred <= floor) | (np.isfinite(prev) & (r2 < 0.25) & (left <= floor)))
            # an undamped step predicted to reach an exact fit (cost − δᵀNδ at the rounding floor: error-free data) ends
            # the iteration when the cost it reaches is at that floor: there the next step's δᵀNδ ≤ cost ≤ floor
            # (Gauss–Newton's δᵀNδ is the projection of the residuals), the rule above
            exact = ok & gn & ~final & (cost - pred <= floor)
            # a step that ends the iteration if it is kept needs only its cost, not a new linearisation; where the
            # cost is far above the rounding floor (noisy data) not even that: Gauss–Newton's predicted cost − δᵀNδ
            # differs from it by the second-order residual term, ≪ δᵀNδ (≤ the floor, or what the contraction leaves
            # of it) — on the benchmark's noisy problems σ0 moves by ≤ 1e-11 of itself, the pose not at all; such a step
            # is kept as every final one is (undamped, small)
            quick = final | exact
            known = final & (cost > 1e12 * floor) & (step <= 1e-7)
            fi, fu = np.flatnonzero(quick & ~known), np.flatnonzero(~quick)
            c1 = np.empty(m)
            c1[known] = cost[known] - pred[known]
            lins = []      # (rows, N, g) of the steps relinearised
            with np.errstate(all="ignore"):
                if len(fi):
                    c1[fi] = sub.lin(loc[fi], tS[fi], tR[fi], cost_only=True)
                if len(fu):
                    Nt, gt, c1[fu] = sub.lin(loc[fu], tS[fu], tR[fu])
                    lins.append((fu, Nt, gt))
                reached = exact & (c1 <= floor)
                final |= reached
                fm = np.flatnonzero(exact & ~reached)      # the exact fit not reached: linearised after all
                if len(fm):
                    Nt, gt, c1[fm] = sub.lin(loc[fm], tS[fm], tR[fm])
                    lins.append((fm, Nt, gt))
            better = ok & np.isfinite(c1) & ((c1 <= cost) | (gn & (step <= 1e-7)))
            S[better], R[better], cost[better] = tS[better], tR[better], c1[better]
            for rows, Nt, gt in lins:
                bf = better[rows]
                if bf.any():
                    N[:, :, rows[bf]], g[:, rows[bf]] = Nt[:, :, bf], gt[:, bf]
            lam = np.where(better, np.where(lam > 1e-7, lam / 10, 0.0), np.where(lam == 0, 1e-4, lam * 10))
            lam[ok & (step <= 1e-7)] = 0.0     # near the solution: undamped
            prev = np.where(better & gn, pred, np.inf)
            # N at the last linearisation: a step that ends the iteration is not relinearised
            fin = better & final
            if fin.any():
                k = loc[fin]
                done[k], S_out[k], R_out[k], c_out[k], N_out[:, :, k] = True, S[fin], R[fin], cost[fin], N[:, :, fin]
            keep = ~fin & ok & (lam <= 1e12)
            if not keep.all():
                loc, S, R, N, g, cost, lam, prev, floor = (loc[keep], S[keep], R[keep], N[:, :, keep], g[:, keep], cost[keep],
                                                           lam[keep], prev[keep], floor[keep])
        back = np.argsort(sub.order)      # rows in bucket order -> the order of idx
        return S_out[back], R_out[back], c_out[back], its[back], done[back], N_out[:, :, back]

    @staticmethod
    def well_conditioned(N, limit=MAX_CONDITION):
        """Whether the condition number of N (6, 6, M; batch-last) scaled to unit diagonal (Nₛ) is at most ``limit``.

        Bounds first: Nₛ's largest eigenvalue lies in [1, 6] (unit diagonal), the inverse of its smallest
        in [tr(Nₛ⁻¹)/6, tr(Nₛ⁻¹)], so the condition number lies in [tr/6, 6·tr]; the eigenvalues are
        computed only where ``limit`` is inside that interval (widened by 2) or the inverse is not to be had."""
        with np.errstate(all="ignore"):
            k = np.arange(6)
            d = 1 / np.sqrt(N[k, k])                                                  # (6, M)
            Ns = N * d[:, None] * d[None, :]
            fin = np.isfinite(Ns.sum(axis=(0, 1)))
            F, pd = _ldl(Ns if fin.all() else np.where(fin, Ns, np.eye(6)[:, :, None]))
            tr = np.where(pd, _trace_of_inverse(F), np.nan)      # not positive definite to float64: the eigenvalues
            out = fin & (tr > 0) & (6 * tr <= limit / 2)         # (a factor 2 for the inverse's rounding)
            exact = np.flatnonzero(fin & ~out & ~(tr / 6 > 2 * limit))
            if len(exact):
                ev = np.linalg.eigvalsh(np.moveaxis(Ns[:, :, exact], -1, 0))
                out[exact] = ev[:, -1] / ev[:, 0] <= limit
        return out


class _Buckets:
    """Problems idx of a group in buckets of point counts (rounded up to a multiple of :data:`BUCKET`), each bucket
    the group of its problems on their first that many points (the rest is padding, weight 0): rows in bucket
    order (``order`` into idx), :meth:`lin` linearises any rows, one call of :meth:`_Group.lin_increment` per
    bucket they fall in."""

    def __init__(self, g: _Group, idx):
        edge = np.minimum(-(-g.n[idx] // BUCKET) * BUCKET, g.w.shape[1])
        self.order = np.argsort(edge, kind="stable")
        e = edge[self.order]
        cut = [0, *(np.flatnonzero(np.diff(e)) + 1), len(e)]
        self.subs = [g.subset(idx[self.order[a:b]], points=int(e[a])) for a, b in zip(cut[:-1], cut[1:])]
        self.bucket = np.repeat(np.arange(len(self.subs)), np.diff(cut))
        self.local = np.concatenate([np.arange(b - a) for a, b in zip(cut[:-1], cut[1:])]) if len(e) else np.zeros(0, int)
        self.floor = g.floor[idx[self.order]]

    def lin(self, rows, S, R, cost_only=False):
        """N (6, 6, k), g (6, k) and the cost (k,) (or the cost alone) at poses S, R of rows (k,; ascending)."""
        k = len(rows)
        c = np.empty(k)
        if not cost_only:
            N, g = np.empty((6, 6, k)), np.empty((6, k))
        b = self.bucket[rows]
        cut = [0, *(np.flatnonzero(np.diff(b)) + 1), k]
        for a, z in zip(cut[:-1], cut[1:]):
            sub = self.subs[b[a]]
            loc = self.local[rows[a:z]]
            loc = None if z - a == len(sub.f) else loc       # rows ascending: all of the bucket, in order
            if cost_only:
                c[a:z] = sub.lin_increment(S[a:z], R[a:z], loc, cost_only=True)
            else:
                N[:, :, a:z], g[:, a:z], c[a:z] = sub.lin_increment(S[a:z], R[a:z], loc, batch_last=True)
        return c if cost_only else (N, g, c)


def _pick(cS, cR, cst, beh, n, scale, floor):
    """The best start of each problem among candidates (centres cS (3, K, b), rotations cR (3, 3, K, b), cost cst and
    points behind beh (K, b)): fewest points behind, then least cost; whether there is none (``nostart``: no pose,
    or every point behind); the best candidate distinct from it, in front of every point, and whether it fits
    nearly as well (cost within :data:`RIVAL_START` of the best's, a rival minimum to refine too)."""
    ib = np.arange(cst.shape[1])
    fin = np.isfinite(cst)
    key = np.where(fin, beh + cst / (1 + np.where(fin, cst, 0).max(axis=0)), np.inf)
    first = np.argmin(key, axis=0)
    S1, R1 = cS[:, first, ib], cR[:, :, first, ib]                                   # (3,b), (3,3,b)
    nostart = ~np.isfinite(key[first, ib]) | (beh[first, ib] == n)
    dist = _distinct(cS, S1, cR, R1, scale) & fin & (beh == 0)
    key2 = np.where(dist, cst, np.inf)
    second = np.argmin(key2, axis=0)
    rival = np.isfinite(key2[second, ib]) & (key2[second, ib] <= RIVAL_START * cst[first, ib] + floor)
    return S1, R1, nostart, cS[:, second, ib], cR[:, :, second, ib], rival


def _floor(g: _Group):
    """Costs below this are rounding (≈ 1e-24 of Σ w·|observation|², i.e. 1e-12 of the image scale, squared)."""
    return 1e-24 * (1 + np.einsum("bn,bn->b", g.w, g.ox * g.ox + g.oy * g.oy))


def _distinct(Sp, Sq, Rp, Rq, scale):
    """Poses differ beyond float64 noise: centres relative to the scene, rotations entry by entry (two angle
    triples of one rotation are the same pose).  Centres indexable by component (Sp[k], k < 3), rotations by
    entry (Rp[i][k]), each component an array of one broadcastable shape."""
    with np.errstate(all="ignore"):
        dpos = _absmax([Sp[k] - Sq[k] for k in range(3)]) > 1e-6 * scale
        drot = _absmax([Rp[i][k] - Rq[i][k] for i in range(3) for k in range(3)]) > 1e-6
    return dpos | drot


def _absmax(parts):
    """max |x| over the arrays ``parts`` (element by element; numpy's reductions over a short last axis are slow).
    NaN propagates, as in ndarray.max."""
    m = np.abs(parts[0])
    for x in parts[1:]:
        np.maximum(m, np.abs(x), out=m)
    return m


def resect_batch(convention: str, f, x0, y0, obs, P, mask=None) -> BatchResult:
    """Resect B problems of one camera convention at once.

    ``f, x0, y0``: (B,); ``obs``: (B, n, 2) image coordinates; ``P``: (B, n, 3) object points;
    ``mask``: (B, n) bool, False for padding (default: all points present).
    """
    if convention not in REG or REG[convention]["camera"] is None:
        raise ValueError(f"not a camera convention: {convention!r}")
    obs, P = np.asarray(obs, float), np.asarray(P, float)
    B, n = P.shape[:2]
    mask = np.ones((B, n), bool) if mask is None else np.asarray(mask, bool)
    f, x0, y0 = (np.broadcast_to(np.asarray(v, float), (B,)).copy() for v in (f, x0, y0))
    # points first (padding, weight 0, is filled with a copy of the first point: _components)
    if (mask[:, 1:] & ~mask[:, :-1]).any():
        order = np.argsort(~mask, axis=1, kind="stable")
        obs, P = np.take_along_axis(obs, order[..., None], 1), np.take_along_axis(P, order[..., None], 1)
        mask = np.take_along_axis(mask, order, 1)
    k = max(int(mask.sum(axis=1).max()), 1) if B else 1
    return _resect_group(convention, f, x0, y0, obs[:, :k], P[:, :k], mask[:, :k])


def _resect_group(convention, f, x0, y0, obs, P, mask) -> BatchResult:
    """All problems of one convention: the geometry, the starts (on the first :data:`START_POOL` points) and the
    decision at once, the refinement in buckets of point counts (:meth:`_Group.refine_by_points`)."""
    B = len(P)
    refusal = [None] * B
    params = np.full((B, 6), np.nan)
    sigma0 = np.full(B, np.nan)
    iterations = np.zeros(B, dtype=int)
    count = mask.sum(axis=1)
    comps = _components(obs, P, mask)
    # geometry
    w = mask.astype(float)
    Pc = comps[:3]                                                                   # (B, n) each
    d = [(x - (np.einsum("bn,bn->b", x, w) / np.maximum(count, 1))[:, None]) * w for x in Pc]
    S = np.empty((B, 3, 3))
    for i in range(3):
        for j in range(i, 3):
            S[:, i, j] = S[:, j, i] = np.einsum("bn,bn->b", d[i], d[j])
    scale = 1 + _absmax([x * w for x in Pc]).max(axis=1)
    # coincident: σ₀ ≤ 1e-12·scale; collinear: σ₁ ≤ 1e-12·σ₀ (σ² the eigenvalues λ of the scatter S).
    # λ₀ ≥ tr/3 and λ₁ ≥ c₂/(3λ₀) ≥ c₂/(3·tr) (c₂ the sum of S's principal 2×2 minors): where these
    # bounds clear the thresholds by far more than float64 rounding, the eigenvalues are not needed
    tr = np.einsum("bii->b", S)
    c2 = (S[:, 0, 0] * S[:, 1, 1] - S[:, 0, 1] ** 2 + S[:, 0, 0] * S[:, 2, 2] - S[:, 0, 2] ** 2
          + S[:, 1, 1] * S[:, 2, 2] - S[:, 1, 2] ** 2)
    bad_geom = np.zeros(B, bool)
    doubt = np.flatnonzero(~((tr > 3e-20 * scale * scale) & (c2 > 1e-12 * tr * tr)))
    if len(doubt):
        sv = np.sqrt(np.maximum(np.linalg.eigvalsh(S[doubt]), 0))[:, ::-1]
        bad_geom[doubt] = (sv[:, 0] <= 1e-12 * scale[doubt]) | (sv[:, 1] <= 1e-12 * sv[:, 0])
    live = np.ones(B, bool)
    for b in np.flatnonzero(count < 3):
        refusal[b], live[b] = "too-few-points", False
    for b in np.flatnonzero(bad_geom & live):
        refusal[b], live[b] = "degenerate-geometry", False
    if not live.any():
        return BatchResult(params, sigma0, iterations, refusal)
    L = np.flatnonzero(live)
    g = _Group(convention, f[L], x0[L], y0[L], None, None, mask[L], comps=[c[L] for c in comps] if len(L) < B else comps)
    ib = np.arange(len(L))
    pool = min(P.shape[1], START_POOL)      # starts are scored on the points they were drawn from
    gp = g.first_points(pool)
    first, more, extra = g.starts(gp)
    fl = _floor(gp)
    S1, R1, nostart, S2, R2, rival = _pick(*first, gp.n, scale[L], fl)
    if len(more):     # the problems whose first triangle did not fit: picked among the candidates of all triangles
        for x, y in zip((S1, R1, nostart, S2, R2, rival), _pick(*extra, gp.n[more], scale[L][more], fl[more])):
            x[..., more] = y
    runs = [(S1.T, np.moveaxis(R1, -1, 0), np.ones(len(L), bool)),
            (S2.T, np.moveaxis(R2, -1, 0), rival)][:REFINED_STARTS]
    best_p = np.full((len(L), 6), np.nan)
    best_R = np.full((len(L), 3, 3), np.nan)
    best_c = np.full(len(L), np.inf)
    best_N = np.full((6, 6, len(L)), np.nan)          # batch-last
    best_it = np.zeros(len(L), dtype=int)
    other_p = np.full((len(L), 6), np.nan)
    other_R = np.full((len(L), 3, 3), np.nan)
    other_c = np.full(len(L), np.inf)
    # both runs in one refinement (a problem with two starts is two rows of it)
    sels = [np.flatnonzero(use & ~nostart) for _, _, use in runs]
    Sall, Rall, call, itall, convall, Nall = g.refine(np.concatenate([p0[sel] for (p0, _, _), sel in zip(runs, sels)]),
                                                      np.concatenate([R0[sel] for (_, R0, _), sel in zip(runs, sels)]),
                                                      np.concatenate(sels))
    off = 0
    for k, sel in enumerate(sels):
        part = slice(off, off + len(sel))
        off += len(sel)
        S, R, cost, its, conv, N = Sall[part], Rall[part], call[part], itall[part], convall[part], Nall[:, :, part]
        best_it[sel] += its
        s_, pp, RR, cc, NN = sel[conv], np.concatenate([S, np.zeros_like(S)], axis=1)[conv], R[conv], cost[conv], N[:, :, conv]
        if k == 0:
            best_p[s_], best_R[s_], best_c[s_], best_N[:, :, s_] = pp, RR, cc, NN
            continue
        # a second minimum; the same minimum reached twice keeps the first run's answer
        other = (_distinct(pp.T, best_p[s_].T, RR.transpose(1, 2, 0), best_R[s_].transpose(1, 2, 0), scale[L][s_])
                 | ~np.isfinite(best_c[s_]))
        swap = other & (cc < best_c[s_])
        keep = other & ~swap
        o, q = s_[keep], s_[swap]
        other_p[o], other_R[o], other_c[o] = pp[keep], RR[keep], cc[keep]
        other_p[q], other_R[q], other_c[q] = best_p[q], best_R[q], best_c[q]
        best_p[q], best_R[q], best_c[q], best_N[:, :, q] = pp[swap], RR[swap], cc[swap], NN[:, :, swap]
    have = np.isfinite(best_c)
    # angles in the principal range of the convention (read from the matrix)
    R = np.where(have[:, None, None], best_R, np.eye(3))
    published = np.swapaxes(R, -1, -2) if g.reg["transpose"] else R
    best_p[:, 3:] = np.where(have[:, None], angles_of_batch(convention, published), np.nan)
    hv = np.flatnonzero(have)
    behind = np.zeros(len(L), dtype=int)
    conditioned = np.zeros(len(L), bool)
    if len(hv):
        behind[hv] = g.behind(best_p[hv], hv, best_R[hv])
        # the condition of the normal matrix (last linearisation) in the published parameters: centre and angles
        with np.errstate(all="ignore"):
            conditioned[hv] = g.well_conditioned(g.normal_in_angles(best_N[:, :, hv], best_p[hv], best_R[hv]))
    # a second minimum: distinct, in front, and its cost not distinguishable from the best
    with np.errstate(all="ignore"):
        twin = np.isfinite(other_c) & (other_c - best_c <= AMBIGUOUS_COST * best_c + _floor(g))
    tw = np.flatnonzero(twin)
    if len(tw):   # a mirror pose (the points behind the camera) fits as well and is no rival
        twin[tw] = g.behind(other_p[tw], tw, other_R[tw]) == 0
    r = np.maximum(2 * g.n - 6, 0)
    iterations[L] = best_it
    # the first reason that applies, in this order (np.select takes the first true condition)
    why = np.select([nostart, ~have, behind > 0, ~conditioned, twin],
                    ["degenerate-geometry", "not-converged", "behind", "ill-conditioned", "ambiguous"], "")
    answer = why == ""
    A = L[answer]
    params[A] = best_p[answer]
    with np.errstate(all="ignore"):
        sigma0[A] = np.where(r[answer] > 0, np.sqrt(best_c[answer] / np.maximum(r[answer], 1)), 0.0)
    for k in np.flatnonzero(~answer):
        refusal[L[k]] = str(why[k])
    return BatchResult(params, sigma0, iterations, refusal)


def resect_inputs(inputs: list[dict]) -> list:
    """Golden-style resection inputs -> per input a dict of outputs (as the candidate's
    ``resection`` family answers) or a :class:`~eo_reference.candidates.protocol.Refusal`."""
    from ..protocol import Refusal

    out: list = [None] * len(inputs)
    groups: dict[str, list[int]] = {}
    for k, inp in enumerate(inputs):
        name = inp.get("convention")
        if name not in REG:
            out[k] = Refusal("unknown-convention")
        elif REG[name]["camera"] is None:
            out[k] = Refusal("bad-case")
        elif len({p["id"] for p in inp["points"]}) != len(inp["points"]):
            out[k] = Refusal("bad-case")          # a repeated point id: a malformed case file
        else:
            groups.setdefault(name, []).append(k)
    for name, ks in groups.items():
        n = max(len(inputs[k]["points"]) for k in ks)
        B = len(ks)
        obs, P, mask = np.zeros((B, n, 2)), np.zeros((B, n, 3)), np.zeros((B, n), bool)
        f, x0, y0 = np.zeros(B), np.zeros(B), np.zeros(B)
        for i, k in enumerate(ks):
            inp = inputs[k]
            cam = inp["camera"]
            f[i], x0[i], y0[i] = float(cam["f"]), float(cam.get("x0", "0")), float(cam.get("y0", "0"))
            pts = inp["points"]
            m = len(pts)
            if m:
                obs[i, :m] = [[float(v) for v in p["image"]] for p in pts]
                P[i, :m] = [[float(v) for v in p["object"]] for p in pts]
                mask[i, :m] = True
        res = resect_batch(name, f, x0, y0, obs, P, mask)
        angles = REG[name]["angles"]
        for i, k in enumerate(ks):
            if res.refusal[i] is not None:
                out[k] = Refusal(PROTOCOL_CODE[res.refusal[i]])
                continue
            p = res.params[i]
            o = {"X_S": p[0], "Y_S": p[1], "Z_S": p[2], "sigma0": res.sigma0[i]}
            o.update({a: np.degrees(t) for a, t in zip(angles, p[3:])})
            out[k] = o
    return out
