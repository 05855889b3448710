"""The camera rotation and its angle derivatives for the resection's normal equations and Newton's step.

Conventions
-----------
* M = Rᵀ: camera ← object, R = object ← camera of the convention (derivations.conventions);
  the camera vector of object point P at the centre S is u = M·(P − S) (lecture Q5, inverted:
  derivations.collinearity).
* ``camera_rotation_D_<conv>(t1, t2, t3)``: the rows M, ∂M/∂t1, ∂M/∂t2, ∂M/∂t3, ∂²M/∂t1²,
  ∂²M/∂t1∂t2, ∂²M/∂t1∂t3, ∂²M/∂t2², ∂²M/∂t2∂t3, ∂²M/∂t3², each 3×3 flattened row by row (SymPy
  differentiation; lecture Q8 needs the first, Newton's step the second).
* ``angular_rates_<conv>(t1, t2, t3)``: the vectors a_k (object frame) with Mᵀ·∂M/∂t_k = [a_k]×
  (proved below), so that ∂u/∂t_k = ∂M/∂t_k·d = M·(a_k × d) for d = P − S.  Then the gradient of
  any function of u with camera-frame gradient γ is, with β = Mᵀγ, ∂/∂S = −β and ∂/∂t_k =
  a_k·(d × β): the per-point work of the normal equations needs M only, the a_k enter once per
  iteration.
* The projection ξ̂ = u_ξ/u_δ (x = x0 + depth_sign·f·ξ̂) has the u-Hessian
  −(1/u_δ²)·[(e_ξ − ξ̂e_δ)e_δᵀ + e_δ(e_ξ − ξ̂e_δ)ᵀ] (proved below): Newton's second-order term is
  a rank-two correction per point plus the sums Σλ and Σλ·dᵀ contracted with ∂M/∂t_k and ∂²M/∂t_k∂t_l.
"""

from __future__ import annotations

import functools

import sympy as sp

from .conventions import REGISTRY, object_from_camera, py_name, t1, t2, t3
from .rotations import cross_matrix, trig_zero

ANGLES = (t1, t2, t3)
#: the order of the second derivatives (k, l), k ≤ l
PAIRS = ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))
CAMERAS = tuple(n for n, c in REGISTRY.items() if c.image is not None)


@functools.cache
def camera_rotation(name: str) -> sp.Matrix:
    """M = Rᵀ (camera ← object)."""
    return object_from_camera(REGISTRY[name]).T


@functools.cache
def derivatives(name: str) -> sp.Matrix:
    """10×9: M, its three first and six second angle derivatives, each flattened row by row."""
    M = camera_rotation(name)
    rows = [M] + [M.diff(t) for t in ANGLES] + [M.diff(ANGLES[k]).diff(ANGLES[l]) for k, l in PAIRS]
    return sp.Matrix([[r[i, j] for i in range(3) for j in range(3)] for r in rows])


def _trig_reduce(expr: sp.Expr) -> sp.Expr:
    """A canonical form of a polynomial in sines and cosines: reduced modulo sin² + cos² − 1."""
    expr = sp.expand(sp.expand_trig(sp.expand(expr)))
    subs, back, relations, gens = {}, {}, [], []
    for a in ANGLES:
        S, C = sp.Symbol(f"S_{a}"), sp.Symbol(f"C_{a}")
        subs[sp.sin(a)], subs[sp.cos(a)] = S, C
        back[S], back[C] = sp.sin(a), sp.cos(a)
        relations.append(S**2 + C**2 - 1)
        gens += [S, C]
    _, remainder = sp.reduced(sp.expand(expr.subs(subs)), relations, *gens, order="lex")
    return sp.factor(sp.expand(remainder).subs(back))


@functools.cache
def angular_rates(name: str) -> sp.Matrix:
    """3×3 with rows a_1, a_2, a_3: Mᵀ·∂M/∂t_k = [a_k]× (read off the skew matrix, then reduced)."""
    M = camera_rotation(name)
    rows = []
    for t in ANGLES:
        A = M.T * M.diff(t)
        rows.append([_trig_reduce(A[2, 1]), _trig_reduce(A[0, 2]), _trig_reduce(A[1, 0])])
    return sp.Matrix(rows)


def all_facts() -> dict[str, bool]:
    out = {}
    for name in CAMERAS:
        M, a = camera_rotation(name), angular_rates(name)
        out[f"{name}: Mᵀ·∂M/∂t_k = [a_k]× for k = 1, 2, 3 (exact)"] = all(
            trig_zero(e) for k, t in enumerate(ANGLES) for e in (M.T * M.diff(t) - cross_matrix(a.row(k).T)))
    uxi, ueta, ud, f = sp.symbols("u_xi u_eta u_delta f", real=True)
    xi = uxi / ud
    u = sp.Matrix([uxi, ueta, ud])
    e_xi, e_d = sp.Matrix([1, 0, 0]), sp.Matrix([0, 0, 1])
    w = e_xi - xi * e_d
    claimed = -(w * e_d.T + e_d * w.T) / ud**2
    out["projection: ∇²_u(u_ξ/u_δ) = −(1/u_δ²)·[(e_ξ − ξ̂e_δ)e_δᵀ + e_δ(e_ξ − ξ̂e_δ)ᵀ] (exact)"] = all(
        sp.simplify(e) == 0 for e in (sp.hessian(xi, u) - claimed))
    out["projection: ∇_u(u_ξ/u_δ) = (1/u_δ)·(e_ξ − ξ̂e_δ) (exact)"] = all(
        sp.simplify(e) == 0 for e in (sp.Matrix([xi]).jacobian(u).T - w / ud))
    return out


def functions(backend: str) -> list[str]:
    from .codegen import function_source

    out = []
    for name in CAMERAS:
        n = py_name(name)
        out.append(function_source(
            f"camera_rotation_D_{n}", ANGLES, derivatives(name),
            f"{name}: rows M = Rᵀ (camera ← object), ∂M/∂t1, ∂M/∂t2, ∂M/∂t3, ∂²M/∂t1², ∂²M/∂t1∂t2, ∂²M/∂t1∂t3, "
            "∂²M/∂t2², ∂²M/∂t2∂t3, ∂²M/∂t3², each 3×3 flattened row by row — lecture Q8 (and Newton's step).", backend))
        out.append(function_source(
            f"angular_rates_{n}", ANGLES, angular_rates(name),
            f"{name}: rows a_1, a_2, a_3 (object frame) with Mᵀ·∂M/∂t_k = [a_k]×, so ∂M/∂t_k·d = M·(a_k × d).", backend))
    return out


def markdown() -> str:
    lines = ["# The camera rotation's angle derivatives (normal equations, Newton's step)", "",
             "M = Rᵀ (camera ← object); u = M·(P − S); ∂M/∂t_k·d = M·(a_k × d) with Mᵀ·∂M/∂t_k = [a_k]×.", ""]
    for name in CAMERAS:
        conv = REGISTRY[name]
        sub = dict(zip(ANGLES, sp.symbols(" ".join(conv.angles))))
        a = angular_rates(name)
        lines += [f"## {name}", ""]
        lines += [f"- a_{k + 1} (∂/∂{conv.angles[k]}): `{sp.sstr(list(a.row(k).subs(sub)))}`" for k in range(3)]
        lines.append("")
    lines += ["Proved:", ""] + [f"- {k}: {'yes' if ok else 'NO'}" for k, ok in all_facts().items()]
    return "\n".join(lines) + "\n"
