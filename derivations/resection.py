"""Closed forms for space resection: the P3P quartic (Grunert) and the Q9 equal-angle equations.

Conventions
-----------
* P3P: unit bearings j1, j2, j3 (camera frame) and object points P1, P2, P3 with
  a² = |P2 − P3|², b² = |P1 − P3|², c² = |P1 − P2|² and ca = j2·j3, cb = j1·j3, cg = j1·j2.
  The depths s_i (P_i − S = s_i·R·j_i) satisfy the law of cosines
      s2² + s3² − 2 s2 s3 ca = a²,  s1² + s3² − 2 s1 s3 cb = b²,  s1² + s2² − 2 s1 s2 cg = c².
  With s2 = u·s1, s3 = v·s1 and s1² eliminated, two quadratics in u remain (E1, E2); their
  resultant in u is a quartic in v (Grunert's), whose coefficients are generated here, and a
  combination of E1 and E2 linear in u gives u for each root v.  Everything is derived by
  SymPy elimination, nothing typed.
* Q9 (lecture (9.1)): for image rays r_a, r_b and object points A, B the residual
  F = cos∠(r_a, r_b) − cos∠(A − S, B − S) and its gradient with respect to S = (X_S, Y_S, Z_S).
* Q9 per point: the unit vector u_A = (A − S)/|A − S| and its derivative J_A = ∂u_A/∂S (3×3,
  symmetric).  F = cos_image − u_A·u_B, so ∇F = −(J_A·u_B + J_B·u_A) (proved below): the sums of
  the normal equations over all pairs are sums over points (reference/resection.py, ``separate``).
"""

from __future__ import annotations

import sympy as sp

a2, b2, c2, ca, cb, cg, u, v = sp.symbols("a2 b2 c2 ca cb cg u v", real=True)
XS, YS, ZS = sp.symbols("XS YS ZS", real=True)
XA, YA, ZA, XB, YB, ZB, cos_image = sp.symbols("XA YA ZA XB YB ZB cos_image", real=True)

E1 = sp.expand(b2 * (1 + u**2 - 2 * u * cg) - c2 * (1 + v**2 - 2 * v * cb))
E2 = sp.expand(a2 * (1 + u**2 - 2 * u * cg) - c2 * (u**2 + v**2 - 2 * u * v * ca))


def quartic() -> list[sp.Expr]:
    """Coefficients (v⁴ … v⁰) of the resultant of E1 and E2 in u, divided by its common factor."""
    res = sp.Poly(sp.resultant(E1, E2, u), v)
    coeffs = res.all_coeffs()
    common = sp.gcd_list([sp.factor(c_) for c_ in coeffs])
    return [sp.factor(sp.cancel(c_ / common)) for c_ in coeffs]


def u_linear() -> sp.Expr:
    """u from the combination of E1 and E2 in which u² cancels."""
    q1, q2 = sp.Poly(E1, u).all_coeffs()[0], sp.Poly(E2, u).all_coeffs()[0]
    lin = sp.expand(q2 * E1 - q1 * E2)
    p = sp.Poly(lin, u)
    assert p.degree() == 1
    k1, k0 = p.all_coeffs()
    return sp.factor(-k0 / k1)


def q9() -> tuple[sp.Expr, sp.Matrix]:
    dA = sp.Matrix([XA - XS, YA - YS, ZA - ZS])
    dB = sp.Matrix([XB - XS, YB - YS, ZB - ZS])
    F = cos_image - (dA.T * dB)[0] / sp.sqrt((dA.T * dA)[0] * (dB.T * dB)[0])
    grad = sp.Matrix([F]).jacobian(sp.Matrix([XS, YS, ZS]))
    return F, grad


def q9_point() -> tuple[sp.Matrix, sp.Matrix]:
    """u_A = (A − S)/|A − S| and J_A = ∂u_A/∂S (rows: components of u, columns: X_S, Y_S, Z_S)."""
    dA = sp.Matrix([XA - XS, YA - YS, ZA - ZS])
    uA = dA / sp.sqrt((dA.T * dA)[0])
    return uA, uA.jacobian(sp.Matrix([XS, YS, ZS]))


def q9_per_point_facts() -> dict[str, bool]:
    """The pair gradient is −(J_A·u_B + J_B·u_A); J_A is symmetric and J_A·u_A = 0 (so a pair (A, A) adds nothing)."""
    _, grad = q9()
    uA, JA = q9_point()
    swap = {XA: XB, YA: YB, ZA: ZB}
    uB, JB = uA.xreplace(swap), JA.xreplace(swap)
    split = grad.T + (JA * uB + JB * uA)
    return {"Q9: grad F = -(J_A u_B + J_B u_A), J_A = d u_A / dS": all(sp.simplify(e) == 0 for e in split),
            "Q9: J_A is symmetric": all(sp.simplify(JA[i, j] - JA[j, i]) == 0 for i in range(3) for j in range(3)),
            "Q9: J_A u_A = 0": all(sp.simplify(e) == 0 for e in JA * uA)}


def all_facts() -> dict[str, bool]:
    """The quartic has degree 4 and vanishes at the v of a constructed configuration (exact check)."""
    q = quartic()
    # an exact configuration: s = (1, 2, 3) with bearings at cosines ca, cb, cg
    s1, s2, s3 = 1, 2, 3
    vals = {ca: sp.Rational(1, 3), cb: sp.Rational(1, 4), cg: sp.Rational(1, 5)}
    A2 = s2**2 + s3**2 - 2 * s2 * s3 * vals[ca]
    B2 = s1**2 + s3**2 - 2 * s1 * s3 * vals[cb]
    C2 = s1**2 + s2**2 - 2 * s1 * s2 * vals[cg]
    sub = {**vals, a2: A2, b2: B2, c2: C2}
    value = sum(coef.subs(sub) * sp.Rational(s3, s1) ** (4 - i) for i, coef in enumerate(q))
    u_val = u_linear().subs({**sub, v: sp.Rational(s3, s1)})
    return {"P3P: resultant is a quartic in v": len(q) == 5,
            "P3P: the quartic vanishes at v = s3/s1 of an exact configuration": sp.simplify(value) == 0,
            "P3P: the linear combination returns u = s2/s1": sp.simplify(u_val - sp.Rational(s2, s1)) == 0,
            **q9_per_point_facts()}


def functions(backend: str) -> list[str]:
    from .codegen import function_source

    F, grad = q9()
    return [
        function_source("p3p_quartic", [a2, b2, c2, ca, cb, cg], quartic(),
                        "Grunert's quartic in v = s3/s1: coefficients of v⁴ … v⁰ (derived by resultant).", backend),
        function_source("p3p_u", [a2, b2, c2, ca, cb, cg, v], [u_linear()],
                        "u = s2/s1 for a root v of the quartic.", backend),
        function_source("q9_residual", [XS, YS, ZS, XA, YA, ZA, XB, YB, ZB, cos_image], [F] + list(grad),
                        "lecture (9.1): cos∠(image rays) − cos∠(A − S, B − S), and its gradient in (X_S, Y_S, Z_S).",
                        backend),
        function_source("q9_point", [XS, YS, ZS, XA, YA, ZA], list(q9_point()[0]) + list(q9_point()[1]),
                        "(9.1) per point: u = (A − S)/|A − S| (3), then J = ∂u/∂S row by row (9; symmetric).", backend),
    ]


def markdown() -> str:
    q = quartic()
    lines = ["# Space resection closed forms", "", "## P3P (Grunert), quartic in v = s3/s1", ""]
    lines += [f"- v^{4 - i}: `{sp.sstr(c_)}`" for i, c_ in enumerate(q)]
    lines += ["", f"u = s2/s1 = `{sp.sstr(u_linear())}`", "", "## Q9 (9.1) residual", "", f"`{sp.sstr(q9()[0])}`", ""]
    lines += ["Proved:", ""] + [f"- {k}: {'yes' if ok else 'NO'}" for k, ok in all_facts().items()]
    return "\n".join(lines) + "\n"
