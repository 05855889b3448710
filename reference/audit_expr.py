"""``eo-reference audit --matrix-expr "<3×3 in SymPy syntax>" --angles a,w,k``: a printed matrix
held against every product of elementary rotations, the registry and the profiles.

Conventions
-----------
* sympy is needed by this command only (the ``audit`` extra); without it the command refuses
  with ``missing-extra``.
* The text is data, not code: a 3×3 matrix written as a list of rows (``[[…], […], […]]``,
  optionally inside ``Matrix(…)``) of expressions in numbers, the named angles, sin, cos, tan,
  sqrt, pi, + - * / ** and parentheses.  Each entry is a polynomial in sines and cosines (and in bare angles): the
  argument of sin and cos is a sum of rational multiples of the angles and a constant, while a
  denominator, a negative power, a sqrt and a tan take constants only (real and nonzero).
  Numbers are ASCII digits, read exactly (``0.1`` is 1/10), with a decimal exponent of at most
  ±400.  It is tokenised and read by a parser of that grammar
  alone, which builds the SymPy objects itself; nothing is evaluated as Python, and anything
  else (attributes, strings, subscripts, keywords, other names) is refused with ``bad-case``.
  Bounded: at most 4,000 characters, nesting (parentheses, calls, signs) at most 50 deep,
  exponents integer literals of magnitude ≤ 8 (nested ones multiplied), entries of degree ≤ 6
  with ≤ 32 terms in the sines and cosines once expanded (``too-large`` beyond).
* Verdicts: each identity (det M = ±1, MᵀM = I, M = a product) is first evaluated at two
  random points (40 digits): a value above 1e-20 refutes it; otherwise it is decided exactly by
  the polynomial identity test of derivations/rotations.trig_zero, with constant sines, cosines,
  tangents and radicals taken as unknowns — when that leaves a remainder the answer is
  "undecided", never "no".  The search runs over products R_i(±a)·R_j(±b)·R_k(±c) of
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
import unicodedata
from typing import Sequence

import mpmath

from . import reading, rotation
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
#: expand det M and MᵀM (only when the test points do not refute them), at a cost that grows as the
#: terms cubed: inputs at these limits measured 1–3 s.
#: A rotation's entries need degree 3 (6 in half angles) and a few terms.
MAX_DEGREE = 6
MAX_TERMS = 32
#: parentheses, function calls and unary signs nested deeper than this are refused (``too-large``)
MAX_DEPTH = 50
#: the decimal exponent of a number literal: at most the reading layer's
MAX_LITERAL_EXPONENT = reading.MAX_EXPONENT
#: a value at a test point above this refutes an identity (the points carry 40 digits)
REFUTE = 10 ** -20
_CAP = 10 ** 6   # the term counts stop growing here (they are only compared with MAX_TERMS)
FUNCTIONS = ("sin", "cos", "tan", "sqrt")
CONSTANTS = ("pi",)
RESERVED = FUNCTIONS + CONSTANTS + ("Matrix",)

_TOKEN = re.compile(r"\s*(?:(?P<number>(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?)|(?P<name>[^\W\d]\w*)"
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
        if kind == "number" and "e" in tok.lower() and abs(int(tok.lower().split("e")[1])) > MAX_LITERAL_EXPONENT:
            raise EOError("too-large", f"--matrix-expr: the number {tok} has a decimal exponent beyond ±{MAX_LITERAL_EXPONENT}")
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
    the exponents on its deepest chain of nested powers.  What the grammar's shape allows but
    the exact proofs cannot take is refused as it is read (:meth:`constant`, :meth:`linear`):
    a denominator, a negative power's base, a sqrt's radicand and a tan's argument must be
    constants, and the argument of sin or cos linear in the angles.
    """

    def __init__(self, sp, tokens, symbols: dict):
        self.sp, self.tokens, self.symbols, self.i, self.depth = sp, tokens, symbols, 0, 0

    def enter(self) -> None:
        """One level deeper (a parenthesis, a call, a sign); the caller leaves with ``self.depth -= 1``."""
        self.depth += 1
        if self.depth > MAX_DEPTH:
            raise EOError("too-large", f"--matrix-expr nests parentheses, calls and signs more than {MAX_DEPTH} deep")

    def constant(self, value, what: str, nonzero: bool = False, nonnegative: bool = False):
        """value, when it is a real constant (and nonzero or ≥ 0 if asked); else a refusal naming ``what``."""
        if value.free_symbols:
            raise EOError("bad-case", f"--matrix-expr: {what} must be a constant (numbers, pi, and sin, cos, tan, "
                                      f"sqrt of constants), not {value}: each entry must be a polynomial in the "
                                      "sines and cosines of the angles")
        v = value.evalf(60)
        if v.has(self.sp.I) or not v.is_finite:
            raise EOError("bad-case", f"--matrix-expr: {what} {value} is not a finite real number")
        if nonzero and abs(v) < self.sp.Rational(1, 10 ** 50):
            raise EOError("bad-case", f"--matrix-expr: {what} {value} is zero (or cannot be told from zero, "
                                      "below 1e-50): a division by zero")
        if nonnegative and v < -self.sp.Rational(1, 10 ** 50):
            raise EOError("bad-case", f"--matrix-expr: {what} {value} is negative: the entry would be complex")
        return value

    def linear(self, value, what: str):
        """value, when it is a sum of rational multiples of the angles and a constant; else a refusal."""
        sp = self.sp
        syms = list(self.symbols.values())
        if value.free_symbols:
            poly = sp.Poly(value, *syms) if value.is_polynomial(*syms) else None
            if poly is None or poly.total_degree() > 1 or any(
                    not c.is_Rational for m, c in poly.terms() if sum(m) == 1):
                raise EOError("bad-case", f"--matrix-expr: the argument of {what} must be a sum of rational multiples "
                                          f"of the angles and a constant (such as 2*a - w/2 + pi/4), not {value}")
        return value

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
            if op == "/":
                self.constant(other, "a denominator", nonzero=True)
            value, height = ops[op](value, other), max(height, h)
        return value, height

    def unary(self):
        if self.peek("-") or self.peek("+"):
            op = self.tokens[self.i][1]
            self.i += 1
            self.enter()
            value, height = self.unary()
            self.depth -= 1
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
        if n < 0:
            self.constant(base, "the base of a negative power", nonzero=True)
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
            return sp.Rational(tok), 1   # exactly: 0.1 is 1/10 (the exponent is capped in _tokens)
        if kind == "name":
            self.i += 1
            if tok in self.symbols:
                return self.symbols[tok], 1
            if tok == "pi":
                return sp.pi, 1
            if tok in FUNCTIONS:
                self.take("(")
                self.enter()
                arg, height = self.expr()
                self.depth -= 1
                self.take(")")
                if tok == "sqrt":
                    self.constant(arg, "the radicand of sqrt", nonnegative=True)
                elif tok == "tan":
                    self.constant(arg, "the argument of tan")
                else:
                    self.linear(arg, tok)
                return getattr(sp, tok)(arg), height
            raise EOError("bad-case", f"--matrix-expr: unknown name {tok!r} (allowed: the --angles names "
                                      f"{', '.join(self.symbols)}, and {', '.join(RESERVED)})")
        if tok == "(":
            self.take("(")
            self.enter()
            value = self.expr()
            self.depth -= 1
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
    names = [unicodedata.normalize("NFC", n) for n in names]
    if any(any(c.isspace() for c in n) for n in names):
        raise EOError("usage", "--angles: separate the angle names with commas, e.g. a,w,k")
    if not 1 <= len(names) <= 3 or len(set(names)) != len(names) or not all(n.isidentifier() for n in names):
        raise EOError("usage", "--angles names one to three distinct angle symbols, e.g. a,w,k")
    unreadable = [n for n in names if _TOKEN.fullmatch(n) is None or _TOKEN.fullmatch(n).lastgroup != "name"]
    if unreadable:
        raise EOError("usage", f"--angles: {', '.join(unreadable)} cannot name an angle (a letter, then letters, "
                               "digits or _; no combining marks or ·)")
    clash = [n for n in names if n in RESERVED or "__" in n]
    if clash:
        raise EOError("usage", f"--angles: {', '.join(clash)} cannot name an angle (not {', '.join(RESERVED)}, nor a name with __)")
    if len(text) > MAX_EXPR_CHARS:
        raise EOError("too-large", f"--matrix-expr has {len(text)} characters (at most {MAX_EXPR_CHARS}, docs/limits.md)")
    syms = [sp.Symbol(n, real=True) for n in names]
    try:
        rows = _Parser(sp, _tokens(unicodedata.normalize("NFC", text)), dict(zip(names, syms))).matrix()
    except RecursionError:   # a backstop: MAX_DEPTH keeps the parser far from the limit
        raise EOError("too-large", "--matrix-expr nests too deep to be read") from None
    if len(rows) != 3 or any(len(r) != 3 for r in rows):
        shape = f"{len(rows)}×{len(rows[0])}" if len({len(r) for r in rows}) == 1 else f"{len(rows)} rows of unequal length"
        raise EOError("bad-case", f"--matrix-expr must be 3×3, got {shape}")
    M = sp.Matrix(rows)
    if any(e.has(sp.zoo, sp.oo, -sp.oo, sp.nan) for e in M):
        raise EOError("bad-case", "--matrix-expr has an entry that is not finite (a division by zero?)")
    if any(e.has(sp.I) for e in M):
        raise EOError("bad-case", "--matrix-expr has a complex entry (a sqrt of a negative number?)")
    # the proofs rescale each angle so that its multiples are integers (exact_zero: a/1000 → a, so cos(a) → cos(1000a)):
    # the caps hold for the entries as the proofs will see them
    rescaled = [e.subs(_integer_multiples(sp, M, syms), simultaneous=True) for e in M]
    degree, terms = max(_size(sp, e)[0] for e in rescaled), max(_size(sp, e)[1] for e in rescaled)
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


def _points(n: int) -> list[list]:
    """The two test points of the n angles, in (−1.3, 1.3), exact in binary-free decimals."""
    rng = random.Random(20240611)
    return [[mpmath.mpf(rng.randint(-13000, 13000)) / 10000 for _ in range(n)] for _ in range(2)]


def _numeric(M, syms, point):
    """M at point (40 digits); an entry that is not a finite real number is refused (``bad-case``)."""
    out = [[None] * 3 for _ in range(3)]
    with mpmath.workdps(40):
        for i in range(3):
            for j in range(3):
                v = M[i, j].subs(dict(zip(syms, point))).evalf(45)
                if not (v.is_real and v.is_finite):
                    raise EOError("bad-case", f"--matrix-expr: entry ({i + 1},{j + 1}) is not a finite real number at "
                                              f"the test point {', '.join(mpmath.nstr(x, 5) for x in point)}")
                out[i][j] = mpmath.mpf(v)
    return out


def _product_numeric(axes, perm, signs, point):
    R = [[mpmath.mpf(int(i == j)) for j in range(3)] for i in range(3)]
    for axis, k, s in zip(axes, perm, signs):
        t = s * point[k]
        c, si = mpmath.cos(t), mpmath.sin(t)
        E = [[[1, 0, 0], [0, c, -si], [0, si, c]], [[c, 0, si], [0, 1, 0], [-si, 0, c]], [[c, -si, 0], [si, c, 0], [0, 0, 1]]][axis]
        R = [[mpmath.fsum(R[i][m] * E[m][j] for m in range(3)) for j in range(3)] for i in range(3)]
    return R


def _product_table(n: int, points) -> list[tuple]:
    """(axes, perm, signs, [the product at each point]) of every product over n angles, computed once."""
    with mpmath.workdps(40):
        return [(axes, perm, signs, [_product_numeric(axes, perm, signs, p) for p in points])
                for axes, perm, signs in _products(n)]


def _integer_multiples(sp, e, syms) -> dict:
    """{t: m·t} for each angle t whose multiples in the sines and cosines of ``e`` (an expression or a matrix) have
    denominators with least common multiple m > 1: the substitution that makes them all integers."""
    scale = {}
    for t in syms:
        dens = [sp.Rational(f.args[0].coeff(t)).q for f in e.atoms(sp.sin, sp.cos)]
        lcm = sp.ilcm(1, 1, *dens)
        if lcm > 1:
            scale[t] = lcm * t
    return scale


def exact_zero(e, syms):
    """True when e ≡ 0 is proved, False when it is refuted, None when undecided (never a guess).

    e is a polynomial in sines and cosines of sums of rational multiples of the angles and
    constants (what :class:`_Parser` admits).  Each angle is rescaled so the multiples are
    integers (a/2 → a), and the sines and cosines of constants (after expand_trig) and tangents
    of constants become unknowns; derivations/rotations.trig_zero then decides the identity.
    A zero remainder proves it; a nonzero one refutes it only when nothing was made an unknown
    and no radical appears (otherwise a relation among those constants might still hold).
    """
    sp = _sympy()
    from .derivations.rotations import trig_zero

    e = sp.expand(e)
    e = sp.expand(sp.expand_trig(sp.expand(e.subs(_integer_multiples(sp, e, syms), simultaneous=True))))
    unknowns = {}
    for k, c in enumerate(sorted({f.args[0] for f in e.atoms(sp.sin, sp.cos, sp.tan) if not f.free_symbols}, key=str)):
        u = sp.Symbol(f"_u{k}", real=True)
        unknowns.update({sp.sin(c): sp.sin(u), sp.cos(c): sp.cos(u), sp.tan(c): sp.Symbol(f"_t{k}", real=True)})
    complete = not unknowns and not any(not p.exp.is_Integer for p in e.atoms(sp.Pow))
    try:
        zero = trig_zero(e.xreplace(unknowns))
    except (sp.polys.polyerrors.PolynomialError, sp.polys.polyerrors.CoercionFailed):
        return None
    return True if zero else (False if complete else None)


def decide(e, syms, values) -> bool | None:
    """e ≡ 0: refuted at once when a value of e at the test points (``values``: relative to the size of the terms that
    cancel in e there) exceeds REFUTE, else :func:`exact_zero`."""
    if any(abs(v) > REFUTE for v in values):
        return False
    return exact_zero(e, syms)


def _all(results) -> bool | None:
    """And of proved (True), refuted (False) and undecided (None) answers."""
    results = list(results)
    return False if False in results else (None if None in results else True)


def _close(A, B, transposed=False) -> bool:
    return all(abs(A[i][j] - (B[j][i] if transposed else B[i][j])) < mpmath.mpf(10) ** -30 for i in range(3) for j in range(3))


def _label(axes, perm, signs, names, transposed) -> str:
    body = "·".join(f"R_{AXES[a].upper()}({'−' if s < 0 else ''}{names[k]})" for a, k, s in zip(axes, perm, signs))
    return f"({body})ᵀ" if transposed else body


def search(M, syms, names, points, values, table) -> list[dict]:
    """Every product of elementary rotations (or its transpose) equal to M: screened against the
    products' values at the test points (``table``, :func:`_product_table`), then proved
    exactly; a hit that can be neither proved nor refuted is kept with ``proved`` None."""
    sp = _sympy()
    hits = []
    with mpmath.workdps(40):
        for axes, perm, signs, at in table:
            for transposed in (False, True):
                if all(_close(v, R, transposed) for v, R in zip(values, at)):
                    P = sp.eye(3)
                    for axis, k, s in zip(axes, perm, signs):
                        P = P * _elementary(sp, axis, s * syms[k])
                    if transposed:
                        P = P.T
                    proved = _all(exact_zero(e, syms) for e in (M - P))
                    if proved is not False:
                        hits.append({"product": _label(axes, perm, signs, names, transposed), "axes": axes, "perm": perm,
                                     "signs": signs, "transposed": transposed, "proved": proved,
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


def corrections(M, syms, names, points, values, table) -> list[dict]:
    """Single corrections that turn M into a product of elementary rotations (each variant's
    values are those of M rearranged, so only a variant that matches a product is worked exactly)."""
    def negate(cells):
        Q = M.copy()
        V = [[[row[j] for j in range(3)] for row in v] for v in values]
        for i, j in cells:
            Q[i, j] = -Q[i, j]
            for W in V:
                with mpmath.workdps(40):   # negation rounds to the working precision
                    W[i][j] = -W[i][j]
        return Q, V

    variants = []
    for i in range(3):
        for j in range(3):
            if M[i, j] != 0:
                variants.append((f"a lost minus: negate entry ({i + 1},{j + 1})", *negate([(i, j)])))
    for k in range(3):
        variants.append((f"negate row {k + 1}", *negate([(k, j) for j in range(3)])))
        variants.append((f"negate column {k + 1}", *negate([(i, k) for i in range(3)])))
    for i, j in ((0, 1), (0, 2), (1, 2)):
        Q, V = negate([])
        Q[i, j], Q[j, i] = M[j, i], M[i, j]
        for W in V:
            W[i][j], W[j][i] = W[j][i], W[i][j]
        variants.append((f"a transposed pair: swap entries ({i + 1},{j + 1}) and ({j + 1},{i + 1})", Q, V))
    out = []
    for what, Q, V in variants:
        hits = search(Q, syms, names, points, V, table)
        if hits:
            out.append({"correction": what, "then": [h["product"] for h in hits], "registry": hits[0]["registry"]})
    return out


def _det3(A):
    return (A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1]) - A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0])
            + A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0]))


def _shown_determinant(sp, det_M, det_one, det_minus) -> str:
    """The determinant as printed: 1 or −1 when proved, a number to 15 digits, or a short expression."""
    if det_one:
        return "1"
    if det_minus:
        return "-1"
    if not det_M.free_symbols:
        return str(det_M) if det_M.is_Rational and len(str(det_M)) <= 30 else str(sp.N(det_M, 15))
    text = str(det_M)
    return text if len(text) <= 200 else f"an expression of {len(text)} characters, not shown"


def audit_matrix_expr(text: str, angle_names: str) -> dict:
    sp = _sympy()
    names = [n.strip() for n in angle_names.split(",") if n.strip()]
    M, syms = parse(text, names)
    names = [str(t) for t in syms]   # as parse normalised them (NFC)
    points = _points(len(syms))
    values = [_numeric(M, syms, p) for p in points]
    det_M = M.det()
    if det_M.has(sp.zoo, sp.oo, -sp.oo, sp.nan):
        raise EOError("bad-case", "--matrix-expr: the determinant is not finite")
    # the values at the test points are compared relative to the size of the terms that cancel in them (the rows'
    # norms for the determinant, Hadamard's bound; the columns' for MᵀM): 40 digits resolve 1e-40 of that size, and a
    # refutation needs REFUTE of it, so huge entries that cancel exactly are never refuted by rounding
    with mpmath.workdps(40):
        dets = [_det3(v) for v in values]
        hadamard = [1 + mpmath.fprod(mpmath.sqrt(mpmath.fsum(x * x for x in row)) for row in v) for v in values]
        det_one = decide(det_M - 1, syms, [(d - 1) / h for d, h in zip(dets, hadamard)])
        det_minus = decide(det_M + 1, syms, [(d + 1) / h for d, h in zip(dets, hadamard)])
        MtM = M.T * M
        norms = [[mpmath.sqrt(mpmath.fsum(v[m][i] ** 2 for m in range(3))) for i in range(3)] for v in values]
        gram = {(i, j): [(mpmath.fsum(v[m][i] * v[m][j] for m in range(3)) - int(i == j)) / (1 + n[i] * n[j])
                         for v, n in zip(values, norms)]
                for i in range(3) for j in range(i, 3)}
    if any(abs(x) > REFUTE for g in gram.values() for x in g):
        orthogonal = False
    else:
        orthogonal = _all(exact_zero(MtM[i, j] - int(i == j), syms) for (i, j) in gram)
    table = _product_table(len(syms), points)
    hits = search(M, syms, names, points, values, table) if (orthogonal is not False and det_one is not False) else []
    fixes = [] if hits else corrections(M, syms, names, points, values, table)
    proved = orthogonal and det_one and all(h["proved"] for h in hits)
    if hits and proved:
        verdict = "a rotation: " + "; ".join(h["product"] for h in hits)
    elif hits:
        verdict = ("undecided: equal at the test points to " + "; ".join(h["product"] for h in hits)
                   + ", but not proved exactly")
    elif orthogonal and det_minus:
        verdict = "improper rotation (det −1)"
    elif orthogonal:
        verdict = "orthogonal, not a product of elementary rotations of the named angles"
    elif orthogonal is None:
        verdict = "undecided: MᵀM = I could be neither proved nor refuted exactly"
    else:
        verdict = "not a rotation (MᵀM ≠ I)"
    return {"matrix": str(M.tolist()), "angles": names, "determinant": _shown_determinant(sp, det_M, det_one, det_minus),
            "det_is_1": det_one, "orthogonal": orthogonal, "verdict": verdict,
            "products": [{k: h[k] for k in ("product", "transposed", "proved", "registry")} for h in hits],
            "corrections": fixes}


def render_text(r: dict) -> str:
    orth = {True: "yes", False: "no", None: "undecided"}[r["orthogonal"]]
    lines = [f"det = {r['determinant']}; MᵀM = I: {orth}", f"verdict: {r['verdict']}"]
    for h in r["products"]:
        how = "proved exactly" if h["proved"] else "at the test points; not proved exactly"
        lines.append(f"  equals {h['product']} ({how})" + (f"; registry: {', '.join(h['registry'])}" if h["registry"] else ""))
    for c in r["corrections"]:
        lines.append(f"  correction: {c['correction']} → {'; '.join(c['then'])}" + (f"; registry: {', '.join(c['registry'])}" if c["registry"] else ""))
    if not r["products"] and not r["corrections"]:
        lines.append("  no single correction (entry sign, row/column sign, transposed pair) makes it a product of elementary rotations")
    return "\n".join(lines)
