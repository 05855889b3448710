"""Compiled inner loops of the batch resection (optional: numba, the ``fast`` extra).

The generated numpy twins of the collinearity equations and their Jacobian
(candidates/_generated/collinearity.py) are compiled as they are by numba, and called point by
point inside two loops over problems: the normal equations (N, g, cost) of a pose, and the cost
of many candidate poses.  Nothing is typed by hand: the model is the derived code.  Without numba
(or with ``EO_NO_NUMBA=1``) :func:`kernels` returns None and batch.py computes the same sums with
numpy arrays.  Compiled code is cached beside the module (numba's ``cache=True``): the first run compiles
(tens of seconds), later runs load the cache.  One kernel serves the three camera conventions
(``conv`` selects the derived functions), so that module-level functions, which numba caches, suffice.
"""

from __future__ import annotations

import os

from .._generated import collinearity as COL

#: the camera conventions, in the order of the kernels' ``conv`` argument
CONVENTIONS = ("lecture-first-system", "wolf-opk", "photo-theodolite")




try:
    if os.environ.get("EO_NO_NUMBA"):
        raise ImportError("EO_NO_NUMBA")
    import numba
    import numpy as np
except ImportError:
    numba = None

if numba is not None:
    njit = numba.njit(cache=True)
    j0, j1, j2 = (njit(getattr(COL, f"image_D_params_{c.replace('-', '_')}")) for c in CONVENTIONS)
    f0, f1, f2 = (njit(getattr(COL, f"image_from_object_{c.replace('-', '_')}")) for c in CONVENTIONS)

    @njit
    def jac(conv, a):  # pragma: no cover - compiled
        if conv == 0:
            return j0(a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7], a[8], a[9], a[10], a[11])
        if conv == 1:
            return j1(a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7], a[8], a[9], a[10], a[11])
        return j2(a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7], a[8], a[9], a[10], a[11])

    @njit
    def fwd(conv, a):  # pragma: no cover - compiled
        if conv == 0:
            return f0(a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7], a[8], a[9], a[10], a[11])
        if conv == 1:
            return f1(a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7], a[8], a[9], a[10], a[11])
        return f2(a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7], a[8], a[9], a[10], a[11])

    @njit
    def normal(conv, p, f, x0, y0, X, Y, Z, ox, oy, w, N, g, cost):  # pragma: no cover - compiled
        """Per problem b: N = AᵀPA, g = AᵀPv, cost = vᵀPv at pose p[b] (x = x0 + f·∂x/∂f, see batch.py)."""
        B, n = X.shape
        jx = np.empty(6)
        jy = np.empty(6)
        a = np.empty(12)
        for b in range(B):
            for i in range(6):
                g[b, i] = 0.0
                a[i] = p[b, i]
                for j in range(6):
                    N[b, i, j] = 0.0
            a[6], a[7], a[8] = f[b], x0[b], y0[b]
            c = 0.0
            for k in range(n):
                wk = w[b, k]
                if wk == 0.0:
                    continue
                a[9], a[10], a[11] = X[b, k], Y[b, k], Z[b, k]
                J = jac(conv, a)
                a0, a1, a2, a3, a4, a5, a6, _, _, _, _, _ = J[0]
                b0, b1, b2, b3, b4, b5, b6, _, _, _, _, _ = J[1]
                jx[0], jx[1], jx[2], jx[3], jx[4], jx[5] = a0, a1, a2, a3, a4, a5
                jy[0], jy[1], jy[2], jy[3], jy[4], jy[5] = b0, b1, b2, b3, b4, b5
                vx = ox[b, k] - (x0[b] + f[b] * a6)
                vy = oy[b, k] - (y0[b] + f[b] * b6)
                c += wk * (vx * vx + vy * vy)
                for i in range(6):
                    g[b, i] += wk * (jx[i] * vx + jy[i] * vy)
                    for j in range(i, 6):
                        N[b, i, j] += wk * (jx[i] * jx[j] + jy[i] * jy[j])
            for i in range(6):
                for j in range(i):
                    N[b, i, j] = N[b, j, i]
            cost[b] = c

    @njit
    def cost(conv, p, f, x0, y0, X, Y, Z, ox, oy, w, out):  # pragma: no cover - compiled
        """out[b, q] = vᵀPv of candidate pose p[b, q]."""
        B, K = p.shape[:2]
        n = X.shape[1]
        a = np.empty(12)
        for b in range(B):
            a[6], a[7], a[8] = f[b], x0[b], y0[b]
            for q in range(K):
                for i in range(6):
                    a[i] = p[b, q, i]
                c = 0.0
                for k in range(n):
                    if w[b, k] == 0.0:
                        continue
                    a[9], a[10], a[11] = X[b, k], Y[b, k], Z[b, k]
                    x, y = fwd(conv, a)
                    vx, vy = ox[b, k] - x, oy[b, k] - y
                    c += w[b, k] * (vx * vx + vy * vy)
                out[b, q] = c



def kernels(convention: str):
    """(normal, cost) for a camera convention, each called as fn(arrays…) — or None without numba."""
    if numba is None or convention not in CONVENTIONS:
        return None
    conv = CONVENTIONS.index(convention)
    return (lambda *args: normal(conv, *args)), (lambda *args: cost(conv, *args))
