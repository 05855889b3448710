"""Elementary rotations from first principles (Rodrigues), the building block of every matrix.

Conventions
-----------
* Right-handed coordinate algebra: ``elementary(axis, t)`` is the *active* rotation of column
  vectors by the angle ``t`` about the coordinate axis ``axis`` (0 = X, 1 = Y, 2 = Z), positive
  counter-clockwise when looking from the axis' positive end towards the origin.
* It is derived, not typed: R = I + sin t·K + (1 − cos t)·K², K the cross-product matrix of
  the unit axis.  :func:`is_rotation` proves RᵀR = I and det R = +1 symbolically.
"""

from __future__ import annotations

import sympy as sp


def cross_matrix(u: sp.Matrix) -> sp.Matrix:
    """K with K·v = u × v."""
    return sp.Matrix([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]])


def elementary(axis: int, t: sp.Expr) -> sp.Matrix:
    """Active rotation by ``t`` about coordinate axis ``axis`` (Rodrigues' formula)."""
    u = sp.Matrix([1 if i == axis else 0 for i in range(3)])
    K = cross_matrix(u)
    return sp.simplify(sp.eye(3) + sp.sin(t) * K + (1 - sp.cos(t)) * K * K)


def is_rotation(R: sp.Matrix) -> bool:
    """RᵀR = I and det R = +1, proved by simplification to exact zero."""
    orth = sp.simplify(R.T * R - sp.eye(3)) == sp.zeros(3, 3)
    det = sp.simplify(R.det() - 1) == 0
    return bool(orth and det)
