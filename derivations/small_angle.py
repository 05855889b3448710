"""Small-angle forms of the camera conventions' matrices, with proved truncation bounds.

Conventions
-----------
* The order-n form of a matrix is the multivariate Taylor polynomial of total degree ≤ n of
  each entry in the three angles (radians), found by series expansion (lecture Q4 prints the
  first- and second-order forms of the lecture's matrix).
* Bound (majorant series): an entry is a sum of terms c·Π sin^p(t)·cos^q(t)·t^r; replacing sin by
  sinh, cos by cosh and c by |c| gives G(s) whose Taylor coefficients dominate, in absolute
  value, the sums of the entry's multivariate coefficients of each degree.  Hence for
  |t1|, |t2|, |t3| ≤ h the truncation error after degree n is at most G(h) − Tₙ[G](h); it is
  evaluated exactly and rounded up to three significant digits.
"""

from __future__ import annotations

import functools

import sympy as sp

from .conventions import REGISTRY, matrix, t1, t2, t3

RANGES_DEG = (1, 3, 10)       # the stated ranges |angles| ≤ h for the published bounds
CAMERAS = tuple(n for n, c in REGISTRY.items() if c.image is not None)


def _angle_symbols(expr: sp.Expr) -> tuple:
    return tuple(sorted({a for f in expr.atoms(sp.sin, sp.cos) for a in f.args if a.is_Symbol} | (expr.free_symbols & {t1, t2, t3}), key=str))


def majorant(expr: sp.Expr, s: sp.Symbol, angles: tuple) -> sp.Expr:
    expr = sp.expand(sp.expand_trig(expr))
    total = sp.Integer(0)
    for term in sp.Add.make_args(expr):
        coeff, rest = term.as_coeff_Mul()
        g = abs(coeff)
        for fac in sp.Mul.make_args(rest):
            base, power = fac.as_base_exp()
            if base.func == sp.sin:
                g *= sp.sinh(s) ** power
            elif base.func == sp.cos:
                g *= sp.cosh(s) ** power
            elif base in angles:
                g *= s**power
            elif fac != 1:
                raise ValueError(f"cannot majorise {fac}")
        total += g
    return total


def taylor(expr: sp.Expr, order: int, angles: tuple | None = None) -> sp.Expr:
    """Multivariate Taylor polynomial of total degree ≤ order in the angles."""
    angles = angles or _angle_symbols(expr)
    s = sp.Symbol("s")
    scaled = expr.subs({a: s * a for a in angles}, simultaneous=True)
    return sp.expand(sp.series(scaled, s, 0, order + 1).removeO().subs(s, 1))


def truncation_bound(expr: sp.Expr, order: int, h: sp.Expr, angles: tuple | None = None) -> sp.Expr:
    """Proved bound on |expr − taylor(expr, order)| for every angle in [−h, h]."""
    angles = angles or _angle_symbols(expr)
    s = sp.Symbol("s", positive=True)
    G = majorant(expr, s, angles)
    T = sp.series(G, s, 0, order + 1).removeO()
    return (G - T).subs(s, h)


def bound_text(v: sp.Expr) -> str:
    """A positive bound rounded up to three significant digits."""
    val = sp.N(v, 40)
    e = sp.floor(sp.log(val, 10))
    q = sp.ceiling(val / sp.Integer(10) ** (e - 2))
    return f"{sp.N(q * sp.Integer(10) ** (e - 2), 3)}"


@functools.lru_cache(maxsize=None)
def forms(name: str) -> dict:
    M = matrix(REGISTRY[name])
    angles = (t1, t2, t3)
    out = {}
    for order in (1, 2):
        approx = M.applyfunc(lambda e: taylor(e, order, angles))
        bounds = {}
        for h_deg in RANGES_DEG:
            h = sp.pi * h_deg / 180
            worst = max((truncation_bound(e, order, h, angles) for e in M), key=lambda b: sp.N(b, 30))
            bounds[h_deg] = bound_text(worst)
        out[order] = (approx, bounds)
    return out


def all_facts() -> dict[str, bool]:
    """Each bound dominates the true truncation error at a corner of its range (60-digit check)."""
    out = {}
    for name in CAMERAS:
        M = matrix(REGISTRY[name])
        for order, (approx, bounds) in forms(name).items():
            h = sp.pi * 3 / 180
            corner = {t1: h, t2: -h, t3: h}
            err = max(abs(sp.N((M[i] - approx[i]).subs(corner), 60)) for i in range(9))
            out[f"{name}: order-{order} error at the 3° corner below its bound"] = err <= sp.Float(bounds[3])
    return out


def data() -> dict:
    return {"SMALL_ANGLE_BOUNDS": {name: {order: dict(b) for order, (_, b) in forms(name).items()} for name in CAMERAS}}


def functions(backend: str) -> list[str]:
    from .codegen import function_source

    out = []
    for name in CAMERAS:
        for order, (approx, bounds) in forms(name).items():
            out.append(function_source(
                f"matrix_{name.replace('-', '_')}_order{order}", [t1, t2, t3], approx,
                f"{name}: order-{order} small-angle form of the matrix (radians); entry error at most "
                + ", ".join(f"{b} for |angles| ≤ {h}°" for h, b in bounds.items()) + " (majorant bound).", backend))
    return out


def markdown() -> str:
    lines = ["# Small-angle forms", "", "Taylor polynomials of the matrices, with proved bounds (majorant series).", ""]
    for name in CAMERAS:
        conv = REGISTRY[name]
        sub = dict(zip((t1, t2, t3), sp.symbols(" ".join(conv.angles))))
        for order, (approx, bounds) in forms(name).items():
            lines += [f"## {name}, order {order}", "", "```", sp.pretty(approx.subs(sub), use_unicode=True, wrap_line=False),
                      "```", "", "largest entry error: " + "; ".join(f"≤ {b} for |angles| ≤ {h}°" for h, b in bounds.items()), ""]
    return "\n".join(lines)
