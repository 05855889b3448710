"""The façade plane: fits, signed distance (paper (2)) and foot of the perpendicular (paper (3)).

Source: [P] (1)–(3) and Table 2, the paper (SOURCES.md).

Conventions
-----------
* A plane is ``A·X + B·Y + C·Z + D = 0`` (paper (1)) in the coordinates of the points
  (the paper's conditional instrument system, metres).  Fitted planes carry a unit normal
  ``(A, B, C)``, so ``A·X + B·Y + C·Z + D`` *is* the signed distance.
* Sign rule: with a reference point (the camera centre S) the normal is turned so that S
  has a positive signed distance, i.e. the normal points from the façade towards the camera;
  without one, so that ``D > 0`` (the origin on the positive side), and if ``D = 0`` so that
  the first non-zero component of the normal is positive.
* The reference fit is orthogonal (total) least squares: the plane through the centroid
  whose normal is the eigenvector of the scatter matrix with the least eigenvalue; it
  minimises the sum of squared perpendicular distances and does not depend on how the axes
  are named.  The algebraic fits of :data:`ALTERNATIVE_METHODS` are kept to establish which
  method the paper used.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import mpmath
from mpmath import mp

from .errors import EOError

Vector = Sequence[mpmath.mpf]

#: fit name -> what it minimises
METHODS = {
    "orthogonal": "total least squares: sum of squared perpendicular distances",
    "ols-y": "ordinary least squares of Y = a·X + b·Z + d (errors in Y only)",
    "ols-x": "ordinary least squares of X = a·Y + b·Z + d (errors in X only)",
    "ols-z": "ordinary least squares of Z = a·X + b·Y + d (errors in Z only)",
    "fixed-d": "least squares of A·X + B·Y + C·Z = -1 (D fixed at 1), then normalised",
}
ALTERNATIVE_METHODS = tuple(m for m in METHODS if m != "orthogonal")


@dataclass(frozen=True)
class Plane:
    """A fitted plane with unit normal ``(A, B, C)`` and offset ``D``."""

    A: mpmath.mpf
    B: mpmath.mpf
    C: mpmath.mpf
    D: mpmath.mpf
    method: str

    @property
    def coefficients(self) -> tuple[mpmath.mpf, mpmath.mpf, mpmath.mpf, mpmath.mpf]:
        return (self.A, self.B, self.C, self.D)


def _dot(a: Vector, b: Vector) -> mpmath.mpf:
    return mpmath.fsum(x * y for x, y in zip(a, b))


def _check_points(points: Sequence[Vector]) -> None:
    if len(points) < 3:
        raise EOError("too-few-points", f"a plane needs at least 3 points, got {len(points)}")


def _orient(normal: list[mpmath.mpf], D: mpmath.mpf, towards: Vector | None) -> tuple[list[mpmath.mpf], mpmath.mpf]:
    if towards is not None:
        s = _dot(normal, towards) + D
        flip = s < 0
    elif D != 0:
        flip = D < 0
    else:
        flip = next(x for x in normal if x != 0) < 0
    if flip:
        return [-x for x in normal], -D
    return normal, D


def fit_plane(points: Sequence[Vector], method: str = "orthogonal", towards: Vector | None = None) -> Plane:
    """Fit a plane to >= 3 points — paper (1), "by least squares" (paper Table 2).

    ``points``: coordinates in metres (mpf).  ``towards``: the point that must have a positive
    signed distance (the camera centre).  Raises ``too-few-points`` and ``degenerate-plane``
    (coincident or collinear points: the scatter matrix has rank < 2).
    """
    _check_points(points)
    if method not in METHODS:
        raise EOError("usage", f"unknown plane-fit method {method!r}; use one of {', '.join(METHODS)}")
    n = len(points)
    centroid = [mpmath.fsum(p[i] for p in points) / n for i in range(3)]
    scatter = mpmath.matrix(3, 3)
    for p in points:
        d = [p[i] - centroid[i] for i in range(3)]
        for i in range(3):
            for j in range(3):
                scatter[i, j] += d[i] * d[j]
    eigenvalues, vectors = mp.eigsy(scatter)
    order = sorted(range(3), key=lambda k: eigenvalues[k])
    smallest, middle, largest = (eigenvalues[k] for k in order)
    # Rank test at half the working digits: exact-data rank deficiency leaves eigenvalues at
    # the rounding level (~10**-dps relative), a real plane leaves them far above 10**-(dps/2).
    tiny = mpmath.mpf(10) ** (-(mp.dps // 2))
    scale = max([abs(x) for p in points for x in p] + [mpmath.mpf(1)]) ** 2
    if largest <= scale * tiny:
        raise EOError("degenerate-plane", f"the {n} points coincide: they do not determine a plane")
    if middle <= largest * tiny:
        raise EOError("degenerate-plane", f"the {n} points are collinear: they do not determine a plane")
    if method == "orthogonal":
        normal = [vectors[i, order[0]] for i in range(3)]
        norm = mpmath.sqrt(_dot(normal, normal))
        normal = [x / norm for x in normal]
        D = -_dot(normal, centroid)
    elif method == "fixed-d":
        design = mpmath.matrix([[p[0], p[1], p[2]] for p in points])
        rhs = mpmath.matrix([-1] * n)
        sol = mpmath.lu_solve(design.T * design, design.T * rhs)
        norm = mpmath.sqrt(sol[0] ** 2 + sol[1] ** 2 + sol[2] ** 2)
        normal, D = [sol[i] / norm for i in range(3)], 1 / norm
    else:
        dependent = {"ols-x": 0, "ols-y": 1, "ols-z": 2}[method]
        free = [i for i in range(3) if i != dependent]
        design = mpmath.matrix([[p[free[0]], p[free[1]], 1] for p in points])
        rhs = mpmath.matrix([p[dependent] for p in points])
        a, b, d = mpmath.lu_solve(design.T * design, design.T * rhs)
        raw = [mpmath.mpf(0)] * 3
        raw[free[0]], raw[free[1]], raw[dependent] = a, b, mpmath.mpf(-1)
        norm = mpmath.sqrt(_dot(raw, raw))
        normal, D = [x / norm for x in raw], d / norm
    normal, D = _orient(normal, D, towards)
    return Plane(normal[0], normal[1], normal[2], D, method)


def plane_value(coefficients: Sequence[mpmath.mpf], point: Vector) -> mpmath.mpf:
    """Left-hand side of paper (1), ``A·X + B·Y + C·Z + D``, unnormalised."""
    A, B, C, D = coefficients
    return _dot((A, B, C), point) + D


def signed_distance(coefficients: Sequence[mpmath.mpf], point: Vector) -> mpmath.mpf:
    """Signed distance l = (A·X + B·Y + C·Z + D)·λ, λ = 1/√(A²+B²+C²) — paper (2)."""
    A, B, C, _ = coefficients
    return plane_value(coefficients, point) / mpmath.sqrt(A * A + B * B + C * C)


def foot_paper(coefficients: Sequence[mpmath.mpf], point: Vector) -> list[mpmath.mpf]:
    """Foot of the perpendicular as printed: X_N = X_S − A·l, … — paper (3).

    Exact only when (A, B, C) is a unit vector; with the printed Table 2 coefficients
    (A²+B²+C² = 1.0000000638…) it is what the paper computed.
    """
    l = signed_distance(coefficients, point)
    return [point[i] - coefficients[i] * l for i in range(3)]


def foot(plane: Plane, point: Vector) -> list[mpmath.mpf]:
    """Orthogonal projection of ``point`` on ``plane`` (unit normal): N = S − n·l — paper (3)."""
    return foot_paper(plane.coefficients, point)


def residuals(coefficients: Sequence[mpmath.mpf], points: Sequence[Vector]) -> list[mpmath.mpf]:
    """Signed perpendicular distance of each point from the plane, metres — paper (2)."""
    return [signed_distance(coefficients, p) for p in points]
