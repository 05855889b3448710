"""Interval enclosures of the closed-form chains (mpmath's ``iv`` context), checking published digits.

The generated closed forms (rotation matrices, collinearity, the telescope offset) also exist
as interval twins (``reference/_generated/*_iv.py``).  Evaluated on intervals that contain the
exact inputs, they return intervals that contain the exact results — a proof, independent of
the two-precision certification, that a published value is right: it must lie within one unit
of its last place of the enclosure (the published value is the exact one rounded to that place).
"""

from __future__ import annotations

import contextlib
from fractions import Fraction
from typing import Sequence

from mpmath import iv

from ._generated import collinearity_iv, rotation_iv, telescope_iv
from .angles import ExactAngle
from .numbers import last_place, parse_decimal
from .rotation import convention


@contextlib.contextmanager
def _iv_digits(digits: int):
    """mpmath's iv context has no workdps: set its precision for the block and restore it."""
    saved = iv.prec
    iv.dps = digits
    try:
        yield
    finally:
        iv.prec = saved


def _interval(q: Fraction):
    return iv.mpf(q.numerator) / q.denominator


def _radians(a: ExactAngle):
    v = _interval(a.value)
    if a.unit == "rad":
        return v
    return v * iv.pi / (180 if a.unit == "deg" else 200)


def _raw_fraction(raw) -> Fraction:
    sign, man, exp, _ = raw
    value = Fraction(int(man)) * Fraction(2) ** int(exp)
    return -value if sign else value


def endpoints(interval) -> tuple[Fraction, Fraction]:
    """The exact endpoints of an interval."""
    lo, hi = interval._mpi_
    return _raw_fraction(lo), _raw_fraction(hi)


def contains(interval, published: str) -> bool:
    """Published decimal text within one unit of its last place of the interval."""
    value = parse_decimal(published)
    unit = last_place(published)
    lo, hi = endpoints(interval)
    return lo - unit <= value <= hi + unit


def rotation_matrix(name: str, angles: Sequence[ExactAngle], digits: int = 120):
    """Interval enclosure of the published matrix of ``name`` for exact angles."""
    conv = convention(name)
    with _iv_digits(digits):
        rows = getattr(rotation_iv, conv["matrix_function"])(*(_radians(a) for a in angles))
        return [[iv.mpf(v) for v in row] for row in rows]


def camera_offset(gamma: ExactAngle, nu_from: tuple[ExactAngle, ExactAngle], offset: Sequence[Fraction], digits: int = 120):
    """Enclosure of S − I (paper Table 3 turned with the telescope): ν = Mz − θ from (zenith place, zenith distance)."""
    with _iv_digits(digits):
        nu = _radians(nu_from[0]) - _radians(nu_from[1])
        return list(telescope_iv.camera_offset(_radians(gamma), nu, *(_interval(q) for q in offset)))


def image_from_object(name: str, position: Sequence[Fraction], angles: Sequence[ExactAngle], f: Fraction,
                      x0: Fraction, y0: Fraction, point: Sequence[Fraction], digits: int = 120):
    fn = getattr(collinearity_iv, f"image_from_object_{name.replace('-', '_')}")
    with _iv_digits(digits):
        return list(fn(*(_interval(q) for q in position), *(_radians(a) for a in angles),
                       _interval(f), _interval(x0), _interval(y0), *(_interval(q) for q in point)))
