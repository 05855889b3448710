"""Rotation matrices from angles and angles from matrices, for every registry convention.

Source: [L] Q2 (A = A_α·A_ω·A_κ and its direction cosines, the ``lecture-first-system``
convention) and Q9 (the angles from a1 … c3), the lecture (SOURCES.md); the registry is
described in DESIGN.md, "Conventions".

Conventions
-----------
* The registry (names, axes, frames, the direction each matrix maps, positive senses) and the
  matrices themselves come from ``eo_reference._generated.rotation`` (written by
  derivations/conventions.py); this module types no matrix.  Matrices are tuples of rows and act
  on column vectors.
* Angles are radians in, radians out.  Angles read back from a matrix lie in (−π, π] (a value
  within 10^(−digits/2) of −π is reported as +π, so that both precisions of a certification
  fall on the same side of the cut); the
  principal solution has its middle angle in [−π/2, π/2] (Tait–Bryan sequences) or [0, π]
  (proper Euler sequences); the second solution is (t1 + π, π − t2 or −t2, t3 + π).
* Gimbal lock — the middle angle at a pole, |cos t2| (Tait–Bryan) or |sin t2| (proper) below
  10^(−digits/2) — leaves only t1 ± t3 determined; the one solution returned has t3 = 0 and
  the result names the determined combination.
* A user's matrix is first checked (max |MᵀM − I| within the tolerance, det > 0:
  ``not-rotation`` otherwise) and then replaced by the nearest rotation (polar factor of its
  SVD), so that slightly rounded input gives well-defined angles.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import mpmath
from mpmath import mp

from ._generated import rotation as generated
from .errors import EOError
from .precision import ten_power

REGISTRY = generated.REGISTRY
#: the registry and the conventions of the software/textbook profiles (reference/profiles)
ALL = {**generated.REGISTRY, **generated.PROFILE_REGISTRY}
Matrix = tuple[tuple[mpmath.mpf, ...], ...]


def convention(name: str) -> dict:
    try:
        return ALL[name]
    except KeyError:
        raise EOError("unknown-convention", f"{name!r} is not a registry convention; see `eo-reference conventions`") from None


def matrix_from_angles(name: str, angles: Sequence[mpmath.mpf]) -> Matrix:
    """The published matrix of convention ``name`` (see its ``maps``) for three angles in radians."""
    conv = convention(name)
    if len(angles) != 3:
        raise EOError("usage", f"{name} takes 3 angles, got {len(angles)}")
    rows = getattr(generated, conv["matrix_function"])(*angles)
    return tuple(tuple(mpmath.mpf(v) for v in row) for row in rows)


def _wrap(a: mpmath.mpf) -> mpmath.mpf:
    """Reduce to (−π, π]."""
    if -3 <= a <= 3:     # floor((a + π)/2π) is exactly 0 there, and a − 0 is a rounded: the formula, without its cost
        return +a
    two_pi = 2 * mp.pi
    r = a - two_pi * mpmath.floor((a + mp.pi) / two_pi)
    if r <= -mp.pi + ten_power(-(mp.dps // 2)):
        r += two_pi   # −π, and what rounding puts next to it, is +π: one side of the cut at both precisions
    return r


@dataclass(frozen=True)
class AngleSolutions:
    solutions: list[tuple[mpmath.mpf, mpmath.mpf, mpmath.mpf]]
    gimbal_lock: str | None      # e.g. "alpha + kappa" when only that combination is determined


def angles_from_matrix(name: str, M: Sequence[Sequence[mpmath.mpf]]) -> AngleSolutions:
    """Every angle triple of convention ``name`` whose matrix is ``M`` (a rotation)."""
    conv = convention(name)
    e = conv["extraction"]

    def entry(spec):
        r, k, s = spec
        return s * M[r][k]

    m = entry(e["middle"])
    s1, c1 = entry(e["first"][0]), entry(e["first"][1])
    s3, c3 = entry(e["third"][0]), entry(e["third"][1])
    g = mpmath.sqrt(s1 * s1 + c1 * c1)
    proper = e["proper"]
    tiny = ten_power(-(mp.dps // 2))
    if g > tiny:
        t2 = mpmath.atan2(g, m) if proper else mpmath.atan2(m, g)
        first = (_wrap(mpmath.atan2(s1, c1)), t2, _wrap(mpmath.atan2(s3, c3)))
        second = (_wrap(first[0] + mp.pi), _wrap(-t2 if proper else mp.pi - t2), _wrap(first[2] + mp.pi))
        return AngleSolutions([first, second], None)
    pole = 0 if m > 0 else 1
    t2 = (mpmath.mpf(0) if pole == 0 else +mp.pi) if proper else (mp.pi / 2 if pole == 0 else -mp.pi / 2)
    ls, lc = e["lock_first"][pole]
    t1 = _wrap(mpmath.atan2(entry(ls), entry(lc)))
    k = e["lock_combination"][pole]
    a, _, c = conv["angles"]
    return AngleSolutions([(t1, t2, mpmath.mpf(0))], f"{a} {'+' if k > 0 else '−'} {c}")


def angles_naive(name: str, M: Sequence[Sequence[mpmath.mpf]]) -> tuple[mpmath.mpf, mpmath.mpf, mpmath.mpf] | None:
    """The per-element ("naive") angles of a matrix that need not be orthogonal: the middle angle
    as asin (Tait–Bryan) or acos (proper Euler) of its one entry, the outer angles as atan2 of
    their raw entries — what a textbook formula applied to a rounded matrix gives.  None when that
    entry exceeds 1 in magnitude (the formula has no real answer)."""
    conv = convention(name)
    e = conv["extraction"]

    def entry(spec):
        r, k, s = spec
        return s * mpmath.mpf(M[r][k])

    m = entry(e["middle"])
    if abs(m) > 1:
        return None
    t2 = mpmath.acos(m) if e["proper"] else mpmath.asin(m)
    t1 = _wrap(mpmath.atan2(entry(e["first"][0]), entry(e["first"][1])))
    t3 = _wrap(mpmath.atan2(entry(e["third"][0]), entry(e["third"][1])))
    return (t1, t2, t3)


def nearest_rotation(M: Sequence[Sequence[mpmath.mpf]], tolerance: mpmath.mpf) -> tuple[Matrix, mpmath.mpf]:
    """Check ``M`` is a rotation within ``tolerance`` (max |MᵀM − I|); return its polar factor and the defect."""
    A = mpmath.matrix([[mpmath.mpf(v) for v in row] for row in M])
    defect = max(abs(x) for x in (A.T * A - mpmath.eye(3)))
    if defect > tolerance:
        raise EOError("not-rotation", f"max |MᵀM − I| = {mpmath.nstr(defect, 3)} exceeds the tolerance {mpmath.nstr(tolerance, 3)}")
    if mpmath.det(A) <= 0:
        raise EOError("not-rotation", "det M is not positive: an improper matrix (a reflection) is no rotation")
    U, _, V = mpmath.svd_r(A)
    R = U * V
    return tuple(tuple(R[i, j] for j in range(3)) for i in range(3)), defect


#: most angle→matrix pairs of one ``conventions identify`` (each is tried under every convention; docs/limits.md)
MAX_PAIRS = 100


def check_tolerance(tolerance, field: str = "tolerance") -> None:
    """``out-of-range`` for a negative tolerance (nothing could match) or one of 1 or more (everything would)."""
    if not 0 <= tolerance < 1:
        raise EOError("out-of-range", f"{field}: {tolerance} lies outside [0, 1)")


def identify(pairs: Sequence[tuple[Sequence[mpmath.mpf], Matrix]], tolerance: mpmath.mpf) -> list[dict]:
    """Which conventions (as published, or transposed) turn every angle triple into its matrix.

    Returns every candidate with its worst entry deviation, best first; ``matches`` marks those
    within ``tolerance``.
    """
    out = []
    for name in REGISTRY:
        for variant in ("as published", "transposed"):
            worst = mpmath.mpf(0)
            for angles, M in pairs:
                R = matrix_from_angles(name, angles)
                for i in range(3):
                    for j in range(3):
                        ours = R[i][j] if variant == "as published" else R[j][i]
                        worst = max(worst, abs(ours - M[i][j]))
            out.append({"convention": name, "variant": variant, "worst": worst, "matches": worst <= tolerance})
    out.sort(key=lambda r: (r["worst"], r["convention"], r["variant"]))
    return out
