"""``eo-reference audit --matrix-expr "<3×3 in SymPy syntax>" --angles a,w,k``: a printed matrix
held against every product of elementary rotations, the registry and the profiles.

Conventions
-----------
* sympy is needed by this command only (the ``audit`` extra); without it the command refuses
  with ``missing-extra``.
* The text is parsed by SymPy with only the named angles, sin, cos, tan, sqrt, pi and Matrix
  in scope; it must be a 3×3 matrix whose free symbols are among the named angles.
* Verdicts: determinant and orthogonality are decided exactly (the polynomial identity test of
  derivations/rotations.trig_zero).  The search runs over products R_i(±a)·R_j(±b)·R_k(±c) of
  active elementary rotations (every axis sequence, every assignment of the named angles, every
  sign; with fewer names, shorter products), each also transposed; a candidate is screened at
  two random points (40 digits) and then proved identical exactly.  The registry conventions
  (profiles included) whose matrix equals a hit, with the angle substitution, are named.
* When nothing matches, the smallest corrections are tried, one at a time: the sign of one
  entry (a lost minus), the sign of a row or a column, a transposed pair of entries (M_ij ↔
  M_ji); each correction that turns the matrix into a product is reported.
"""

from __future__ import annotations

import itertools
import random
from typing import Sequence

import mpmath

from . import rotation
from .errors import EOError

AXES = "xyz"


def _sympy():
    try:
        import sympy
    except ImportError:   # the runtime dependency of this command only
        raise EOError("missing-extra", "audit --matrix-expr needs sympy: pip install 'eo-reference[audit]'") from None
    return sympy


def parse(text: str, names: Sequence[str]):
    sp = _sympy()
    from sympy.parsing.sympy_parser import parse_expr, standard_transformations

    if not 1 <= len(names) <= 3 or len(set(names)) != len(names) or not all(n.isidentifier() for n in names):
        raise EOError("usage", "--angles names one to three distinct angle symbols, e.g. a,w,k")
    syms = [sp.Symbol(n, real=True) for n in names]
    scope = {"sin": sp.sin, "cos": sp.cos, "tan": sp.tan, "sqrt": sp.sqrt, "pi": sp.pi, "Matrix": sp.Matrix,
             "Integer": sp.Integer, "Float": sp.Float, "Rational": sp.Rational, "Symbol": sp.Symbol,
             "Function": sp.Function}
    scope.update(dict(zip(names, syms)))
    try:
        value = parse_expr(text, local_dict=scope, global_dict={"__builtins__": {}}, transformations=standard_transformations)
    except Exception as exc:   # any parse failure of the user's text is bad input
        raise EOError("bad-case", f"--matrix-expr does not parse as SymPy: {type(exc).__name__}: {exc}") from None
    try:
        M = sp.Matrix(value)
    except Exception:
        raise EOError("bad-case", "--matrix-expr is not a matrix") from None
    if M.shape != (3, 3):
        raise EOError("bad-case", f"--matrix-expr must be 3×3, got {M.shape[0]}×{M.shape[1]}")
    extra = M.free_symbols - set(syms)
    if extra:
        raise EOError("bad-case", f"--matrix-expr uses symbols not named by --angles: {', '.join(sorted(map(str, extra)))}")
    return M, syms


def _elementary(sp, axis: int, t):
    c, s = sp.cos(t), sp.sin(t)
    return [sp.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]]), sp.Matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
            sp.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])][axis]


def _products(n: int):
    """(axes, permutation, signs) of every product of n elementary rotations over n angles."""
    for axes in itertools.product(range(3), repeat=n):
        if any(a == b for a, b in zip(axes, axes[1:])):
            continue
        for perm in itertools.permutations(range(n)):
            for signs in itertools.product((1, -1), repeat=n):
                yield axes, perm, signs


def _numeric(M, syms, point):
    with mpmath.workdps(40):
        return [[mpmath.mpf(M[i, j].subs(dict(zip(syms, point))).evalf(45)) for j in range(3)] for i in range(3)]


def _product_numeric(axes, perm, signs, point):
    R = [[mpmath.mpf(int(i == j)) for j in range(3)] for i in range(3)]
    for axis, k, s in zip(axes, perm, signs):
        t = s * point[k]
        c, si = mpmath.cos(t), mpmath.sin(t)
        E = [[[1, 0, 0], [0, c, -si], [0, si, c]], [[c, 0, si], [0, 1, 0], [-si, 0, c]], [[c, -si, 0], [si, c, 0], [0, 0, 1]]][axis]
        R = [[mpmath.fsum(R[i][m] * E[m][j] for m in range(3)) for j in range(3)] for i in range(3)]
    return R


def _close(A, B, transposed=False) -> bool:
    return all(abs(A[i][j] - (B[j][i] if transposed else B[i][j])) < mpmath.mpf(10) ** -30 for i in range(3) for j in range(3))


def _label(axes, perm, signs, names, transposed) -> str:
    body = "·".join(f"R_{AXES[a].upper()}({'−' if s < 0 else ''}{names[k]})" for a, k, s in zip(axes, perm, signs))
    return f"({body})ᵀ" if transposed else body


def search(M, syms, names, proof: bool = True) -> list[dict]:
    """Every product of elementary rotations (or its transpose) equal to M, proved exactly."""
    sp = _sympy()
    from .derivations.rotations import trig_zero

    rng = random.Random(20240611)
    points = [[mpmath.mpf(rng.randint(-13000, 13000)) / 10000 for _ in syms] for _ in range(2)]   # in (−1.3, 1.3), exact
    values = [_numeric(M, syms, p) for p in points]
    hits = []
    with mpmath.workdps(40):
        for axes, perm, signs in _products(len(syms)):
            for transposed in (False, True):
                if all(_close(v, _product_numeric(axes, perm, signs, p), transposed) for v, p in zip(values, points)):
                    P = sp.eye(3)
                    for axis, k, s in zip(axes, perm, signs):
                        P = P * _elementary(sp, axis, s * syms[k])
                    if transposed:
                        P = P.T
                    proved = all(trig_zero(sp.expand(e)) for e in (M - P)) if proof else None
                    if proved is not False:
                        hits.append({"product": _label(axes, perm, signs, names, transposed), "axes": axes, "perm": perm,
                                     "signs": signs, "transposed": transposed, "proved": bool(proved),
                                     "registry": _registry_names(axes, perm, signs, transposed, names, points, values)})
    return hits


def _registry_names(axes, perm, signs, transposed, names, points, values) -> list[str]:
    """Registry conventions (profiles included) equal to the matrix, with the angle substitution."""
    if len(names) != 3:
        return []
    out = []
    for conv in rotation.ALL:
        for p3 in itertools.permutations(range(3)):
            for s3 in itertools.product((1, -1), repeat=3):
                ok = True
                for v, pt in zip(values, points):
                    R = rotation.matrix_from_angles(conv, [s * pt[k] for k, s in zip(p3, s3)])
                    if not _close(v, R):
                        ok = False
                        break
                if ok:
                    ang = ", ".join(f"{'−' if s < 0 else ''}{names[k]}" for k, s in zip(p3, s3))
                    out.append(f"{conv}({ang})")
    return out


def corrections(M, syms, names) -> list[dict]:
    """Single corrections that turn M into a product of elementary rotations."""
    variants = []
    for i in range(3):
        for j in range(3):
            if M[i, j] != 0:
                Q = M.copy()
                Q[i, j] = -Q[i, j]
                variants.append((f"a lost minus: negate entry ({i + 1},{j + 1})", Q))
    for k in range(3):
        Q = M.copy()
        Q[k, :] = -Q[k, :]
        variants.append((f"negate row {k + 1}", Q))
        Q = M.copy()
        Q[:, k] = -Q[:, k]
        variants.append((f"negate column {k + 1}", Q))
    for i, j in ((0, 1), (0, 2), (1, 2)):
        Q = M.copy()
        Q[i, j], Q[j, i] = M[j, i], M[i, j]
        variants.append((f"a transposed pair: swap entries ({i + 1},{j + 1}) and ({j + 1},{i + 1})", Q))
    out = []
    for what, Q in variants:
        hits = search(Q, syms, names)
        if hits:
            out.append({"correction": what, "then": [h["product"] for h in hits], "registry": hits[0]["registry"]})
    return out


def audit_matrix_expr(text: str, angle_names: str) -> dict:
    sp = _sympy()
    from .derivations.rotations import trig_zero

    names = [n.strip() for n in angle_names.split(",") if n.strip()]
    M, syms = parse(text, names)
    det = sp.simplify(M.det())
    det_one = trig_zero(sp.expand(M.det() - 1))
    det_minus = trig_zero(sp.expand(M.det() + 1))
    orthogonal = all(trig_zero(sp.expand(e)) for e in (M.T * M - sp.eye(3)))
    hits = search(M, syms, names) if (orthogonal and det_one) else []
    fixes = [] if hits else corrections(M, syms, names)
    if hits:
        verdict = "a rotation: " + "; ".join(h["product"] for h in hits)
    elif orthogonal and det_minus:
        verdict = "improper rotation (det −1)"
    elif orthogonal:
        verdict = "orthogonal, not a product of elementary rotations of the named angles"
    else:
        verdict = "not a rotation (MᵀM ≠ I)"
    return {"matrix": str(M.tolist()), "angles": names, "determinant": str(det), "det_is_1": det_one,
            "orthogonal": orthogonal, "verdict": verdict,
            "products": [{k: h[k] for k in ("product", "transposed", "proved", "registry")} for h in hits],
            "corrections": fixes}


def render_text(r: dict) -> str:
    lines = [f"det = {r['determinant']}; MᵀM = I: {'yes' if r['orthogonal'] else 'no'}", f"verdict: {r['verdict']}"]
    for h in r["products"]:
        lines.append(f"  equals {h['product']} (proved exactly)" + (f"; registry: {', '.join(h['registry'])}" if h["registry"] else ""))
    for c in r["corrections"]:
        lines.append(f"  correction: {c['correction']} → {'; '.join(c['then'])}" + (f"; registry: {', '.join(c['registry'])}" if c["registry"] else ""))
    if not r["products"] and not r["corrections"]:
        lines.append("  no single correction (entry sign, row/column sign, transposed pair) makes it a product of elementary rotations")
    return "\n".join(lines)
