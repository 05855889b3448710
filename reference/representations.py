"""Representations of a rotation and exact conversions between them (mpmath, any precision).

Conventions
-----------
* A matrix is a tuple of rows acting on column vectors; every representation here describes the
  same *active* rotation R (v ↦ R·v).
* Hamilton quaternion q = w + x·i + y·j + z·k with i² = j² = k² = ijk = −1; R(q) is the sandwich
  v ↦ q·v·q̄ (``reference._generated.rotation.matrix_from_quaternion``, derived by SymPy).  Orders:
  ``hamilton-wxyz`` (scalar first: COLMAP, Eigen's constructor), ``hamilton-xyzw`` (scalar last:
  scipy, ROS).  ``jpl-xyzw`` is the JPL convention (Trawny & Roumeliotis 2005; ij = −k, scalar
  last): the JPL quaternion with the same four numbers stands for R(q)ᵀ, so the JPL quaternion
  of R is (−x, −y, −z, w) of its Hamilton quaternion (w + xi + yj + zk).
* Double cover: q and −q are one rotation.  The canonical quaternion has w > 0; when w = 0
  (a half turn) its first non-zero vector component is positive.  Both signs are reported.
* Rotation vector r = θ·n (OpenCV's rvec, OpenSfM's rotation), θ = |r| in radians; the canonical
  one has θ ∈ [0, π].  At θ = π, r and −r are one rotation (the π boundary) and the canonical
  one has its first non-zero component positive; ``half_turn`` says so.  θ = 0 gives r = 0 with
  no axis (axis-angle reports axis null).
* Zero tests use a tolerance of 10^(−dps/2) of the working precision (so a value that is zero in
  exact arithmetic is treated as zero at both precisions of a certification).
"""

from __future__ import annotations

from typing import Sequence

import mpmath
from mpmath import mp

from ._generated import rotation as generated
from .errors import EOError

QUATERNION_ORDERS = ("hamilton-wxyz", "hamilton-xyzw", "jpl-xyzw")


def _tiny() -> mpmath.mpf:
    return mpmath.mpf(10) ** (-(mp.dps // 2))


def _rows(R) -> tuple:
    return tuple(tuple(mpmath.mpf(v) for v in row) for row in R)


def transpose(R) -> tuple:
    return tuple(tuple(R[j][i] for j in range(3)) for i in range(3))


def matmul(A, B) -> tuple:
    return tuple(tuple(mpmath.fsum(A[i][k] * B[k][j] for k in range(3)) for j in range(3)) for i in range(3))


def matvec(A, v) -> tuple:
    return tuple(mpmath.fsum(A[i][k] * v[k] for k in range(3)) for i in range(3))


def hamilton_wxyz(q: Sequence, order: str) -> tuple:
    """The Hamilton (w, x, y, z) of a quaternion given in ``order``."""
    if order not in QUATERNION_ORDERS:
        raise EOError("usage", f"unknown quaternion order {order!r}; use one of {', '.join(QUATERNION_ORDERS)}")
    if len(q) != 4:
        raise EOError("usage", f"a quaternion has 4 components, got {len(q)}")
    q = [mpmath.mpf(v) for v in q]
    if order == "hamilton-wxyz":
        return tuple(q)
    if order == "hamilton-xyzw":
        return (q[3], q[0], q[1], q[2])
    return (q[3], -q[0], -q[1], -q[2])


def from_hamilton_wxyz(q: Sequence, order: str) -> tuple:
    w, x, y, z = q
    if order == "hamilton-wxyz":
        return (w, x, y, z)
    if order == "hamilton-xyzw":
        return (x, y, z, w)
    if order == "jpl-xyzw":
        return (-x, -y, -z, w)
    raise EOError("usage", f"unknown quaternion order {order!r}; use one of {', '.join(QUATERNION_ORDERS)}")


def matrix_from_quaternion(q: Sequence, order: str = "hamilton-wxyz", tolerance: mpmath.mpf | None = None) -> tuple:
    """R of a unit quaternion; ``not-rotation`` if |q| differs from 1 by more than ``tolerance``."""
    w, x, y, z = hamilton_wxyz(q, order)
    n = mpmath.sqrt(w * w + x * x + y * y + z * z)
    tol = _tiny() if tolerance is None else tolerance
    if abs(n - 1) > tol:
        raise EOError("not-rotation", f"|q| = {mpmath.nstr(n, 8)} is not 1 within {mpmath.nstr(tol, 3)}: not a unit quaternion")
    return _rows(generated.matrix_from_quaternion(w, x, y, z))


def _canonical_sign(q: tuple) -> tuple:
    tiny = _tiny()
    for v in q:
        if abs(v) > tiny:
            return q if v > 0 else tuple(-c for c in q)
    return q


def quaternion_from_matrix(R) -> tuple:
    """The canonical Hamilton (w, x, y, z) of a rotation matrix (Shepperd's choice of the largest pivot)."""
    R = _rows(R)
    tr = R[0][0] + R[1][1] + R[2][2]
    cands = [tr, R[0][0], R[1][1], R[2][2]]
    k = max(range(4), key=lambda i: cands[i])
    if k == 0:
        s = 2 * mpmath.sqrt(1 + tr)
        q = (s / 4, (R[2][1] - R[1][2]) / s, (R[0][2] - R[2][0]) / s, (R[1][0] - R[0][1]) / s)
    elif k == 1:
        s = 2 * mpmath.sqrt(1 + R[0][0] - R[1][1] - R[2][2])
        q = ((R[2][1] - R[1][2]) / s, s / 4, (R[0][1] + R[1][0]) / s, (R[0][2] + R[2][0]) / s)
    elif k == 2:
        s = 2 * mpmath.sqrt(1 + R[1][1] - R[0][0] - R[2][2])
        q = ((R[0][2] - R[2][0]) / s, (R[0][1] + R[1][0]) / s, s / 4, (R[1][2] + R[2][1]) / s)
    else:
        s = 2 * mpmath.sqrt(1 + R[2][2] - R[0][0] - R[1][1])
        q = ((R[1][0] - R[0][1]) / s, (R[0][2] + R[2][0]) / s, (R[1][2] + R[2][1]) / s, s / 4)
    return _canonical_sign(q)


def rotation_vector_from_quaternion(q: Sequence) -> tuple[tuple, bool]:
    """(r, half_turn) for a unit Hamilton (w, x, y, z): r = θ·n with θ ∈ [0, π]."""
    w, x, y, z = _canonical_sign(tuple(mpmath.mpf(v) for v in q))
    s = mpmath.sqrt(x * x + y * y + z * z)
    if s <= _tiny():
        return (mpmath.mpf(0),) * 3, False
    theta = 2 * mpmath.atan2(s, w)
    return (theta * x / s, theta * y / s, theta * z / s), abs(w) <= _tiny()


def quaternion_from_rotation_vector(r: Sequence) -> tuple:
    r = [mpmath.mpf(v) for v in r]
    if len(r) != 3:
        raise EOError("usage", f"a rotation vector has 3 components, got {len(r)}")
    theta = mpmath.sqrt(mpmath.fsum(v * v for v in r))
    if theta == 0:
        return (mpmath.mpf(1), mpmath.mpf(0), mpmath.mpf(0), mpmath.mpf(0))
    s = mpmath.sin(theta / 2) / theta
    return (mpmath.cos(theta / 2), r[0] * s, r[1] * s, r[2] * s)


def matrix_from_rotation_vector(r: Sequence) -> tuple:
    return _rows(generated.matrix_from_quaternion(*quaternion_from_rotation_vector(r)))


def rotation_vector_from_matrix(R) -> tuple[tuple, bool]:
    return rotation_vector_from_quaternion(quaternion_from_matrix(R))


def axis_angle_from_matrix(R) -> tuple[tuple | None, mpmath.mpf]:
    """(unit axis or None for the identity, angle θ ∈ [0, π])."""
    r, _ = rotation_vector_from_matrix(R)
    theta = mpmath.sqrt(mpmath.fsum(v * v for v in r))
    if theta <= _tiny():
        return None, mpmath.mpf(0)
    return tuple(v / theta for v in r), theta


def matrix_from_axis_angle(axis: Sequence, angle) -> tuple:
    a = [mpmath.mpf(v) for v in axis]
    n = mpmath.sqrt(mpmath.fsum(v * v for v in a))
    if n == 0:
        raise EOError("out-of-range", "the rotation axis is the zero vector")
    return matrix_from_rotation_vector([v / n * mpmath.mpf(angle) for v in a])


def all_representations(R) -> dict:
    """Every representation of rotation matrix R (canonical choices, and the other quaternion sign)."""
    q = quaternion_from_matrix(R)
    r, half = rotation_vector_from_quaternion(q)
    axis, theta = axis_angle_from_matrix(R)
    return {"matrix": [list(row) for row in _rows(R)],
            "quaternion_hamilton_wxyz": list(q), "quaternion_hamilton_wxyz_other_sign": [-v for v in q],
            "quaternion_jpl_xyzw": list(from_hamilton_wxyz(q, "jpl-xyzw")),
            "rotation_vector": list(r), "half_turn": half,
            "axis": None if axis is None else list(axis), "angle": theta}
