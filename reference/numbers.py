"""Decimal text -> exact rationals, the only way numbers enter the oracle.

Conventions
-----------
* A number is decimal text: optional sign, digits, an optional fraction after ``.`` (or a
  decimal comma, as in the seeds: ``-19,550``), an optional exponent ``e±N``.
  It becomes a :class:`fractions.Fraction` holding exactly the value written.
* JSON numbers in case files are read through their own text (:func:`loads_exact`), never
  through ``float``.
* Both are the reading layer's (:mod:`eo_reference.reading`: ASCII digits, length and exponent
  limits, duplicate keys and nesting refused); this module keeps their historical names.
* ``float`` and ``bool`` are refused everywhere on this path.
"""

from __future__ import annotations

from fractions import Fraction
from typing import Any

from .reading import JsonNumber, loads, parse_decimal

__all__ = ["JsonNumber", "last_place", "loads_exact", "parse_decimal"]


def loads_exact(text: str, source: Any = "<input>") -> Any:
    """JSON that keeps every number as its verbatim text: :func:`eo_reference.reading.loads`."""
    return loads(text, source)


def last_place(text: str) -> Fraction:
    """The unit of the last written place of decimal text: ``"1.250"`` → 1/1000.

    >>> last_place("1.250"), last_place("-12e3")
    (Fraction(1, 1000), Fraction(1, 1))
    """
    t = text.strip().lstrip("+-").split("e")[0].split("E")[0].replace(",", ".")
    return Fraction(1, 10 ** len(t.split(".")[1])) if "." in t else Fraction(1)
