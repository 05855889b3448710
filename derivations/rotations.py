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


def trig_zero(expr: sp.Expr) -> bool:
    """Decide expr ≡ 0 for a polynomial in sines and cosines of independent angles.

    Exact and complete: after expanding sums of angles, sin t and cos t become variables
    S_t, C_t, and the polynomial is reduced modulo S_t² + C_t² − 1 (these relations form a
    Gröbner basis, their leading terms being coprime); the identity holds iff the remainder is 0.
    """
    expr = sp.expand(sp.expand_trig(sp.expand(expr)))
    angles = sorted({a for f in expr.atoms(sp.sin, sp.cos) for a in f.args}, key=str)
    if any(not a.is_Symbol for a in angles):
        return sp.simplify(expr) == 0
    subs, relations, gens = {}, [], []
    for a in angles:
        S, C = sp.Symbol(f"S_{a}"), sp.Symbol(f"C_{a}")
        subs[sp.sin(a)], subs[sp.cos(a)] = S, C
        relations.append(S**2 + C**2 - 1)
        gens += [S, C]
    poly = sp.expand(expr.subs(subs))
    if not gens:
        return sp.simplify(poly) == 0
    if poly.free_symbols - set(gens) - set(angles):
        others = sorted(poly.free_symbols - set(gens), key=str)
        gens = gens + others
    _, remainder = sp.reduced(poly, relations, *gens, order="lex")
    return sp.expand(remainder) == 0


def is_rotation(R: sp.Matrix) -> bool:
    """RᵀR = I and det R = +1, proved exactly (see :func:`trig_zero`)."""
    residue = list(R.T * R - sp.eye(3)) + [R.det() - 1]
    return all(trig_zero(e) for e in residue)
