"""Angles: degrees-minutes-seconds text, normalisation, rhumb and quarter.

Source: [P] (4), the rhumb and its quarter, and the paper's DMS style (SOURCES.md); described in
DESIGN.md, "Angles".

Conventions
-----------
* Internally angles are radians (mpf at the working precision).  Degrees, DMS and gon are
  formats at the edges.  An angle read from text is kept exact (:class:`ExactAngle`, a
  Fraction in its own unit) until it is needed in radians.
* DMS text accepted (all exact; seconds' decimals may use a point or a comma):
  the seeds' style ``241°20'44",7`` and ``342°20'07,961"``, and ASCII ``241 20 44.7``,
  ``241°20'44.7"``, ``241d20m44.7s``; a leading sign; the last component given may carry a
  fraction (``241.5°``, ``20°30.5'``).  Minutes and seconds must be below 60
  (``dms-syntax`` otherwise).
* DMS output rounds the *exact* value half-even to the requested decimal of a second, then
  carries (59.9995″ at three places becomes the next minute), and with ``normalise`` maps
  360°00′00″ to 0°.
* Directions in the plane follow the geodetic habit of the paper: a direction angle is
  counted from the +X axis towards the +Y axis, 0 <= angle < 360°; its rhumb is the acute
  angle from the nearer end of the X axis.  Whether +X -> +Y is clockwise seen from above
  (a geodetic, left-handed X-north/Y-east frame) depends only on how the axes are drawn;
  the arithmetic is the same.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from fractions import Fraction
from typing import Sequence

import mpmath
from mpmath import mp

from .errors import EOError
from .reading import check_length, exact_digits, parse_decimal, where
from .precision import Certified, fraction_of, int_text, to_mpf

UNITS = ("dms", "deg", "rad", "gon")
#: largest magnitude of an input angle, in turns (docs/limits.md): 1000 turns = 360,000°
MAX_TURNS = 1000

_SEC = r"(?:\"|″|”|''|s)"
_MIN = r"(?:'|′|’|m)"
_DEG = r"(?:°|º|d)"
_MARKED = re.compile(
    rf"""^(?P<sign>[+-]?)[ \t]*(?P<d>[0-9]+)(?:[.,](?P<df>[0-9]+))?[ \t]*{_DEG}[ \t]*
    (?:(?P<m>[0-9]+)(?:[.,](?P<mf>[0-9]+))?[ \t]*{_MIN}[ \t]*
       (?:(?P<s>[0-9]+)(?:[.,](?P<sf>[0-9]+))?[ \t]*{_SEC}(?:[.,](?P<sf2>[0-9]+))?[ \t]*)?
    )?\Z""",
    re.VERBOSE,
)
# ASCII digits and blanks only: Python's digit and space classes also match Arabic-Indic, fullwidth, Persian … digits
_SPACED = re.compile(r"^(?P<sign>[+-]?)(?P<d>[0-9]+)[ \t]+(?P<m>[0-9]+)(?:[ \t]+(?P<s>[0-9]+)(?:[.,](?P<sf>[0-9]+))?)?\Z")


@dataclass(frozen=True)
class ExactAngle:
    """An angle exactly as written: a rational number of ``unit`` (deg, rad or gon)."""

    value: Fraction
    unit: str = "deg"

    def radians(self) -> mpmath.mpf:
        """The angle in radians at the working precision."""
        v = to_mpf(self.value)
        if self.unit == "rad":
            return v
        if self.unit == "deg":
            return v * mp.pi / 180
        if self.unit == "gon":
            return v * mp.pi / 200
        raise ValueError(self.unit)

    def degrees(self) -> Fraction:
        if self.unit == "deg":
            return self.value
        if self.unit == "gon":
            return self.value * Fraction(9, 10)
        raise ValueError("a radian value has no exact degree form")


def parse_dms(text: object, field: str = "angle") -> Fraction:
    """Exact degrees of DMS text (see module conventions); ``dms-syntax`` if it is not.

    >>> parse_dms('241°20\\'44",7') == 241 + Fraction(20, 60) + Fraction(447, 36000)
    True
    >>> parse_dms("241d20m44.7s") == parse_dms("241 20 44.7")
    True
    """
    if not isinstance(text, str):
        raise EOError("dms-syntax", f"{where(text, field)}: expected DMS text, got {type(text).__name__} {text!r}")
    check_length(text, field)
    t = text.strip(" \t\r\n")
    m = _MARKED.match(t) or _SPACED.match(t)
    if not m:
        raise EOError("dms-syntax", f"{where(text, field)}: {text!r} is not degrees-minutes-seconds text "
                      "(ASCII digits)")
    g = m.groupdict()
    sf = g.get("sf")
    if g.get("sf2"):
        if sf:
            raise EOError("dms-syntax", f"{where(text, field)}: {text!r} has two fractions of a second")
        sf = g["sf2"]
    if g.get("df") and g.get("m") is not None:
        raise EOError("dms-syntax", f"{where(text, field)}: {text!r}: only the last component may have a fraction")
    if g.get("mf") and g.get("s") is not None:
        raise EOError("dms-syntax", f"{where(text, field)}: {text!r}: only the last component may have a fraction")
    degrees = exact_digits(g["d"], g.get("df"))
    minutes = exact_digits(g["m"], g.get("mf")) if g.get("m") is not None else Fraction(0)
    seconds = exact_digits(g["s"], sf) if g.get("s") is not None else Fraction(0)
    if minutes >= 60:
        raise EOError("dms-syntax", f"{where(text, field)}: {text!r}: minutes must be below 60")
    if seconds >= 60:
        raise EOError("dms-syntax", f"{where(text, field)}: {text!r}: seconds must be below 60")
    value = degrees + minutes / 60 + seconds / 3600
    return -value if g["sign"] == "-" else value


def parse_angle(text: object, unit: str = "dms", field: str = "angle") -> ExactAngle:
    """An angle in ``unit`` (dms, deg, rad, gon) from text, kept exact; ``out-of-range`` beyond
    :data:`MAX_TURNS` turns."""
    if unit == "dms":
        angle = ExactAngle(parse_dms(text, field), "deg")
    elif unit in ("deg", "rad", "gon"):
        angle = ExactAngle(parse_decimal(text, field), unit)   # a decimal: number-syntax, not dms-syntax
    else:
        raise EOError("usage", f"unknown angle unit {unit!r}; use one of {', '.join(UNITS)}")
    check_turns(angle.value, angle.unit, text, field)
    return angle


#: one turn in each unit, exact; 710/113 > 2π: a generous bound in radians
TURN = {"deg": 360, "gon": 400, "rad": Fraction(710, 113)}


def check_turns(value: Fraction, unit: str, text: object, field: str) -> None:
    """``out-of-range`` for an angle of ``value`` ``unit`` (deg, rad, gon) beyond :data:`MAX_TURNS` turns."""
    if abs(value) > MAX_TURNS * TURN[unit]:
        raise EOError("out-of-range", f"{where(text, field)}: {text!r} is more than {MAX_TURNS} turns (docs/limits.md)")


def check_rotation_vector(values: Sequence[Fraction], field: str) -> None:
    """``out-of-range`` for a rotation vector (radians) whose length, its angle, exceeds :data:`MAX_TURNS` turns."""
    if sum(v * v for v in values) > (MAX_TURNS * TURN["rad"]) ** 2:
        raise EOError("out-of-range", f"{field}: the rotation vector's length (its angle in radians) is more than "
                                      f"{MAX_TURNS} turns (docs/limits.md)")


def check_domain(angle: ExactAngle, field: str, low_deg, high_deg, closed_high: bool = False) -> None:
    """``out-of-range`` unless low <= angle < high degrees (<= high with ``closed_high``); exact for
    degrees and gon, at the working precision for radians."""
    if angle.unit == "rad":
        value = angle.radians() * 180 / mp.pi
    else:
        value = angle.degrees()
    ok = low_deg <= value and (value <= high_deg if closed_high else value < high_deg)
    if not ok:
        bracket = "]" if closed_high else ")"
        raise EOError("out-of-range", f"{field}: {mpmath.nstr(to_mpf(value) if isinstance(value, Fraction) else value, 12)}° "
                      f"lies outside [{low_deg}°, {high_deg}°{bracket}")


def format_dms(degrees: Fraction | mpmath.mpf, places: int = 3, normalise: bool = False, style: str = "ascii") -> str:
    """DMS text of an exact angle, seconds rounded half-even to ``places`` decimals, with carry.

    ``style`` ``ascii`` gives ``342°41'46.161"``; ``seed`` gives the seeds' ``342°41'46",161``.

    >>> format_dms(Fraction(599995, 10**4) / 3600, 3)   # 0°00'59.9995"
    '0°01\\'00.000"'
    """
    if isinstance(degrees, mpmath.mpf):
        degrees = fraction_of(degrees)
    scale = 10**places
    total = degrees * 3600 * scale
    q, r = divmod(total.numerator, total.denominator)
    twice = 2 * r
    if twice > total.denominator or (twice == total.denominator and q % 2 == 1):
        q += 1
    if normalise:
        q %= 360 * 3600 * scale
    sign = "-" if q < 0 else ""
    q = abs(q)
    whole_seconds, frac = divmod(q, scale)
    d, rem = divmod(whole_seconds, 3600)
    m, s = divmod(rem, 60)
    frac_text = int_text(frac).rjust(places, "0") if places > 0 else ""
    if style == "seed":
        tail = f'{s:02d}"' + (f",{frac_text}" if places > 0 else "")
    else:
        tail = f"{s:02d}" + (f".{frac_text}" if places > 0 else "") + '"'
    return f"{sign}{d}°{m:02d}'{tail}"


def normalise(rad: mpmath.mpf) -> mpmath.mpf:
    """The angle reduced to [0, 2π)."""
    two_pi = 2 * mp.pi
    r = rad - two_pi * mpmath.floor(rad / two_pi)
    if r >= two_pi:
        r -= two_pi
    if r < 0:
        r += two_pi
    return r


class AngleValue(dict):
    """An angle result: ``{"rad": mpf, "deg": mpf}``, both computed at the working precision.

    The dict form lets :func:`eo_reference.precision.certify` certify each representation; ``circular``
    tells it to compare the two precisions' values on the circle (an angle at ±180° may land on either
    side of the cut, e.g. κ = 180° solved from data exact to 40 digits: −π + 10⁻³¹ at 80 digits, +π at 40).
    """

    circular = True


def angle_value(rad: mpmath.mpf) -> AngleValue:
    return AngleValue(rad=rad, deg=rad * 180 / mp.pi)


def render_angle(angle: AngleValue, places: int | None = None, normalise_dms: bool = False) -> dict:
    """A certified :class:`AngleValue` as ``{"deg", "rad", "dms"}`` decimal strings.

    The DMS seconds get as many decimals as the certified degrees allow (the degree error
    times 3600 stays below a tenth of the last second's unit), or ``places`` if given.
    """
    deg: Certified = angle["deg"]
    if places is None:
        places = max(0, -(deg.place + 4))
    return {
        "deg": deg.text,
        "rad": angle["rad"].text,
        "dms": format_dms(deg.value, places, normalise=normalise_dms),
    }


@dataclass(frozen=True)
class Direction:
    """A plane direction from increments (paper (4)): rhumb, quarter, direction angle.

    ``quarter`` is "I".."IV" by the direction angle's range [0°,90°), [90°,180°), [180°,270°),
    [270°,360°); ``axis`` names the axis ("+X", "+Y", "-X", "-Y") when the direction lies on
    one (then the rhumb is 0° or 90° and the quarter is the one the range rule gives).
    """

    rhumb: mpmath.mpf
    quarter: str
    direction: mpmath.mpf
    axis: str | None


def direction_from_increments(dX: mpmath.mpf, dY: mpmath.mpf) -> Direction:
    """Rhumb r = arctg(|ΔY/ΔX|) and quarter by the geodetic rule — paper (4).

    Quarter I: ΔX>0, ΔY>0, direction = r; II: ΔX<0, ΔY>0, 180°−r; III: ΔX<0, ΔY<0, 180°+r;
    IV: ΔX>0, ΔY<0, 360°−r.  Axis directions are decided explicitly; a zero increment in both
    is ``undefined-direction``.
    """
    pi = mp.pi
    if dX == 0 and dY == 0:
        raise EOError("undefined-direction", "both coordinate increments are zero: the direction is undefined")
    if dY == 0:
        return Direction(mpmath.mpf(0), "I" if dX > 0 else "III", mpmath.mpf(0) if dX > 0 else +pi, "+X" if dX > 0 else "-X")
    if dX == 0:
        return Direction(pi / 2, "II" if dY > 0 else "IV", pi / 2 if dY > 0 else 3 * pi / 2, "+Y" if dY > 0 else "-Y")
    r = mpmath.atan(abs(dY) / abs(dX))
    if dX > 0 and dY > 0:
        return Direction(r, "I", r, None)
    if dX < 0 < dY:
        return Direction(r, "II", pi - r, None)
    if dX < 0 and dY < 0:
        return Direction(r, "III", pi + r, None)
    return Direction(r, "IV", 2 * pi - r, None)
