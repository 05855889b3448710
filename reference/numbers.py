"""Decimal text -> exact rationals, the only way numbers enter the oracle.

Conventions
-----------
* A number is decimal text: optional sign, digits, an optional fraction after ``.`` (or a
  decimal comma, as in the seeds: ``-19,550``), an optional exponent ``e±N``.
  It becomes a :class:`fractions.Fraction` holding exactly the value written.
* JSON numbers in case files are read through their own text (:func:`loads_exact`), never
  through ``float``.
* ``float`` and ``bool`` are refused everywhere on this path.
"""

from __future__ import annotations

import json
import re
from fractions import Fraction
from typing import Any

from .errors import EOError
from .precision import text_int

_DECIMAL = re.compile(r"^\s*([+-]?)(\d+)(?:[.,](\d*))?(?:[eE]([+-]?\d+))?\s*$|^\s*([+-]?)[.,](\d+)(?:[eE]([+-]?\d+))?\s*$")


class JsonNumber(str):
    """The verbatim text of a JSON number (a ``str``, so schemas see a string)."""


def loads_exact(text: str) -> Any:
    """``json.loads`` that keeps every JSON number as its verbatim text."""
    return json.loads(text, parse_float=JsonNumber, parse_int=JsonNumber, parse_constant=_reject_constant)


def _reject_constant(name: str) -> Any:
    raise EOError("bad-case", f"{name} is not a number")


def last_place(text: str) -> Fraction:
    """The unit of the last written place of decimal text: ``"1.250"`` → 1/1000."""
    t = text.strip().lstrip("+-").split("e")[0].split("E")[0].replace(",", ".")
    return Fraction(1, 10 ** len(t.split(".")[1])) if "." in t else Fraction(1)


def parse_decimal(text: Any, field: str = "value") -> Fraction:
    """Exact value of decimal text; ``number-syntax`` naming ``field`` if it is not one.

    >>> parse_decimal("-19,550")
    Fraction(-391, 20)
    >>> parse_decimal("3.02254e-7")
    Fraction(151127, 500000000000)
    """
    if isinstance(text, Fraction):
        return text
    if isinstance(text, int) and not isinstance(text, bool):
        return Fraction(text)
    if not isinstance(text, str):
        raise EOError("number-syntax", f"{field}: expected a decimal string, got {type(text).__name__} {text!r}")
    m = _DECIMAL.match(text)
    if not m:
        raise EOError("number-syntax", f"{field}: {text!r} is not a decimal number")
    if m.group(2) is not None:
        sign, whole, frac, exp = m.group(1), m.group(2), m.group(3) or "", m.group(4)
    else:
        sign, whole, frac, exp = m.group(5), "0", m.group(6), m.group(7)
    value = Fraction(text_int(whole + frac), 10 ** len(frac))
    if exp:
        e = int(exp)
        if abs(e) > 400:
            raise EOError("number-syntax", f"{field}: exponent of {text!r} is out of range")
        value *= Fraction(10) ** e
    return -value if sign == "-" else value
