"""Every formula the seeds print, transcribed exactly as printed (SymPy), damage noted, not repaired.

Conventions
-----------
* Symbols: ``al, om, ka`` for the lecture's α, ω and the swing angle, which the seed text
  prints variously as κ, χ and ℵ (transcription damage of the same slide symbol; noted per
  entry, never silently changed).  Image coordinates ``x, y``, ``z`` the third image
  coordinate (−f for the negative), ``f``, ``x0, y0``; object ``X, Y, Z``, centre ``XS, YS, ZS``.
* Where the seed text itself is damaged beyond reading as a formula (a lost ``&`` in a matrix
  row, a lost exponent), the transcription takes the most literal reading and says so in
  ``damage``.
* Each entry: ``ref`` (a stable label such as ``lecture.Q2.a_list``), ``printed`` (the text as
  it stands in the seed, in plain Unicode), ``expr`` (the SymPy form of exactly that) and
  ``damage`` (what the seed text visibly lost, or "").
"""

from __future__ import annotations

import sympy as sp

al, om, ka = sp.symbols("alpha omega kappa", real=True)
x, y, z, f, x0, y0 = sp.symbols("x y z f x0 y0", real=True)
X, Y, Z, XS, YS, ZS, H = sp.symbols("X Y Z XS YS ZS H", real=True)
xa, ya, xb, yb = sp.symbols("x_a y_a x_b y_b", real=True)
XA, YA, ZA, XB, YB, ZB = sp.symbols("X_A Y_A Z_A X_B Y_B Z_B", real=True)
k_, l_, L_ = sp.symbols("k l L", positive=True)
cos, sin = sp.cos, sp.sin
M = sp.Matrix

# ---- lecture Q2: elementary matrices -------------------------------------------------------
PI_ALPHA = M([[cos(al), sin(al), 0], [sin(al), -cos(al), 0], [0, 0, 1]])
PI_ALPHA_EQUATIONS = "x′ = x cos α + y sin α, y′ = x sin α − y cos α, z′ = z"
PI_OMEGA = M([[1, 0, 0], [0, cos(om), sin(om)], [0, sin(om), -cos(om)]])
PI_KAPPA = M([[cos(ka), 0, sin(ka)], [0, 1, 0], [sin(ka), 0, -cos(ka)]])

A_KAPPA_COSINES = M([[cos(ka), cos(sp.pi / 2 + ka), cos(sp.pi / 2)],
                     [cos(sp.pi / 2 - ka), cos(ka), cos(sp.pi / 2)],
                     [cos(sp.pi / 2), cos(sp.pi / 2), cos(0)]])
A_KAPPA = M([[cos(ka), -sin(ka), 0], [sin(ka), cos(ka), 0], [0, 0, 1]])
A_OMEGA = M([[1, 0, 0], [0, cos(om), -sin(om)], [0, sin(om), cos(om)]])
A_ALPHA_FIRST = M([[cos(al), 0, sin(al)], [0, 1, 0], [-sin(al), 0, cos(al)]])
A_ALPHA_SECOND = M([[cos(al), 0, -sin(al)], [0, 1, 0], [sin(al), 0, cos(al)]])   # "cos α & 0 − sin α"
A_ALPHA_OMEGA = M([[cos(al), -sin(al) * sin(om), -sin(al) * cos(om)],
                   [0, cos(om), -sin(om)],
                   [sin(al), cos(al) * sin(om), cos(al) * cos(om)]])

# Every printing of A_αω, each transcribed where it stands (Q2 twice in a row, Q4 once more).
A_ALPHA_OMEGA_PRINTINGS = (
    ("Q2", A_ALPHA_OMEGA),
    ("Q2 again", M([[cos(al), -sin(al) * sin(om), -sin(al) * cos(om)],
                        [0, cos(om), -sin(om)],
                        [sin(al), cos(al) * sin(om), cos(al) * cos(om)]])),
    ("Q4", M([[cos(al), -sin(al) * sin(om), -sin(al) * cos(om)],
              [0, cos(om), -sin(om)],
              [sin(al), cos(al) * sin(om), cos(al) * cos(om)]])),
)

A_LIST = {  # a1 … c3 (α, ω, χ)
    "a1": cos(al) * cos(ka) + sin(al) * sin(om) * sin(ka),
    "a2": -cos(al) * sin(ka) + sin(al) * sin(om) * cos(ka),
    "a3": sin(al) * cos(om),
    "b1": cos(om) * sin(ka),
    "b2": cos(om) * cos(ka),
    "b3": -sin(om),
    "c1": -sin(al) * cos(ka) + cos(al) * sin(om) * sin(ka),
    "c2": sin(al) * sin(ka) + cos(al) * sin(om) * cos(ka),
    "c3": cos(al) * cos(om),
}
A_LIST_Q4 = {  # the a1 … c3 list printed again in Q4, transcribed separately
    "a1": cos(al) * cos(ka) + sin(al) * sin(om) * sin(ka),
    "a2": -cos(al) * sin(ka) + sin(al) * sin(om) * cos(ka),
    "a3": sin(al) * cos(om),
    "b1": cos(om) * sin(ka),
    "b2": cos(om) * cos(ka),
    "b3": -sin(om),
    "c1": -sin(al) * cos(ka) + cos(al) * sin(om) * sin(ka),
    "c2": sin(al) * sin(ka) + cos(al) * sin(om) * cos(ka),
    "c3": cos(al) * cos(om),
}
A_LIST_PRINTINGS = (("Q2", A_LIST), ("Q4", A_LIST_Q4))
A_POSITIONS = {n: (i, j) for n, (i, j) in zip(A_LIST, [(i, j) for i in range(3) for j in range(3)])}

AIJ_LIST = {  # a11 … a33 (α, ω, ℵ), first printing
    "a11": cos(al) * cos(ka), "a12": -cos(al) * sin(ka), "a13": sin(al),
    "a21": sin(om) * sin(al) * cos(ka) + cos(om) * sin(ka),
    "a22": -sin(om) * sin(al) * sin(ka) + cos(om) * cos(ka),
    "a23": -sin(om) * cos(al),
    "a31": -cos(om) * sin(al) * cos(ka) + sin(om) * sin(ka),
    "a32": cos(om) * sin(al) * sin(ka) + sin(om) * cos(ka),
    "a33": cos(om) * cos(al),
}
AIJ_LIST_SECOND = {k: v.subs(ka, al) for k, v in AIJ_LIST.items()}   # second printing: ℵ read as α

# ---- lecture Q4: image -> space, small angles, inverse ---------------------------------
FIRST_ORDER = {"X′": x - y * ka - z * al, "Y′": y + x * ka - z * om, "Z′": z + x * al + y * om}
SECOND_ORDER = {
    "a1": 1 - al**2 / 2 - ka**2 / 2, "a2": -ka + al * om, "a3": al,
    "b1": ka, "b2": 1 - om**2 / 2 - ka**2 / 2, "b3": -om,
    "c1": -al + om * ka, "c2": al * ka + om, "c3": 1 - al**2 / 2 - om**2 / 2,
}

# ---- lecture Q5 ---------------------------------------------------------------------------
a1, a2, a3, b1, b2, b3, c1, c2, c3 = sp.symbols("a1 a2 a3 b1 b2 b3 c1 c2 c3", real=True)
Q5_MATRIX_4 = M([[a1, a2, a3], [b1, b2, b3], [c1, c2, c2]])   # "(4)": third row printed c1 c2 c2
Q5_FORWARD_X = XS + (Z - ZS) * (a1 * (x - x0) + a2 * (y - y0) - a3 * f) / (c1 * (x - x0) + c2 * (y - y0) - c3 * f)
Q5_FORWARD_Y = YS + (Z - ZS) * (b1 * (x - x0) + b2 * (y - y0) - b3 * f) / (c1 * (x - x0) + c2 * (y - y0) - c3 * f)
Q5_FORWARD_X_H = XS - H * (a1 * (x - x0) + a2 * (y - y0) - a3 * f) / (c1 * (x - x0) + c2 * (y - y0) - c3 * f)
dX, dY, dZ = X - XS, Y - YS, Z - ZS
Q5_INVERSE_X = x0 + f * (a1 * dX + b1 * dY + c1 * dZ) / (a3 * dX + b3 * dY + c3 * dZ)
Q5_INVERSE_Y = y0 + f * (a2 * dX + b2 * dY + c2 * dZ) / (a3 * dX + b3 * dY + c3 * dZ)

# ---- lecture Q6 ---------------------------------------------------------------------------
x_h, y_h = sp.symbols("x0_h y0_h", real=True)   # the printed x⁰, y⁰ of the horizontal image
Q6_HORIZONTAL_X = H * x_h / f
Q6_TRANSFORM_X_FIRST = -H * (x * a1 + y * a2 + z * a3) / (x * c1 + x * c2 + z * c3)   # "x c1 + x c2"
Q6_TRANSFORM_X0 = -f * (x * a1 + y * a2 + z * a3) / (x * c1 + y * c2 + z * c3)
Q6_TRANSFORM_Y0 = -f * (x * b1 + y * b2 + z * b3) / (x * c1 + y * c2 + z * c3)

# ---- lecture Q9 ---------------------------------------------------------------------------
Q9_LA = sp.sqrt((xa - x0) ** 2 + (ya - y0) + f**2)      # (9.2) as printed: (y − y0) without its square
Q9_LA_INTENDED = sp.sqrt((xa - x0) ** 2 + (ya - y0) ** 2 + f**2)
Q9_91_LEFT_NUMERATOR = xa * xb + ya * yb + f**2
Q9_93 = {"X": (X - XS) * k_ - (a1 * x + a2 * y - a3 * f),
         "Y": (Y - YS) * k_ - (b1 * x + b2 * y - b3 * f),
         "Z": (Z - ZS) * k_ - (c1 * x + c2 * y - c3 * f)}
# "Для двух опорных точек A и B можно составить одно уравнение вида (9.2)": the formula the
# sentence points to, and the points each numbered formula involves (its image-coordinate symbols)
Q9_TWO_POINT_SENTENCE = "for two control points A and B one equation of the form (9.2) can be written"
Q9_TWO_POINT_REFERENCE = "(9.2)"
Q9_NUMBERED = {"(9.1)": Q9_91_LEFT_NUMERATOR, "(9.2)": Q9_LA}

# Q5, figure 31 caption: each vector, and the point it is said to be "relative to" (its origin)
Q5_VECTOR_CAPTIONS = (  # (vector from, to, point the caption names as the origin)
    ("O", "S", "O"),    # |OS| = Rs — the position of S relative to O
    ("O", "M", "S"),    # |OM| = RM — "the position of M relative to S"
    ("S", "M", "S"),    # |SM| = R — the position of M relative to S
)

Q9_ANGLES = {"alpha": sp.atan(a3 / c3), "omega": sp.asin(-b3), "alpha (sic)": sp.atan(b1 / b2)}

# ---- the paper ----------------------------------------------------------------------------
A_, B_, C_, D_, l_i = sp.symbols("A B C D l", real=True)
Xi, Yi, Zi = sp.symbols("X_i Y_i Z_i", real=True)
dXsn, dYsn = sp.symbols("dX dY", real=True)
gamma_i, gamma_Y, gamma_YV, d_alpha, nu, Mz, theta, d_omega = sp.symbols(
    "gamma_i gamma_Y gamma_YV d_alpha nu Mz theta d_omega", real=True)
PAPER_1 = A_ * Xi + B_ * Yi + C_ * Zi + D_                      # "= 0"; the text calls it a straight line
PAPER_1_POINTS_CLAIMED = 4                                       # "four unknowns ... we need four points"
PAPER_2 = (A_ * Xi + B_ * Yi + C_ * Zi + D_) / sp.sqrt(A_**2 + B_**2 + C_**2)
PAPER_3 = M([XS - A_ * l_i, YS - B_ * l_i, ZS - C_ * l_i])
PAPER_4 = sp.atan(dYsn / dXsn)
PAPER_5 = gamma_i - gamma_Y
PAPER_6 = gamma_YV + d_alpha
PAPER_7 = Mz - theta
PAPER_8 = nu - d_omega


# The paper's printed figures are transcribed once, in reference/printed.py (the seed's text, decimal
# commas and all); they are read here as exact rationals rather than typed a second time.
def _q(fraction) -> sp.Rational:
    return sp.Rational(fraction.numerator, fraction.denominator)


def _printed_number(text: str) -> sp.Rational:
    from eo_reference.numbers import parse_decimal
    return _q(parse_decimal(text))


def _printed_dms(text: str) -> sp.Rational:
    from eo_reference.angles import parse_dms
    return _q(parse_dms(text))


def _paper():
    from eo_reference import printed   # a leaf module: readable before reference/_generated exists
    return printed


# Table 6: its caption promises γ_357, θ_357 and the computed vertical angle ν^357; its rows
TABLE_6_CAPTION_SYMBOLS = ("gamma", "theta", "nu")
TABLE_6_ROWS = tuple(k for k, _ in _paper().TABLE_6)

TABLE_1 = tuple(tuple(_printed_number(c) for c in xyz) for _, xyz in _paper().TABLE_1)
TABLE_2 = {k: _printed_number(v) for k, v in _paper().TABLE_2}
TABLE_7_S = tuple(_printed_number(_paper().T7[k]) for k in ("X_S", "Y_S", "Z_S"))
TABLE_7_ARITHMETIC = {   # the figures Table 7 combines, as printed
    "gamma_357": _printed_dms(_paper().T6["gamma"]), "gamma_Y": _printed_dms(_paper().T7["gamma_Y"]),
    "gamma_YV": _printed_dms(_paper().T7["gamma_YV"]), "d_alpha": _printed_dms(_paper().T5["d_alpha"]),
    "alpha": _printed_dms(_paper().T7["alpha"]), "nu": _printed_dms(_paper().T7["nu"]),
    "d_omega": _printed_dms(_paper().T5["d_omega"]), "omega": _printed_dms(_paper().T7["omega"]),
    "theta": _printed_dms(_paper().T6["theta"]),
}
