"""``eo-reference audit --matrix-expr "<3×3 in SymPy syntax>" --angles a,w,k``: a printed matrix
held against every product of elementary rotations, the registry and the profiles.

Conventions
-----------
* sympy is needed by this command only (the ``audit`` extra); without it the command refuses
  with ``missing-extra``.
* The text is data, not code: a 3×3 matrix written as a list of rows (``[[…], […], […]]``,
  optionally inside ``Matrix(…)``) of expressions in numbers, the named angles, sin, cos, tan,
  sqrt, pi, + - * / ** and parentheses.  It is tokenised and read by a parser of that grammar
  alone, which builds the SymPy objects itself; nothing is evaluated as Python, and anything
  else (attributes, strings, subscripts, keywords, other names) is refused with ``bad-case``.
  Bounded: at most 4,000 characters, exponents integer literals of magnitude ≤ 8 (nested ones
  multiplied), entries of degree ≤ 6 with ≤ 32 terms in the sines and cosines once expanded
  (``too-large`` beyond).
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
import operator
import random
import re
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


#: the longest --matrix-expr read (a 3×3 of products of three angles' sines and cosines is
#: about 350 characters); checked before anything is tokenised
MAX_EXPR_CHARS = 4000
#: the longest number literal (digits, point and exponent)
MAX_LITERAL_CHARS = 100
#: an exponent is an integer literal of magnitude at most this, and the exponents of nested
#: powers multiply to at most this too (so nothing like 9**9**9**9 is ever built)
MAX_EXPONENT = 8
#: the largest degree, and number of terms, of an entry as a polynomial in the sines and cosines
#: of the angles once expanded (bounds read off the expression, :func:`_size`; sin(3a) counts
#: degree 3 and 4 terms, a product adds degrees, a power multiplies them).  The exact proofs
#: expand det M and MᵀM, whose cost grows as the terms cubed: at these limits about 10 s.
#: A rotation's entries need degree 3 (6 in half angles) and a few terms.
MAX_DEGREE = 6
MAX_TERMS = 32
_CAP = 10 ** 6   # the term counts stop growing here (they are only compared with MAX_TERMS)
FUNCTIONS = ("sin", "cos", "tan", "sqrt")
CONSTANTS = ("pi",)
RESERVED = FUNCTIONS + CONSTANTS + ("Matrix",)

_TOKEN = re.compile(r"\s*(?:(?P<number>(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)|(?P<name>[^\W\d]\w*)"
                    r"|(?P<op>\*\*|[-+*/()\[\],])|(?P<other>\S))")


def _tokens(text: str) -> list[tuple[str, str]]:
    """(kind, text) of every token: number, name, op; anything else is refused here."""
    out, pos = [], 0
    while True:
        m = _TOKEN.match(text, pos)
        if m is None:   # only blanks are left
            break
        pos = m.end()
        kind = m.lastgroup
        tok = m.group(kind)
        if kind == "other":
            raise EOError("bad-case", f"--matrix-expr: {tok!r} is not allowed (only numbers, the --angles names, "
                                      f"{', '.join(RESERVED)}, + - * / **, parentheses, brackets and commas)")
        if kind == "number" and len(tok) > MAX_LITERAL_CHARS:
            raise EOError("too-large", f"--matrix-expr: a number of {len(tok)} characters (at most {MAX_LITERAL_CHARS})")
        out.append((kind, tok))
    return out


class _Parser:
    """Recursive descent over the checked tokens, building SymPy objects directly (no eval).

    matrix := row-list | 'Matrix' '(' row-list ')'        row-list := '[' row (',' row)* ']'
    row    := '[' expr (',' expr)* ']'
    expr   := term (('+' | '-') term)*                    term := unary (('*' | '/') unary)*
    unary  := ('+' | '-') unary | power                   power := atom ['**' exponent]
    atom   := number | angle | 'pi' | function '(' expr ')' | '(' expr ')'
    exponent := ['+' | '-'] integer | '(' ['+' | '-'] integer ')'
    Operators bind as in Python (−a**2 is −(a²)).  Each expr is returned with the product of
    the exponents on its deepest chain of nested powers.
    """

    def __init__(self, sp, tokens, symbols: dict):
        self.sp, self.tokens, self.symbols, self.i = sp, tokens, symbols, 0

    def peek(self, text: str | None = None) -> bool:
        if self.i >= len(self.tokens):
            return False
        return text is None or self.tokens[self.i] == ("op", text) or self.tokens[self.i] == ("name", text)

    def take(self, text: str) -> None:
        if not self.peek(text):
            got = repr(self.tokens[self.i][1]) if self.i < len(self.tokens) else "the end"
            raise EOError("bad-case", f"--matrix-expr: expected {text!r}, got {got}")
        self.i += 1

    def matrix(self):
        if self.peek("Matrix"):
            self.take("Matrix")
            self.take("(")
            rows = self.rows()
            self.take(")")
        else:
            rows = self.rows()
        if self.i != len(self.tokens):
            raise EOError("bad-case", f"--matrix-expr: unexpected {self.tokens[self.i][1]!r} after the matrix")
        return rows

    def rows(self):
        if not self.peek("["):
            raise EOError("bad-case", "--matrix-expr is not a matrix: write it as a list of rows, "
                                      "[[m11, m12, m13], [m21, m22, m23], [m31, m32, m33]]")
        out = []
        self.take("[")
        while True:
            out.append(self.row())
            if not self.peek(","):
                break
            self.take(",")
        self.take("]")
        return out

    def row(self):
        self.take("[")
        out = [self.expr()[0]]
        while self.peek(","):
            self.take(",")
            out.append(self.expr()[0])
        self.take("]")
        return out

    def expr(self):
        return self.chain(self.term, {"+": operator.add, "-": operator.sub})

    def term(self):
        return self.chain(self.unary, {"*": operator.mul, "/": operator.truediv})

    def chain(self, operand, ops: dict):
        """operand (op operand)*, left to right, for the binary operators ``ops`` of one precedence."""
        value, height = operand()
        while any(self.peek(op) for op in ops):
            op = self.tokens[self.i][1]
            self.i += 1
            other, h = operand()
            value, height = ops[op](value, other), max(height, h)
        return value, height

    def unary(self):
        if self.peek("-") or self.peek("+"):
            op = self.tokens[self.i][1]
            self.i += 1
            value, height = self.unary()
            return (-value if op == "-" else value), height
        return self.power()

    def power(self):
        base, height = self.atom()
        if not self.peek("**"):
            return base, height
        self.take("**")
        n = self.exponent()
        if self.peek("**"):
            raise EOError("bad-case", "--matrix-expr: a power's exponent must be an integer literal, not another power")
        if abs(n) > MAX_EXPONENT or height * max(abs(n), 1) > MAX_EXPONENT:
            raise EOError("too-large", f"--matrix-expr: exponents (nested ones multiplied) of magnitude at most {MAX_EXPONENT}")
        return base ** self.sp.Integer(n), height * max(abs(n), 1)

    def exponent(self) -> int:
        paren = self.peek("(")
        if paren:
            self.take("(")
        sign = 1
        if self.peek("-") or self.peek("+"):
            sign = -1 if self.tokens[self.i][1] == "-" else 1
            self.i += 1
        if self.i >= len(self.tokens) or self.tokens[self.i][0] != "number" or not self.tokens[self.i][1].isdigit():
            raise EOError("bad-case", "--matrix-expr: a power's exponent must be an integer literal (use sqrt for a root)")
        n = sign * int(self.tokens[self.i][1])
        self.i += 1
        if paren:
            self.take(")")
        return n

    def atom(self):
        sp = self.sp
        if self.i >= len(self.tokens):
            raise EOError("bad-case", "--matrix-expr ends in the middle of an expression")
        kind, tok = self.tokens[self.i]
        if kind == "number":
            self.i += 1
            return (sp.Integer(int(tok)) if tok.isdigit() else sp.Float(tok)), 1
        if kind == "name":
            self.i += 1
            if tok in self.symbols:
                return self.symbols[tok], 1
            if tok == "pi":
                return sp.pi, 1
            if tok in FUNCTIONS:
                self.take("(")
                arg, height = self.expr()
                self.take(")")
                return getattr(sp, tok)(arg), height
            raise EOError("bad-case", f"--matrix-expr: unknown name {tok!r} (allowed: the --angles names "
                                      f"{', '.join(self.symbols)}, and {', '.join(RESERVED)})")
        if tok == "(":
            self.take("(")
            value = self.expr()
            self.take(")")
            return value
        raise EOError("bad-case", f"--matrix-expr: unexpected {tok!r}")


def _size(sp, e) -> tuple[int, int]:
    """Upper bounds of e's degree and number of terms as a polynomial in the sines and cosines of
    its angles once expanded (sin(3a) has degree 3 and at most 2² terms); read off the tree,
    without expanding anything."""
    if e.is_Number or e.is_NumberSymbol:
        return 0, 1
    if e.is_Symbol:
        return 1, 1
    parts = [_size(sp, a) for a in e.args]
    if e.is_Add:
        return max(d for d, _ in parts), min(sum(t for _, t in parts), _CAP)
    if e.is_Pow and e.exp.is_Rational:
        n = int(sp.ceiling(abs(e.exp)))
        return parts[0][0] * n, min(parts[0][1] ** n, _CAP)
    if isinstance(e, (sp.sin, sp.cos, sp.tan)):
        degree = sum(int(sp.ceiling(abs(c))) * _size(sp, t)[0] for t, c in e.args[0].as_coefficients_dict().items())
        return degree, 2 ** min(max(degree - 1, 0), 40)   # sin(a + w + k): 4 terms
    terms = 1
    for _, t in parts:
        terms = min(terms * t, _CAP)
    return sum(d for d, _ in parts) + (0 if e.is_Mul else 1), terms


def parse(text: str, names: Sequence[str]):
    """The 3×3 SymPy matrix of ``text`` and the angle symbols, or a refusal.

    ``text`` is data, never code: it is tokenised and checked (:func:`_tokens`), then read by a
    recursive-descent parser that builds the SymPy objects itself (:class:`_Parser`); nothing of
    the text is evaluated as Python.  Bounded: at most :data:`MAX_EXPR_CHARS` characters,
    exponents integer literals of magnitude ≤ :data:`MAX_EXPONENT`, entries of degree ≤
    :data:`MAX_DEGREE` with ≤ :data:`MAX_TERMS` terms.
    """
    sp = _sympy()
    if not 1 <= len(names) <= 3 or len(set(names)) != len(names) or not all(n.isidentifier() for n in names):
        raise EOError("usage", "--angles names one to three distinct angle symbols, e.g. a,w,k")
    clash = [n for n in names if n in RESERVED or "__" in n]
    if clash:
        raise EOError("usage", f"--angles: {', '.join(clash)} cannot name an angle (not {', '.join(RESERVED)}, nor a name with __)")
    if len(text) > MAX_EXPR_CHARS:
        raise EOError("too-large", f"--matrix-expr has {len(text)} characters (at most {MAX_EXPR_CHARS}, docs/limits.md)")
    syms = [sp.Symbol(n, real=True) for n in names]
    rows = _Parser(sp, _tokens(text), dict(zip(names, syms))).matrix()
    if len(rows) != 3 or any(len(r) != 3 for r in rows):
        shape = f"{len(rows)}×{len(rows[0])}" if len({len(r) for r in rows}) == 1 else f"{len(rows)} rows of unequal length"
        raise EOError("bad-case", f"--matrix-expr must be 3×3, got {shape}")
    M = sp.Matrix(rows)
    if any(e.has(sp.zoo, sp.oo, -sp.oo, sp.nan) for e in M):
        raise EOError("bad-case", "--matrix-expr has an entry that is not finite (a division by zero?)")
    degree, terms = max(_size(sp, e)[0] for e in M), max(_size(sp, e)[1] for e in M)
    if degree > MAX_DEGREE or terms > MAX_TERMS:
        raise EOError("too-large", f"--matrix-expr: an entry of degree up to {degree} with up to {terms} terms in the "
                                   f"sines and cosines once expanded (at most degree {MAX_DEGREE} and {MAX_TERMS} terms, "
                                   "docs/limits.md)")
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
    det_M = M.det()
    det = sp.simplify(det_M)
    det_one = trig_zero(sp.expand(det_M - 1))
    det_minus = trig_zero(sp.expand(det_M + 1))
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
