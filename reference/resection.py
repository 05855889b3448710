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
  computed); iteration stops when max|δ| ≤ 10^(8 − digits)·(1 + max|p|), the threshold set by
  the working precision, or after :data:`MAX_ITERATIONS` (``not-converged``).  At the end:
  σ0 = √(vᵀPv / r) with redundancy r = 2n − u, the covariance σ0²·N⁻¹, standard deviations and
  correlations (from N⁻¹, so that they are defined on error-free data too), residuals per point,
  and the condition number of N after scaling it to unit diagonal.
* No guess needed: with ``initial`` null the start is the best P3P pose (Grunert's quartic, the
  absolute orientation of the three points by SVD) over well-spread triples, judged by the
  weighted reprojection error of all points.  With exactly three points every P3P pose that
  refines to an exact fit is returned and the answer is flagged ambiguous.
* Separate determination (lecture Q9): the centre from the equal-angle equations (9.1) over all
  n(n−1)/2 pairs (image rays taken from the principal point, the audit's correction of (9.1)),
  solved by Gauss–Newton; then the rotation as the orthogonal best fit of the unit rays
  (9.3) by SVD; then the angles by the registry's formulas (for lecture-first-system these are
  the lecture's α = atan2(a3, c3), ω = asin(−b3), κ = atan2(b1, b2)).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from fractions import Fraction
from typing import Sequence

import mpmath
from mpmath import mp

from . import rotation
from ._generated import collinearity as gen
from ._generated import resection as closed
from .angles import ExactAngle, angle_value
from .errors import EOError
from .precision import Info, fraction_of, to_mpf

MAX_ITERATIONS = 100
START_TRIPLES = 4            # P3P is tried on this many best-spread triples (largest object triangles)
START_DIGITS = 25            # the closed-form start is computed at this precision (then refined)
ILL_CONDITIONED = mpmath.mpf(10) ** 10   # scaled condition number above which a warning is given

# --- stated limits and thresholds (docs/limits.md) ------------------------------------------
MAX_POINTS = 200             # Gauss–Newton at <= 50 digits: O(n) per iteration, at two precisions (~40 s)
MAX_PAIRS_SEPARATE = 780     # separate determination at <= 50 digits: all n(n−1)/2 pairs per iteration (n <= 40)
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
    e1 = [c / _norm(u) for c in u]
    n = _cross(u, w)
    e3 = [c / _norm(n) for c in n]
    e2 = _cross(e3, e1)
    return [[e1[i], e2[i], e3[i]] for i in range(3)]


def _triad_rotation(Q, P):
    """The rotation taking triangle Q onto the congruent triangle P (R·(Q_k − Q_0) = P_k − P_0): R = F_P·F_Qᵀ."""
    FP, FQ = _triad(P), _triad(Q)
    return [[_dot(FP[i], FQ[j]) for j in range(3)] for i in range(3)]


def _check_geometry(P):
    n = len(P)
    c = [mpmath.fsum(p[i] for p in P) / n for i in range(3)]
    M = mpmath.matrix(3, 3)
    for p in P:
        d = _sub(p, c)
        for i in range(3):
            for j in range(3):
                M[i, j] += d[i] * d[j]
    ev = sorted(mp.eigsy(M)[0])
    scale = max(abs(x) for p in P for x in p) ** 2      # relative: the units of the object are the case's
    tiny = mpmath.mpf(10) ** (-(mp.dps // 2))
    # coincident: a spread below 10^(-dps/2) of the largest coordinate (the stated limit OBJECT_OFFSET_RATIO
    # at 30 digits); the scatter's eigenvalues are squares of lengths, hence tiny²
    if ev[2] <= scale * tiny ** 2:
        raise EOError("degenerate-geometry", "the control points coincide")
    if ev[1] <= ev[2] * tiny:
        raise EOError("degenerate-geometry", "the control points are collinear: the pose is not determined")


class _Problem:
    """The case at the working precision."""

    def __init__(self, case: ResectionCase, checked: bool = False, coarse: bool = False):
        """``checked``: validate_case has run; ``coarse``: the same case re-read at a lower precision for the start
        (its geometry was checked at the working precision, where a small spread far from the origin still shows)."""
        if not checked:
            validate_case(case)
        self.case = case
        self.conv, self.forward, self.jacobian = _fns(case.convention)
        self.ids = [p.id for p in case.points]
        self.obs = [[to_mpf(v) for v in p.image] for p in case.points]
        self.P = [[to_mpf(v) for v in p.object] for p in case.points]
        self.w = [to_mpf(p.weight) for p in case.points]
        self.f, self.x0, self.y0 = to_mpf(case.f), to_mpf(case.x0), to_mpf(case.y0)
        self.u = 9 if case.interior else 6
        n = len(self.P)
        if 2 * n < self.u:
            raise EOError("too-few-points", f"{self.u} unknowns need at least {(self.u + 1) // 2} points, got {n}")
        if any(w <= 0 for w in self.w):
            raise EOError("bad-case", "points: weights must be positive")
        if not coarse:
            _check_geometry(self.P)

    def interior(self, p):
        return (p[6], p[7], p[8]) if self.case.interior else (self.f, self.x0, self.y0)

    def residuals(self, p):
        f, x0, y0 = self.interior(p)
        out = []
        for (x, y), P in zip(self.obs, self.P):
            cx, cy = self.forward(p[0], p[1], p[2], p[3], p[4], p[5], f, x0, y0, *P)
            out.append((x - cx, y - cy))
        return out

    def in_front(self, p) -> list[bool]:
        R = rotation.matrix_from_angles(self.case.convention, p[3:6])
        R = _transpose(R) if self.conv["transpose"] else R           # object ← camera
        cam = self.conv["camera"]
        out = []
        for P in self.P:
            v = _mat_vec(_transpose(R), _sub(P, p[:3]))
            out.append(cam["depth_sign"] * v[cam["depth"]] > 0)
        return out

    def normal(self, p):
        """N = AᵀPA, g = AᵀPv and vᵀPv at p, summed point by point in the order of the points.

        The arithmetic is that of the lecture's sums, operation for operation ((w·a_i)·a_j, summed in
        point order), so that a solve's digits do not depend on how fast this runs: w·a_i is formed
        once per row, the sums are kept in plain lists, and N is filled by symmetry where w = 1
        (there a_i·a_j and a_j·a_i are the same rounded product)."""
        f, x0, y0 = self.interior(p)
        u = self.u
        N = [[mpmath.mpf(0)] * u for _ in range(u)]
        g = [mpmath.mpf(0)] * u
        vtpv = mpmath.mpf(0)
        args = p[:6]
        symmetric = all(w == 1 for w in self.w)
        for (x, y), P, w in zip(self.obs, self.P, self.w):
            cx, cy = self.forward(*args, f, x0, y0, *P)
            J = self.jacobian(*args, f, x0, y0, *P)
            for row, v in ((J[0], x - cx), (J[1], y - cy)):
                a = row[:u]
                for i in range(u):
                    wa = w * a[i]
                    g[i] += wa * v
                    Ni = N[i]
                    if symmetric:
                        for j in range(i, u):
                            Ni[j] += wa * a[j]
                    else:
                        for j in range(u):
                            Ni[j] += wa * a[j]
                vtpv += w * v * v
        if symmetric:
            for i in range(u):
                for j in range(i):
                    N[i][j] = N[j][i]
        return mpmath.matrix(N), mpmath.matrix(g), vtpv

    def second_order(self, p):
        """S = Σ w·v·∇²(x, y) (u×u), the second-order residual term of the Hessian of vᵀPv/2 = N − S.

        By forward differences of the derived Jacobian, step h = 10^(−dps/2)·(1 + |p_j|): accurate to
        about half the working digits, which is all a Newton step needs of it (the step's fixed point
        does not depend on S)."""
        f, x0, y0 = self.interior(p)
        u = self.u
        base = []
        for (x, y), P in zip(self.obs, self.P):
            cx, cy = self.forward(*p[:6], f, x0, y0, *P)
            base.append((x - cx, y - cy, self.jacobian(*p[:6], f, x0, y0, *P)))
        S = mpmath.matrix(u, u)
        tiny = mpmath.mpf(10) ** (-(mp.dps // 2))
        for j in range(u):
            h = tiny * (1 + abs(p[j]))
            q = list(p)
            q[j] += h
            fq, x0q, y0q = self.interior(q)
            col = [mpmath.mpf(0)] * u
            for (vx, vy, J), P, w in zip(base, self.P, self.w):
                Jq = self.jacobian(*q[:6], fq, x0q, y0q, *P)
                for i in range(u):
                    col[i] += w * (vx * (Jq[0][i] - J[0][i]) + vy * (Jq[1][i] - J[1][i]))
            for i in range(u):
                S[i, j] = col[i] / h
        return (S + S.T) / 2

    # --- the start ------------------------------------------------------------------------
    def bearings(self):
        out = []
        for x, y in self.obs:
            r = _camera_vector(self.conv, x - self.x0, y - self.y0, self.f)
            L = _norm(r)
            out.append([c / L for c in r])
        return out

    def pose_from_rotation(self, R, S):
        published = _transpose(R) if self.conv["transpose"] else R
        sol = rotation.angles_from_matrix(self.case.convention, published)
        p = list(S) + list(sol.solutions[0])
        if self.case.interior:
            p += [self.f, self.x0, self.y0]
        return p

    def p3p(self, idx) -> list[list[mpmath.mpf]]:
        j = [self.bearings()[i] for i in idx]
        P = [self.P[i] for i in idx]
        a2 = _dot(_sub(P[1], P[2]), _sub(P[1], P[2]))
        b2 = _dot(_sub(P[0], P[2]), _sub(P[0], P[2]))
        c2 = _dot(_sub(P[0], P[1]), _sub(P[0], P[1]))
        ca, cb, cg = _dot(j[1], j[2]), _dot(j[0], j[2]), _dot(j[0], j[1])
        coeffs = closed.p3p_quartic(a2, b2, c2, ca, cb, cg)
        poses = []
        try:
            roots = mpmath.polyroots(coeffs, maxsteps=100, extraprec=mp.prec)
        except mpmath.libmp.NoConvergence:
            return poses
        tiny = mpmath.mpf(10) ** (-(mp.dps // 2))
        for root in roots:
            if abs(mpmath.im(root)) > tiny * (1 + abs(root)):
                continue
            v = mpmath.re(root)
            if v <= 0 or abs(ca * v - cg) <= tiny:
                continue
            u = closed.p3p_u(a2, b2, c2, ca, cb, cg, v)[0]
            den = 1 + u * u - 2 * u * cg
            if u <= 0 or den <= 0:
                continue
            s1 = mpmath.sqrt(c2 / den)
            s = [s1, u * s1, v * s1]
            Q = [[s[k] * c for c in j[k]] for k in range(3)]
            R = _triad_rotation(Q, P)
            S = _sub(P[0], _mat_vec(R, Q[0]))
            poses.append(self.pose_from_rotation(R, S))
        return poses

    def rms(self, p):
        res = self.residuals(p)
        return mpmath.sqrt(mpmath.fsum(vx * vx + vy * vy for vx, vy in res) / len(res))

    def cost(self, p):
        res = self.residuals(p)
        behind = sum(1 for ok in self.in_front(p) if not ok)
        return (behind, mpmath.fsum(w * (vx * vx + vy * vy) for w, (vx, vy) in zip(self.w, res)))

    def triples(self):
        n = len(self.P)
        if n <= 7:
            chosen = list(range(n))
        else:   # farthest-point sampling from the centroid: a deterministic, well-spread subset
            c = [mpmath.fsum(p[i] for p in self.P) / n for i in range(3)]
            chosen = [max(range(n), key=lambda i: (_norm(_sub(self.P[i], c)), -i))]
            while len(chosen) < 7:
                chosen.append(max((i for i in range(n) if i not in chosen),
                                  key=lambda i: (min(_norm(_sub(self.P[i], self.P[k])) for k in chosen), -i)))
        triples = list(itertools.combinations(sorted(chosen), 3))
        area = lambda t: _norm(_cross(_sub(self.P[t[1]], self.P[t[0]]), _sub(self.P[t[2]], self.P[t[0]])))  # noqa: E731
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

    def closed_form_starts(self) -> list[list[mpmath.mpf]]:
        """The P3P poses over well-spread triples, best first (see the module doc)."""
        # A start needs no more than START_DIGITS: Gauss–Newton converges quadratically from it at the
        # working precision (the same problem, re-read at that precision, is refined from there).
        outer = mp.dps
        with mp.workdps(min(outer, START_DIGITS)):
            coarse = _Problem(self.case, checked=True, coarse=True)
            candidates = []
            extent = max(abs(v) for xy in coarse.obs for v in xy) + coarse.f
            for t in coarse.triples():
                candidates.extend(coarse.p3p(t))
                # a pose that already reprojects every point to 1e-4 of the image extent is a good enough
                # start; other triples are tried only when no pose of those so far does
                if any(coarse.cost(c)[0] == 0 and coarse.rms(c) <= extent / 10**4 for c in candidates):
                    break
            if not candidates:
                raise EOError("degenerate-geometry", "no closed-form start: the control points do not determine a pose "
                              "(all behind the camera, or on a critical configuration)")
            scored = sorted(((coarse.cost(c), k) for k, c in enumerate(candidates)), key=lambda t: (t[0], t[1]))
            if scored[0][0][0] == len(coarse.P):
                raise EOError("degenerate-geometry", "every closed-form pose puts the control points behind the camera")
            ordered = [candidates[k] for _, k in scored]
        return [[mpmath.mpf(v) for v in c] for c in ordered]


#: step ratio above which Gauss–Newton is taken to converge only linearly (large residuals): there a
#: warm-started run switches to Newton's step with the second-order residual term
LINEAR_RATIO = mpmath.mpf(10) ** -12


def linearised_step(prob: "_Problem", p: list, S=None) -> tuple:
    """Lecture Q8, one correction: the normal equations N·δ = g at the pose p (N − S·… with the
    second-order term S when given), solved; returns (N, g, vᵀPv, δ, p + δ)."""
    N, g, vtpv = prob.normal(p)
    if S is not None:
        N = N - S
    try:
        delta = mpmath.lu_solve(N, g)
    except ZeroDivisionError:
        raise EOError("degenerate-geometry", "the normal matrix is singular: the points do not determine the pose") from None
    return N, g, vtpv, delta, [a + delta[i] for i, a in enumerate(p)]


def gauss_newton(prob: _Problem, p: list[mpmath.mpf], newton: bool = False) -> tuple[list[mpmath.mpf], int, list[mpmath.mpf], bool]:
    """Lecture Q8: iterate the linearised least squares from p. Returns (p, iterations, history, converged).

    ``newton``: where two successive corrections show linear convergence (ratio above
    :data:`LINEAR_RATIO`: residuals large enough that the Gauss–Newton model is poor), the step becomes
    Newton's, (N − S)·δ = g with S = Σ w·v·∇²(x, y) (:meth:`_Problem.second_order`, evaluated once, at the
    switch, and kept: the convergence stays far faster than linear as long as the step is small against
    the pose).  The fixed point is the same (∇(vᵀPv) = 0), so the result is too; used for the certification's
    higher-precision run, which starts at the lower run's solution."""
    history = []
    S = None
    for it in range(1, MAX_ITERATIONS + 1):
        _, _, _, delta, p = linearised_step(prob, p, S)
        step = max(abs(delta[i]) for i in range(prob.u))
        history.append(step)
        if step <= mpmath.mpf(10) ** (8 - mp.dps) * (1 + max(abs(a) for a in p)):
            return p, it, history, True
        if newton and S is None and len(history) >= 2 and history[-2] and step > LINEAR_RATIO * history[-2]:
            S = prob.second_order(p)
    return p, MAX_ITERATIONS, history, False


def _unknown_names(prob: _Problem) -> list[str]:
    names = ["X_S", "Y_S", "Z_S", *prob.conv["angles"]]
    return names + (["f", "x0", "y0"] if prob.case.interior else [])


def _statistics(prob: _Problem, p) -> dict:
    N, _, vtpv = prob.normal(p)
    n = len(prob.P)
    r = 2 * n - prob.u
    try:
        Q = mpmath.inverse(N)
    except ZeroDivisionError:       # converged, but the normal matrix is singular there (e.g. f, x0, y0 from a plane)
        raise _rank_verdict(prob, p, "at the solution") from None
    sigma0 = mpmath.sqrt(vtpv / r) if r > 0 else None
    names = _unknown_names(prob)
    std = {k: sigma0 * mpmath.sqrt(Q[i, i]) for i, k in enumerate(names)} if sigma0 is not None else None
    std_arcsec = {k: v * 648000 / mpmath.pi for k, v in std.items() if k in prob.conv["angles"]} if std else None
    corr = {a: {b: Q[i, j] / mpmath.sqrt(Q[i, i] * Q[j, j]) for j, b in enumerate(names)} for i, a in enumerate(names)}
    d = [1 / mpmath.sqrt(N[i, i]) for i in range(prob.u)]
    scaled = mpmath.matrix([[N[i, j] * d[i] * d[j] for j in range(prob.u)] for i in range(prob.u)])
    ev = mp.eigsy(scaled)[0]
    cond = max(ev) / min(ev)
    res = prob.residuals(p)
    return {
        "sigma0": sigma0, "redundancy": str(r), "std": std, "std_arcsec": std_arcsec, "correlations": corr, "condition_number": cond,
        "residuals": {pid: {"vx": vx, "vy": vy} for pid, (vx, vy) in zip(prob.ids, res)},
    }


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
    tol = mpmath.mpf(10) ** (-(mp.dps // 2))
    return (max(abs(x - y) for x, y in zip(a[:3], b[:3])) <= tol * scale
            and all(abs(mpmath.sin((x - y) / 2)) <= tol for x, y in zip(a[3:6], b[3:6])))


def solve(case: ResectionCase, method: str = "gauss-newton", warm: list | None = None, full: bool = True) -> dict:
    """Resection at the working precision (certify the result). ``method``: gauss-newton | separate.

    ``full=False``: the pose and σ0 only, no covariance, correlations, condition number or residuals
    (what the golden families publish; the same digits).

    ``warm``: a pose (exact rationals, e.g. the same case's solution at a lower precision) to start from
    instead of the closed-form start; the answer is the same fixed point, reached in fewer iterations.
    Not used with three points (every P3P pose is followed there)."""
    if method not in ("gauss-newton", "separate"):
        raise EOError("usage", f"unknown method {method!r}; use gauss-newton or separate")
    validate_case(case, method)
    prob = _Problem(case, checked=True)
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
        solutions.sort(key=lambda s: [mpmath.nstr(v, 20) for v in s[0][:3]])
        p, it, hist = solutions[0]
        out = _assemble(prob, p, it, hist, method="gauss-newton")
        out["ambiguous"] = len(solutions) > 1
        out["solutions"] = [_pose_result(prob, s[0]) for s in solutions]
        return out
    start, p, it, hist, notes = _warm(prob, warm) if warm is not None else (None,) * 5
    if start is None:
        start, p, it, hist, notes = _refine(prob)
    if method == "gauss-newton":
        out = _assemble(prob, p, it, hist, method, full)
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


#: the key under which :func:`solve` leaves its least-squares pose (exact rationals, an :class:`Info`
#: leaf: not published) for a warm start at the next precision
POSE_KEY = "_pose"


def _warm(prob: _Problem, warm: list):
    """Gauss–Newton (Newton's step where it converges only linearly) from a lower precision's solution;
    (None, …) when that does not end at a pose facing every point (then the cold route is taken)."""
    start = [to_mpf(v) for v in warm]
    try:
        p, it, hist, ok = gauss_newton(prob, start, newton=True)
    except EOError:
        return (None,) * 5
    if not ok or not all(prob.in_front(p)):
        return (None,) * 5
    return start, p, it, hist, []


def max_points(method: str, digits: int = BUDGET_DIGITS) -> int:
    """The most control points solved by ``method`` at ``digits`` (docs/limits.md)."""
    shrink = Fraction(BUDGET_DIGITS, max(digits, BUDGET_DIGITS)) ** 2
    if method == "separate":
        pairs = int(MAX_PAIRS_SEPARATE * shrink)
        n = 1
        while (n + 1) * n // 2 <= pairs:
            n += 1
        return max(n, MIN_POINTS_SEPARATE)
    return max(int(MAX_POINTS * shrink), 6)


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
    centroid = [sum(p.object[i] for p in case.points) / n for i in range(3)]
    spread2 = max(sum((p.object[i] - centroid[i]) ** 2 for i in range(3)) for p in case.points)
    if n > 1 and spread2 != 0 and (spread2 < OBJECT_SPREAD_MIN ** 2 or big ** 2 > OBJECT_OFFSET_RATIO ** 2 * spread2):
        raise EOError("out-of-range", f"points: the control points spread over {_brief(spread2, sqrt=True)} object units "
                      f"around coordinates up to {_brief(big)}; the spread must be at least 10^-12 and at least "
                      "10^-15 of the largest coordinate (reduce the coordinates to a nearby origin, or change the unit)")


def _brief(q: Fraction, sqrt: bool = False) -> str:
    with mp.workdps(15):
        v = to_mpf(q)
        return mpmath.nstr(mpmath.sqrt(v) if sqrt else v, 6)


def _start_problem(prob: _Problem, p) -> str | None:
    """Why a user start cannot be iterated from (or None): on a control point, not facing every point."""
    spread = max(_norm(_sub(P, prob.P[0])) for P in prob.P)
    tiny = mpmath.mpf(10) ** (-(mp.dps // 2))
    near = min(range(len(prob.P)), key=lambda i: _norm(_sub(prob.P[i], p[:3])))
    if _norm(_sub(prob.P[near], p[:3])) <= tiny * spread:
        return f"the initial position lies on control point {prob.ids[near]!r}"
    behind = sum(1 for ok in prob.in_front(p) if not ok)
    if behind:
        return f"{behind} of {len(prob.P)} control points lie behind the camera at the initial pose (upside down?)"
    return None


def _start_warning(reason: str) -> dict:
    return {"code": "start-replaced", "message": f"{reason}; the closed-form (P3P) start was used instead"}


def _refine(prob: _Problem):
    """Gauss–Newton from the user's start if it is sound and reaches the best fit, else from the closed form.

    Returns (start, p, iterations, history, notes); ``notes`` are warnings (``start-replaced``).
    A singular normal matrix from the closed-form start is ``degenerate-geometry`` only when the
    design has deficient rank there (:func:`_rank_verdict`), else ``not-converged``.
    """
    user = prob.user_start()
    reason = None
    closed = None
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
            if reason is None:
                try:
                    closed = prob.closed_form_starts()
                except EOError:
                    return user, p, it, hist, []
                got, best = prob.cost(p), prob.cost(closed[0])
                if got[0] == 0 and got[1] <= best[1] * (1 + mpmath.mpf(10) ** -6) + mpmath.mpf(10) ** (-mp.dps):
                    return user, p, it, hist, []
                reason = "the iteration from the initial pose ended at a worse fit than the closed-form start"
    if closed is None:
        closed = prob.closed_form_starts()
    start = closed[0]
    try:
        p, it, hist, ok = gauss_newton(prob, start)
    except EOError as exc:
        if exc.code != "degenerate-geometry":
            raise
        raise _rank_verdict(prob, start) from None
    if not ok:
        raise EOError("not-converged", f"no convergence in {MAX_ITERATIONS} iterations; last corrections "
                      + ", ".join(mpmath.nstr(h, 3) for h in hist[-5:]))
    behind = sum(1 for ok in prob.in_front(p) if not ok)
    if behind:
        raise EOError("degenerate-geometry", f"{behind} of {len(prob.P)} control points lie behind the camera at the "
                      "solution reached from the closed-form start (the collinearity equations also fit the mirror "
                      "image through S)")
    return start, p, it, hist, [_start_warning(reason)] if reason else []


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
    ev = sorted(abs(e) for e in mp.eigsy(scaled)[0])
    tiny = mpmath.mpf(10) ** (-(mp.dps // 2))
    rank = sum(1 for e in ev if e > ev[-1] * tiny)
    return rank, (ev[-1] / ev[0] if ev[0] > 0 else mpmath.inf)


def _rank_verdict(prob: _Problem, start, where: str = "at the closed-form start") -> EOError:
    rank, cond = design_rank(prob, start)
    if rank < prob.u:
        return EOError("degenerate-geometry", f"the design matrix has rank {rank} < {prob.u} {where}: "
                       "the points do not determine the pose" + (" and the interior orientation" if prob.case.interior else ""))
    return EOError("not-converged", f"the normal matrix became numerically singular during the iteration although the "
                   f"design has full rank {prob.u} {where} (scaled condition number "
                   f"{mpmath.nstr(cond, 3)}): raise --digits")


def _assemble(prob, p, iterations, history, method, full: bool = True) -> dict:
    out = {"convention": prob.case.convention, "method": method, **_pose_result(prob, p),
           "iterations": Info(str(iterations)), "converged": True,
           "history": Info([mpmath.nstr(h, 3) for h in history])}
    if full:
        out.update(_statistics(prob, p))
    else:   # σ0 alone, by the same operations as in _statistics (the golden families compare no more)
        _, _, vtpv = prob.normal(p)
        r = 2 * len(prob.P) - prob.u
        out.update(sigma0=mpmath.sqrt(vtpv / r) if r > 0 else None, redundancy=str(r))
    out["unknowns"] = _unknown_names(prob)
    return out


def separate(prob: _Problem, start: list[mpmath.mpf], gn: list[mpmath.mpf], full: bool = True) -> dict:
    """Lecture Q9: centre from (9.1) over all pairs, then the rotation by SVD (9.3), then the angles."""
    if prob.case.interior:
        raise EOError("usage", "the separate determination solves the exterior orientation only (no f, x0, y0)")
    rays = prob.bearings()
    n = len(prob.P)
    pairs = list(itertools.combinations(range(n), 2))
    cosines = [_dot(rays[a], rays[b]) for a, b in pairs]      # the image angles, once
    S = list(start[:3])
    history = []
    converged = False
    for it in range(1, MAX_ITERATIONS + 1):
        # the sums in plain lists, in pair order, N by symmetry (grad_i·grad_j = grad_j·grad_i exactly)
        N = [[mpmath.mpf(0)] * 3 for _ in range(3)]
        g = [mpmath.mpf(0)] * 3
        for (a, b), cos_img in zip(pairs, cosines):
            F, gx, gy, gz = closed.q9_residual(*S, *prob.P[a], *prob.P[b], cos_img)
            g[0] -= gx * F
            g[1] -= gy * F
            g[2] -= gz * F
            N[0][0] += gx * gx
            N[0][1] += gx * gy
            N[0][2] += gx * gz
            N[1][1] += gy * gy
            N[1][2] += gy * gz
            N[2][2] += gz * gz
        N[1][0], N[2][0], N[2][1] = N[0][1], N[0][2], N[1][2]
        try:
            delta = mpmath.lu_solve(mpmath.matrix(N), mpmath.matrix(g))
        except ZeroDivisionError:
            raise EOError("degenerate-geometry", "the equal-angle equations do not determine the centre") from None
        S = [S[i] + delta[i] for i in range(3)]
        step = max(abs(delta[i]) for i in range(3))
        history.append(step)
        if step <= mpmath.mpf(10) ** (8 - mp.dps) * (1 + max(abs(v) for v in S)):
            converged = True
            break
    if not converged:
        raise EOError("not-converged", "the equal-angle equations (9.1) did not converge; last corrections "
                      + ", ".join(mpmath.nstr(h, 3) for h in history[-5:]))
    # (9.3): rotation as the orthogonal best fit of unit rays, object ← camera
    H = [[mpmath.fsum(w * (P[i] - S[i]) / _norm(_sub(P, S)) * r[k] for w, P, r in zip(prob.w, prob.P, rays))
          for k in range(3)] for i in range(3)]
    R = _svd_rotation(H)
    p = prob.pose_from_rotation(R, S)
    out = _assemble(prob, p, it, history, "separate", full)
    out["pairs"] = str(len(pairs))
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

    def compute():   # the higher-precision run starts from the lower one's pose
        out = solve(case, method, warm[-1] if warm else None)
        pose = out.pop(POSE_KEY, None)
        if pose is not None:
            warm.append(pose.value)
        return out

    result = certify(compute, digits, minimum=1)
    fewest = _fewest_digits(result)
    warnings = []
    cond = result["condition_number"]
    if cond.value > ILL_CONDITIONED or fewest < MIN_CERTIFIED_DIGITS:
        warnings.append({"code": "ill-conditioned", "message":
                         f"scaled condition number {mpmath.nstr(cond.value, 3)}; the fewest certified significant digits "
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
