"""Working precision and certified digits.

Conventions
-----------
* Precision is counted in significant *decimal* digits (mpmath's ``dps``).
* No module of ``reference`` changes mpmath's global precision.  Every computation runs
  inside :func:`working_precision`, which sets the precision for the block and restores the
  previous one on exit, also on error.
* Inputs are exact: ``int`` or :class:`fractions.Fraction` (decimal text is read into a
  Fraction by :mod:`eo_reference.numbers`).  :func:`to_mpf` rounds an exact input once, correctly,
  to the working precision.  ``float`` is refused.
* A published value is *certified* (DESIGN.md, "Precision policy"): the whole computation,
  from the exact inputs, runs at ``p + GUARD_DIGITS`` digits and again at twice that (so at >= p and >= 2p).  With ``err = |v_p - v_2p|`` the value
  ``v_2p`` is published rounded (half-even, exactly, by integer arithmetic) to the decimal
  place ``10**q`` with ``10**(q-1) >= err``, i.e. the discarded disagreement is at most a
  tenth of the last published unit, and never to more than ``p`` significant digits.
  A value must keep at least :data:`MIN_CERTIFIED_DIGITS` significant digits, or, when it is
  near zero, its last place must be at most :data:`ABSOLUTE_FLOOR` in the field's own unit
  (metres, radians or degrees); otherwise :class:`~eo_reference.errors.EOError`
  ``uncertified`` is raised naming the field.
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass
from fractions import Fraction
from typing import Any, Callable, Iterator

import mpmath
from mpmath import libmp, mp

from .errors import EOError

#: Working precision when the caller names none, in significant decimal digits.
DEFAULT_DIGITS = 50
#: Extra digits carried beyond those to be published, so that ordinary cancellation still
#: leaves the requested digits certified.
GUARD_DIGITS = 10
#: Fewest significant digits a published value may keep (DESIGN.md, "Precision policy").
MIN_CERTIFIED_DIGITS = 30
#: Absolute floor for values near zero, in the field's unit: last place at most 1e-30.
ABSOLUTE_FLOOR_EXPONENT = -30
ABSOLUTE_FLOOR = Fraction(1, 10**30)


@contextlib.contextmanager
def working_precision(digits: int) -> Iterator[int]:
    """Run the block at ``digits`` significant decimal digits; restore the previous on exit.

    >>> with working_precision(60):
    ...     mp.dps
    60
    """
    if not isinstance(digits, int) or isinstance(digits, bool) or digits < 15:
        raise EOError("out-of-range", f"working precision must be an integer >= 15 digits, got {digits!r}")
    with mp.workdps(digits):
        yield digits


_TEN_POWERS: dict = {}


def ten_power(k: int) -> mpmath.mpf:
    """mpmath.mpf(10) ** k at the working precision — the same number, computed once per precision and k (the
    solvers' thresholds ask for the same few powers at every iteration)."""
    key = (mp.prec, k)
    if key not in _TEN_POWERS:
        _TEN_POWERS[key] = mpmath.mpf(10) ** k
    return _TEN_POWERS[key]


def to_mpf(value: int | Fraction | mpmath.mpf) -> mpmath.mpf:
    """Exact input -> mpf, correctly rounded once to the working precision.

    ``float`` is refused: a binary float has already lost the decimal the user wrote.
    """
    if isinstance(value, mpmath.mpf):
        return +value
    if isinstance(value, bool) or isinstance(value, float):
        raise TypeError(f"exact input required (int or Fraction), got {type(value).__name__}")
    if isinstance(value, int):
        return mp.make_mpf(libmp.from_int(value, mp.prec, "n"))
    if isinstance(value, Fraction):
        return mp.make_mpf(libmp.from_rational(value.numerator, value.denominator, mp.prec, "n"))
    raise TypeError(f"exact input required (int or Fraction), got {type(value).__name__}")


def fraction_of(x: mpmath.mpf) -> Fraction:
    """The exact rational value of a (finite) mpf."""
    sign, man, exp, _ = x._mpf_
    if not man and exp:
        raise ValueError(f"not a finite number: {x}")
    value = Fraction(int(man)) * Fraction(2) ** int(exp)
    return -value if sign else value


def decimal_text(x: mpmath.mpf, q: int) -> str:
    """``x`` rounded half-even to a multiple of ``10**q``, as exact decimal text.

    The rounding is done on the exact binary value of ``x`` with integers, so the text is the
    correctly rounded decimal (no intermediate binary-to-decimal conversion).

    >>> decimal_text(mpmath.mpf(2) ** -3, -2)   # 0.125 -> half-even
    '0.12'
    """
    sign, man, exp, _ = x._mpf_
    if not man:
        if exp:
            raise ValueError(f"not a finite number: {x}")
        return _place_point(0, q)
    # x·10^(−q) = num/den exactly, den a power of two times a power of ten (integers only, no Fraction)
    num, den = int(man), 1
    if exp >= 0:
        num <<= exp
    else:
        den <<= -exp
    if q <= 0:
        num *= 10 ** -q
    else:
        den *= 10 ** q
    n = _round_half_even(num, den)
    return _place_point(-n if sign else n, q)


def fraction_text(value: Fraction, q: int) -> str:
    """An exact rational rounded half-even to a multiple of ``10**q``, as decimal text."""
    scaled = value * Fraction(10) ** (-q)
    n = _round_half_even(abs(scaled.numerator), scaled.denominator)
    return _place_point(-n if scaled < 0 else n, q)


def _round_half_even(num: int, den: int) -> int:
    quotient, remainder = divmod(num, den)
    twice = 2 * remainder
    if twice > den or (twice == den and quotient % 2 == 1):
        quotient += 1
    return quotient


#: the largest integer str() converts whatever the interpreter's int-string limit (Python ≥ 3.11: 4300 digits)
_STR_CHUNK = 10**4000


def int_text(n: int) -> str:
    """Decimal text of an integer of any length (halves are converted separately, so that the
    interpreter's int-to-string limit, 4300 digits, is never reached).

    >>> int_text(-(10**9000 + 7))[-5:], len(int_text(10**9000))
    ('00007', 9001)
    """
    if n < 0:
        return "-" + int_text(-n)
    if n < _STR_CHUNK:
        return str(n)
    k = decimal_digits(n) // 2
    hi, lo = divmod(n, 10**k)
    return int_text(hi) + int_text(lo).rjust(k, "0")


def text_int(digits: str) -> int:
    """The integer of a string of decimal digits of any length (halves are read separately, so that the
    interpreter's string-to-int limit is never reached).

    >>> text_int("1" + "0" * 9000) == 10**9000
    True
    """
    if len(digits) <= 4000:
        return int(digits)
    h = len(digits) // 2
    return text_int(digits[:h]) * 10 ** (len(digits) - h) + text_int(digits[h:])


def decimal_fraction(text: str) -> Fraction:
    """The exact value of decimal text this package wrote itself (``[-]digits[.digits]``, any length):
    certified output re-read for display.  User input goes through eo_reference.reading instead.

    >>> decimal_fraction("-12.50")
    Fraction(-25, 2)
    """
    sign, t = (-1, text[1:]) if text.startswith("-") else (1, text)
    whole, _, frac = t.partition(".")
    return sign * Fraction(text_int(whole + frac), 10 ** len(frac))


def decimal_digits(n: int) -> int:
    """Number of decimal digits of a positive integer, without converting it to text.

    >>> decimal_digits(1), decimal_digits(999), decimal_digits(10**5000)
    (1, 3, 5001)
    """
    d = max(1, (n.bit_length() * 30103) // 100000)    # ≤ digits (log10 2 < 0.30103)
    while 10**d <= n:
        d += 1
    while d > 1 and 10 ** (d - 1) > n:
        d -= 1
    return d


def floor_log10_rational(q: Fraction) -> int:
    """floor(log10 q) of a positive rational, exactly (no text conversion, any size)."""
    e = decimal_digits(q.numerator) - decimal_digits(q.denominator)
    while Fraction(10) ** e > q:
        e -= 1
    while Fraction(10) ** (e + 1) <= q:
        e += 1
    return e


def _place_point(n: int, q: int) -> str:
    sign = "-" if n < 0 else ""
    digits = int_text(abs(n))
    if q >= 0:
        return sign + digits + "0" * q if n else "0"
    width = -q
    digits = digits.rjust(width + 1, "0")
    text = digits[:-width] + "." + digits[-width:]
    return sign + text if n else text


@dataclass(frozen=True)
class Certified:
    """A published number: its certified decimal text and how it was certified.

    ``text``   the value rounded to its last certified place ``10**place``;
    ``digits`` significant digits in ``text`` (0 for an exact zero);
    ``value``  the high-precision value it was rounded from (for further exact formatting);
    ``err``    ``|v_p - v_2p|``, the disagreement between the two precisions.
    """

    text: str
    digits: int
    place: int
    value: mpmath.mpf
    err: mpmath.mpf

    def __str__(self) -> str:
        return self.text


def _floor_log10(x: mpmath.mpf) -> int:
    """floor(log10|x|) for x != 0, exactly (on the exact rational value of x).

    Regression: an earlier version compared ``abs(x)`` with powers of ten in mpmath, and
    ``abs`` rounds to the working precision, so 0.99999999999999999999995 was taken for 1 and
    given one significant digit too few (found by the enclosure property test).
    """
    sign, man, exp, _ = x._mpf_
    if not man:
        raise ValueError(f"floor_log10 of {x}")
    man = int(man)
    # |x| = man·2^exp: estimate from the bit length (log10 2 < 0.30103), then correct by exact integer tests
    e = ((man.bit_length() + exp - 1) * 30103) // 100000
    while not _at_least_pow10(man, exp, e):
        e -= 1
    while _at_least_pow10(man, exp, e + 1):
        e += 1
    return e


def _at_least_pow10(man: int, exp: int, e: int) -> bool:
    """man·2^exp ≥ 10^e, exactly, in integers."""
    left, right = man, 1
    if exp >= 0:
        left <<= exp
    else:
        right <<= -exp
    if e >= 0:
        right *= 10 ** e
    else:
        left *= 10 ** -e
    return left >= right


def short_text(x: mpmath.mpf, digits: int = 3) -> str:
    """``mpmath.nstr(x, digits)`` at any working precision: x is rounded to a few words first (at
    thousands of digits, nstr converts the full mantissa to decimal and meets Python's limit on
    integer-to-string conversion)."""
    with mp.workprec(max(64, 4 * digits)):
        return mpmath.nstr(+x, digits)


@dataclass(frozen=True)
class Info:
    """A leaf reported as computed at the working precision and not compared between the two runs
    (an iteration count, a correction history): it describes the computation, it is no result."""

    value: Any


def certify_leaf(low: mpmath.mpf, high: mpmath.mpf, low_digits: int, path: str,
                 minimum: int = MIN_CERTIFIED_DIGITS) -> Certified:
    """Certify one value from its evaluations at >= ``low_digits`` and at >= twice that.

    At most ``low_digits`` significant digits are published.
    """
    err = abs(high - low)
    if high == 0 and err == 0:   # exactly zero at both precisions: every digit agrees
        return Certified("0", low_digits, -2 * low_digits, high, err)
    cap = (_floor_log10(high) - low_digits + 1) if high != 0 else None
    if err == 0:
        place = cap
    else:
        place = _floor_log10(err) + 2  # 10**(place-1) > err: a tenth of the last unit
        if cap is not None:
            place = max(place, cap)
    text = decimal_text(high, place)
    significant = len(text.lstrip("-").replace(".", "").lstrip("0"))
    if cap is not None and place == cap and significant > low_digits:   # rounding carried into the next decade
        place += 1
        text = decimal_text(high, place)
        significant = len(text.lstrip("-").replace(".", "").lstrip("0"))
    if significant < minimum and place > ABSOLUTE_FLOOR_EXPONENT:
        raise EOError(
            "uncertified",
            f"{path}: only {significant} significant digits (last place 1e{place}) agree between "
            f"{low_digits + GUARD_DIGITS} and {2 * (low_digits + GUARD_DIGITS)} working digits; at least {minimum} "
            f"digits or an absolute last place of 1e{ABSOLUTE_FLOOR_EXPONENT} are required "
            "(the problem is too ill-conditioned for this working precision; raise --digits)",
        )
    return Certified(text, significant, place, high, err)


def certify(compute: Callable[[], Any], digits: int = DEFAULT_DIGITS, minimum: int = MIN_CERTIFIED_DIGITS) -> Any:
    """Evaluate ``compute()`` at ``digits + GUARD_DIGITS`` and at twice that; certify every number.

    At most ``digits`` significant digits are published; at least :data:`MIN_CERTIFIED_DIGITS`
    must survive.

    ``compute`` must build its result from exact inputs inside the call (so that the second
    evaluation really is at the higher precision).  The result may nest dicts (any dict
    subclass is preserved), lists and tuples; mpf leaves become :class:`Certified`; other
    leaves (str, int, bool, None) must be equal at both precisions, or the discrete answer
    (a quarter, a branch) is itself uncertain and ``uncertified`` is raised.
    """
    if not isinstance(digits, int) or digits < MIN_CERTIFIED_DIGITS:
        raise EOError("out-of-range", f"digits must be an integer >= {MIN_CERTIFIED_DIGITS}, got {digits!r}")
    low_digits = digits + GUARD_DIGITS
    with working_precision(low_digits):
        low = compute()
    with working_precision(2 * low_digits):
        high = compute()
    return _walk(low, high, digits, "", minimum)


def _same_turn(low: dict, high: dict, digits: int) -> dict:
    """``low``, an angle ``{"rad", "deg"}``, moved by a whole turn onto the side of the cut ``high`` is on."""
    d = high["rad"] - low["rad"]
    with working_precision(digits + GUARD_DIGITS):
        if abs(d) <= mp.pi:
            return low
        k = 1 if d > 0 else -1
        return type(low)(rad=low["rad"] + k * 2 * mp.pi, deg=low["deg"] + k * 360)


def _walk(low: Any, high: Any, digits: int, path: str, minimum: int = MIN_CERTIFIED_DIGITS) -> Any:
    if isinstance(high, Info):
        return low.value
    if isinstance(high, mpmath.mpf):
        return certify_leaf(low, high, digits, path or "value", minimum)
    if isinstance(high, dict):
        if getattr(high, "circular", False):
            low = _same_turn(low, high, digits)
        if set(low) != set(high):
            raise EOError("uncertified", f"{path}: result structure differs between precisions")
        out = type(high)()
        for key in high:
            out[key] = _walk(low[key], high[key], digits, f"{path}.{key}" if path else str(key), minimum)
        return out
    if isinstance(high, (list, tuple)):
        if len(low) != len(high):
            raise EOError("uncertified", f"{path}: result length differs between precisions")
        items = [_walk(a, b, digits, f"{path}[{i}]", minimum) for i, (a, b) in enumerate(zip(low, high))]
        return type(high)(items) if isinstance(high, list) else tuple(items)
    if low != high:
        raise EOError("uncertified", f"{path}: discrete result {low!r} at {digits} digits but {high!r} at {2 * digits}")
    return high
