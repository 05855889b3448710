"""Message catalogue and hand-computation number formats (``--lang ru|en``).

Conventions
-----------
* Every text a step, sheet, key or verdict shows is a template in ``reference/lang/<lang>.json``
  (package data), looked up by key and filled with ``str.format``; code holds no prose.
* Numbers are formatted from their *exact* value (a Fraction, or an mpf read exactly), rounded
  half-even to a fixed number of decimals: Russian with a decimal comma (``-26,47739``),
  English with a point.  Angles in DMS: Russian in the seeds' style (``342°41'46",16``),
  English ``342°41'46.16"``.  Quarters: ``III четверть`` / ``quarter III``.
* Formatting is for display only; certified values stay in the JSON output.
"""

from __future__ import annotations

import json
from fractions import Fraction
from functools import lru_cache
from importlib import resources

import mpmath

from .angles import format_dms
from .errors import EOError
from .precision import fraction_of, fraction_text

LANGUAGES = ("ru", "en")


@lru_cache(maxsize=None)
def _load(lang: str) -> dict:
    if lang not in LANGUAGES:
        raise EOError("usage", f"unknown language {lang!r}; use one of {', '.join(LANGUAGES)}")
    text = resources.files("eo_reference").joinpath("lang", f"{lang}.json").read_text(encoding="utf-8")
    return json.loads(text)


def _exact(value) -> Fraction:
    if isinstance(value, Fraction):
        return value
    if isinstance(value, int):
        return Fraction(value)
    return fraction_of(mpmath.mpf(value))


class Catalogue:
    """Texts and number formats of one language."""

    def __init__(self, lang: str = "en"):
        self.lang = lang
        self.messages = _load(lang)

    def t(self, key: str, **fields) -> str:
        """The template ``key`` filled with ``fields``."""
        try:
            template = self.messages[key]
        except KeyError:
            raise KeyError(f"message {key!r} missing from the {self.lang} catalogue") from None
        return template.format(**fields)

    def sym(self, name: str) -> str:
        """How this language writes the quantity ``name`` (``r_(S−N)`` for ``rhumb``); the name itself without one."""
        key = "sym." + name
        return self.t(key) if key in self.messages else name

    def point(self, text: str) -> str:
        return text.replace(".", ",") if self.lang == "ru" else text

    def num(self, value, places: int) -> str:
        """A number rounded half-even to ``places`` decimals, in this language's notation."""
        return self.point(fraction_text(_exact(value), -places))

    def sig(self, value, digits: int = 6) -> str:
        """A number to ``digits`` significant digits; powers of ten written ·10⁻⁷ (ru) or e-7 (en)."""
        q = _exact(value)
        if q == 0:
            return "0"
        e = len(str(abs(q.numerator))) - len(str(q.denominator))
        while Fraction(10) ** e > abs(q):
            e -= 1
        while Fraction(10) ** (e + 1) <= abs(q):
            e += 1
        if -4 <= e < digits:
            return self.num(q, max(0, digits - 1 - e))
        mant = fraction_text(q / Fraction(10) ** e, -(digits - 1))
        if mant.lstrip("-").startswith("10"):
            e += 1
            mant = fraction_text(q / Fraction(10) ** e, -(digits - 1))
        if self.lang == "ru":
            sup = str(e).translate(str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹"))
            return f"{self.point(mant)}·10{sup}"
        return f"{mant}e{e}"

    def dms(self, degrees, places: int, normalise: bool = False) -> str:
        """DMS text, seconds to ``places`` decimals (exact rounding with carry)."""
        return format_dms(_exact(degrees), places, normalise=normalise, style="seed" if self.lang == "ru" else "ascii")

    def quarter(self, q: str) -> str:
        return self.t("quarter", q=q)
