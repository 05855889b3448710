"""Batch float64 space resection: many problems at once, vectorised over problems.

A library call (:func:`resect_batch` on arrays, :func:`resect_inputs` on golden-style input
dicts) and the numpy candidate's fast path for the ``resection`` family.  Imports nothing from
reference/; the collinearity, its Jacobian, the rotation matrices and Grunert's quartic are the
numpy twins of the generated code (candidates/_generated), evaluated on arrays of shape
(problems, points).

Method, per problem (all problems of one convention in one array, padded to the largest point
count with zero weights):

1. Geometry: refuse fewer than three points (``too-few-points``), coincident or collinear
   points (``degenerate-geometry``).
2. Closed-form start: Grunert's P3P on the :data:`START_TRIPLES` largest triangles among the
   first seven points (the roots of all quartics at once, as eigenvalues of their companion
   matrices), each pose by triad alignment; every pose scored by (points behind the camera,
   reprojection cost).
3. Refinement: Levenberg–Marquardt (a Gauss–Newton step, damped only when it fails to lower
   the cost) from the :data:`REFINED_STARTS` best distinct starts, on the active problems only,
   until the step is at the float64 floor.
4. Decision: the lowest-cost converged minimum is the answer.  A problem is refused, never
   guessed, when no start converges (``not-converged``), when the answer has a point behind the
   camera or a normal matrix too ill-conditioned for float64 to fix the pose (scaled condition
   number above :data:`MAX_CONDITION`; ``degenerate-geometry``), or when a second, distinct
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
REFINED_STARTS = 2         # distinct starts refined per problem (to detect a second minimum)
MAX_ITERATIONS = 40
MAX_CONDITION = 1e12       # scaled condition number of N beyond which float64 cannot fix the pose
STEP_FLOOR = 4e-15         # converged when every correction is below this × (1 + |parameter|)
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


def _unit(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _triad(A):
    """Orthonormal frames (columns e1, e2, e3) of triangles A[..., 3 vertices, 3]."""
    e1 = _unit(A[..., 1, :] - A[..., 0, :])
    e3 = _unit(np.cross(A[..., 1, :] - A[..., 0, :], A[..., 2, :] - A[..., 0, :]))
    return np.stack([e1, np.cross(e3, e1), e3], axis=-1)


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

    def __init__(self, name, f, x0, y0, obs, P, mask):
        self.name, self.reg = name, REG[name]
        n_ = name.replace("-", "_")
        self.fwd = getattr(COL, f"image_from_object_{n_}")
        self.jac = getattr(COL, f"image_D_params_{n_}")
        self.mat = getattr(ROT, self.reg["matrix_function"])
        self.f, self.x0, self.y0 = f, x0, y0          # (B,)
        self.obs, self.P, self.w = obs, P, mask.astype(float)   # (B,n,2), (B,n,3), (B,n)
        self.n = mask.sum(axis=1)

    # --- model, on any leading shape: p (..., 6), points (..., n, 3) ---------------------------
    def _args(self, p, idx):
        e = (slice(None),) * (p.ndim - 1) + (None,)
        f, x0, y0 = self.f[idx], self.x0[idx], self.y0[idx]
        while f.ndim < p.ndim:
            f, x0, y0 = f[..., None], x0[..., None], y0[..., None]
        return [p[..., k][e] for k in range(6)] + [f, x0, y0]

    def residuals(self, p, idx):
        """(…, n, 2) observed − computed at p (…, 6) for problems idx (leading axis of p)."""
        P = self.P[idx]
        if p.ndim == 3:
            P = P[:, None]
        args = self._args(p, idx)
        x, y = self.fwd(*args, P[..., 0], P[..., 1], P[..., 2])
        obs = self.obs[idx] if p.ndim == 2 else self.obs[idx][:, None]
        return obs - np.stack([x, y], axis=-1)

    def cost(self, p, idx):
        v = self.residuals(p, idx)
        w = self.w[idx] if p.ndim == 2 else self.w[idx][:, None]
        return np.sum(w * np.sum(v * v, axis=-1), axis=-1)

    def object_from_camera(self, p):
        """R (…, 3, 3), object ← camera, of poses p (…, 6)."""
        M = np.array(self.mat(p[..., 3], p[..., 4], p[..., 5]), dtype=float)   # (3, 3, …)
        M = np.moveaxis(M, (0, 1), (-2, -1))
        return np.swapaxes(M, -1, -2) if self.reg["transpose"] else M

    def behind(self, p, idx):
        R = self.object_from_camera(p)
        c = self.reg["camera"]
        P = self.P[idx] if p.ndim == 2 else self.P[idx][:, None]
        w = self.w[idx] if p.ndim == 2 else self.w[idx][:, None]
        d = P - p[..., None, :3]
        depth = np.einsum("...nk,...k->...n", d, R[..., :, c["depth"]])
        return np.sum((c["depth_sign"] * depth <= 0) & (w > 0), axis=-1)

    def normal(self, p, idx):
        """N (B,6,6), g (B,6), cost (B,) at p (B,6), and the cost's float64 noise (B,): what rounding the
        computed image coordinates (≈ 2 ulp of their magnitude plus f) can change in it."""
        P = self.P[idx]
        args = self._args(p, idx)
        J = self.jac(*args, P[..., 0], P[..., 1], P[..., 2])
        shape = P.shape[:2]
        A = np.stack([np.stack([np.broadcast_to(J[r][k], shape) for k in range(6)], axis=-1) for r in range(2)],
                     axis=-2)                                                        # (B,n,2,6)
        v = self.residuals(p, idx)                                                   # (B,n,2)
        w = self.w[idx][..., None, None]
        Aw = A * w
        N = np.einsum("bnri,bnrj->bij", Aw, A)
        g = np.einsum("bnri,bnr->bi", Aw, v)
        e = 4e-16 * (np.abs(self.obs[idx]) + self.f[idx][:, None, None])
        noise = np.sum(w[..., 0] * e * e, axis=(1, 2))
        return N, g, np.sum(w[..., 0] * v * v, axis=(1, 2)), noise

    # --- the closed-form start, for all problems at once ---------------------------------------
    def rays(self):
        c = self.reg["camera"]
        r = np.zeros(self.P.shape)
        r[..., c["xi"]] = self.obs[..., 0] - self.x0[:, None]
        r[..., c["eta"]] = self.obs[..., 1] - self.y0[:, None]
        r[..., c["depth"]] = c["depth_sign"] * self.f[:, None]
        return _unit(r)

    def starts(self):
        """Candidate poses (B, K, 6), their validity (B, K)."""
        B, n = self.w.shape
        pool = min(n, START_POOL)
        triples = np.array(list(combinations(range(pool), 3)))                      # (T,3)
        Pt = self.P[:, triples]                                                       # (B,T,3,3)
        area = np.linalg.norm(np.cross(Pt[:, :, 1] - Pt[:, :, 0], Pt[:, :, 2] - Pt[:, :, 0]), axis=-1)
        present = (self.w[:, triples] > 0).all(axis=-1)
        area = np.where(present, area, -1.0)
        order = np.argsort(-area, axis=1, kind="stable")[:, :START_TRIPLES]          # (B,T')
        tsel = triples[order]                                                         # (B,T',3)
        okt = np.take_along_axis(area, order, axis=1) > 0
        bi = np.arange(B)[:, None, None]
        Pq = self.P[bi, tsel]                                                         # (B,T',3,3)
        j = self.rays()[bi, tsel]
        a2 = np.sum((Pq[..., 1, :] - Pq[..., 2, :]) ** 2, axis=-1)
        b2 = np.sum((Pq[..., 0, :] - Pq[..., 2, :]) ** 2, axis=-1)
        c2 = np.sum((Pq[..., 0, :] - Pq[..., 1, :]) ** 2, axis=-1)
        ca = np.sum(j[..., 1, :] * j[..., 2, :], axis=-1)
        cb = np.sum(j[..., 0, :] * j[..., 2, :], axis=-1)
        cg = np.sum(j[..., 0, :] * j[..., 1, :], axis=-1)
        with np.errstate(all="ignore"):
            co = np.stack(RES.p3p_quartic(a2, b2, c2, ca, cb, cg), axis=-1)           # (B,T',5), v⁴ … v⁰
            lead = co[..., 0]
            good = okt & (np.abs(lead) > 1e-13 * np.abs(co).max(axis=-1))
            monic = co[..., 1:] / np.where(good, lead, 1.0)[..., None]
            comp = np.zeros(monic.shape[:-1] + (4, 4))
            comp[..., 0, :] = -monic
            comp[..., 1, 0] = comp[..., 2, 1] = comp[..., 3, 2] = 1.0
            comp[~np.isfinite(comp)] = 0.0
            roots = np.linalg.eigvals(comp)                                           # (B,T',4)
            v = roots.real
            ok = good[..., None] & (np.abs(roots.imag) <= 1e-6 * (1 + np.abs(roots))) & (v > 0)
            A = (a2, b2, c2, ca, cb, cg)
            u = RES.p3p_u(*(x[..., None] for x in A), v)[0]
            den = 1 + u * u - 2 * u * cg[..., None]
            ok &= (u > 0) & (den > 0) & (np.abs(ca[..., None] * v - cg[..., None]) > 1e-12)
            s1 = np.sqrt(c2[..., None] / np.where(ok, den, 1.0))
            s = np.stack([s1, u * s1, v * s1], axis=-1)                               # (B,T',4,3)
            Q = s[..., :, None] * j[:, :, None]                                       # (B,T',4,3 pts,3)
            R = _triad(np.broadcast_to(Pq[:, :, None], Q.shape)) @ np.swapaxes(_triad(Q), -1, -2)
            S = Pq[:, :, None, 0, :] - np.einsum("...ij,...j->...i", R, Q[..., 0, :])
            published = np.swapaxes(R, -1, -2) if self.reg["transpose"] else R
            ang = angles_of_batch(self.name, published)
            p = np.concatenate([S, ang], axis=-1).reshape(B, -1, 6)
            ok = ok.reshape(B, -1) & np.isfinite(p).all(axis=-1)
        return np.where(ok[..., None], p, 0.0), ok

    # --- refinement --------------------------------------------------------------------------
    def refine(self, p, idx):
        """Levenberg–Marquardt from p (M,6) for problems idx (M,): (p, cost, iterations, converged).

        A step is kept when the cost does not rise beyond float64's resolution of it (so Gauss–Newton
        runs undamped to the end); converged when every correction is below :data:`STEP_FLOOR` × (1 +
        |parameter|), or when δᵀNδ is below the rounding floor of the residuals (:meth:`normal`)."""
        M = len(idx)
        lam = np.zeros(M)
        with np.errstate(all="ignore"):
            cost = self.cost(p, idx)
        its = np.zeros(M, dtype=int)
        done = np.zeros(M, dtype=bool)
        active = np.flatnonzero(np.isfinite(cost))
        for _ in range(MAX_ITERATIONS):
            if not len(active):
                break
            a = active
            with np.errstate(all="ignore"):
                N, g, c0, noise = self.normal(p[a], idx[a])
                D = np.einsum("bii->bi", N)
                Nd = N + (lam[a][:, None] * D)[:, :, None] * np.eye(6)
                ok = np.isfinite(Nd).all(axis=(1, 2)) & np.isfinite(g).all(axis=1)
                delta = np.zeros_like(g)
                if ok.any():
                    try:
                        delta[ok] = np.linalg.solve(Nd[ok], g[ok][..., None])[..., 0]
                    except np.linalg.LinAlgError:
                        for k in np.flatnonzero(ok):
                            try:
                                delta[k] = np.linalg.solve(Nd[k], g[k])
                            except np.linalg.LinAlgError:
                                ok[k] = False
                trial = p[a] + delta
                c1 = self.cost(trial, idx[a])
            its[a] += 1
            step = (np.abs(delta) / (1 + np.abs(trial))).max(axis=1)
            gn = lam[a] == 0
            # an undamped step near the solution is kept even when the cost does not fall: Gauss–Newton
            # contracts there without lowering the cost at every step (large residuals)
            better = ok & np.isfinite(c1) & ((c1 <= c0) | (gn & (step <= 1e-7)))
            ab = a[better]
            p[ab] = trial[better]
            cost[ab] = c1[better]
            lam[ab] = np.where(lam[ab] > 1e-7, lam[ab] / 10, 0.0)
            aw = a[~better]
            lam[aw] = np.where(lam[aw] == 0, 1e-4, lam[aw] * 10)
            lam[a[ok & (step <= 1e-7)]] = 0.0     # near the solution: undamped
            # converged only on an undamped step (N⁻¹g itself small: a stationary point)
            # or when the step's size in the metric of N (gᵀδ = δᵀNδ) is at the rounding floor of the residuals
            pred = np.einsum("bi,bi->b", g, delta)
            fin = better & gn & ((step <= STEP_FLOOR) | (pred <= noise))
            done[a[fin]] = True
            dead = ~ok | (lam[a] > 1e12)
            active = a[~fin & ~dead]
        return p, cost, its, done

    def condition(self, p, idx):
        N, _, _, _ = self.normal(p, idx)
        d = 1 / np.sqrt(np.einsum("bii->bi", N))
        S = N * d[:, :, None] * d[:, None, :]
        ev = np.linalg.eigvalsh(S)
        with np.errstate(all="ignore"):
            return ev[:, -1] / ev[:, 0]


def _distinct(g: _Group, p, q, scale):
    """Poses differ beyond float64 noise: centres relative to the scene, rotations entry by entry
    (two angle triples of one rotation are the same pose)."""
    dpos = np.abs(p[..., :3] - q[..., :3]).max(axis=-1) > 1e-6 * scale
    with np.errstate(all="ignore"):
        drot = np.abs(g.object_from_camera(p) - g.object_from_camera(q)).max(axis=(-2, -1)) > 1e-6
    return dpos | drot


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
    refusal = [None] * B
    params = np.full((B, 6), np.nan)
    sigma0 = np.full(B, np.nan)
    iterations = np.zeros(B, dtype=int)
    count = mask.sum(axis=1)
    # geometry
    w = mask.astype(float)
    c = np.sum(P * w[..., None], axis=1) / np.maximum(count, 1)[:, None]
    d = (P - c[:, None]) * w[..., None]
    sv = np.sqrt(np.maximum(np.linalg.eigvalsh(np.einsum("bni,bnj->bij", d, d)), 0))[:, ::-1]
    scale = 1 + np.abs(P * w[..., None]).max(axis=(1, 2))
    bad_geom = (sv[:, 0] <= 1e-12 * scale) | (sv[:, 1] <= 1e-12 * sv[:, 0])
    live = np.ones(B, bool)
    for b in np.flatnonzero(count < 3):
        refusal[b], live[b] = "too-few-points", False
    for b in np.flatnonzero(bad_geom & live):
        refusal[b], live[b] = "degenerate-geometry", False
    if not live.any():
        return BatchResult(params, sigma0, iterations, refusal)
    L = np.flatnonzero(live)
    g = _Group(convention, f[L], x0[L], y0[L], obs[L], P[L], mask[L])
    cand, ok = g.starts()                                                            # (b,K,6)
    ib = np.arange(len(L))
    with np.errstate(all="ignore"):
        cst = g.cost(cand, ib)
        beh = g.behind(cand, ib)
    cst = np.where(ok & np.isfinite(cst), cst, np.inf)
    key = np.where(np.isfinite(cst), beh + cst / (1 + np.where(np.isfinite(cst), cst, 0).max(axis=1, keepdims=True)), np.inf)
    order = np.argsort(key, axis=1, kind="stable")
    # the best start, and the best start distinct from it
    first = order[:, 0]
    p1 = cand[ib, first]
    dist = _distinct(g, cand, p1[:, None], scale[L][:, None]) & np.isfinite(key)
    key2 = np.where(dist, key, np.inf)
    second = np.argmin(key2, axis=1)
    has2 = np.isfinite(key2[ib, second])
    nostart = ~np.isfinite(key[ib, first]) | (beh[ib, first] == g.n)
    runs = [(p1, ib, np.ones(len(L), bool))]
    if REFINED_STARTS > 1:
        runs.append((cand[ib, second], ib, has2))
    sols = []
    for p0, idx, use in runs:
        sel = np.flatnonzero(use & ~nostart)
        p, cost, its, conv = g.refine(p0[sel].copy(), idx[sel])
        sols.append((sel, p, cost, its, conv))
    # decide
    best_p = np.full((len(L), 6), np.nan)
    best_c = np.full(len(L), np.inf)
    best_it = np.zeros(len(L), dtype=int)
    sel, p, cost, its, conv = sols[0]
    best_p[sel[conv]] = p[conv]
    best_c[sel[conv]] = cost[conv]
    best_it[sel] = its
    other_p = np.full((len(L), 6), np.nan)
    other_c = np.full(len(L), np.inf)
    if len(sols) > 1:
        sel, p, cost, its, conv = sols[1]
        best_it[sel] += its
        s, pp, cc = sel[conv], p[conv], cost[conv]
        swap = (cc < best_c[s]) & _distinct(g, pp, best_p[s], scale[L][s])   # the same minimum: keep the first
        other_p[s] = np.where(swap[:, None], best_p[s], pp)
        other_c[s] = np.where(swap, best_c[s], cc)
        best_p[s] = np.where(swap[:, None], pp, best_p[s])
        best_c[s] = np.where(swap, cc, best_c[s])
    have = np.isfinite(best_c)
    # angles in the principal range of the convention (re-read from the matrix)
    R = g.object_from_camera(np.where(have[:, None], best_p, 0.0))
    published = np.swapaxes(R, -1, -2) if g.reg["transpose"] else R
    best_p[:, 3:] = np.where(have[:, None], angles_of_batch(convention, published), np.nan)
    hv = np.flatnonzero(have)
    behind = np.zeros(len(L), dtype=int)
    cond = np.full(len(L), np.inf)
    if len(hv):
        behind[hv] = g.behind(best_p[hv], hv)
        cond[hv] = g.condition(best_p[hv], hv)
    # a second minimum: distinct, converged, and its cost not distinguishable from the best
    floor = 1e-24 * (1 + np.einsum("bn,bn->b", g.w, np.sum(g.obs ** 2, axis=-1)))
    twin = (np.isfinite(other_c) & _distinct(g, other_p, best_p, scale[L])
            & (other_c - best_c <= AMBIGUOUS_COST * best_c + floor))
    tw = np.flatnonzero(twin)
    if len(tw):   # a mirror pose (the points behind the camera) fits as well and is no rival
        twin[tw] = g.behind(other_p[tw], tw) == 0
    r = np.maximum(2 * g.n - 6, 0)
    for k, b in enumerate(L):
        iterations[b] = best_it[k]
        if nostart[k]:
            refusal[b] = "degenerate-geometry"
        elif not have[k]:
            refusal[b] = "not-converged"
        elif behind[k]:
            refusal[b] = "behind"
        elif not (cond[k] <= MAX_CONDITION):
            refusal[b] = "ill-conditioned"
        elif twin[k]:
            refusal[b] = "ambiguous"
        else:
            params[b] = best_p[k]
            sigma0[b] = np.sqrt(best_c[k] / r[k]) if r[k] > 0 else 0.0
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
