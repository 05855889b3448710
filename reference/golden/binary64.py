"""IEEE 754 binary64 by exact integer arithmetic (no float on the oracle path).

``nearest(q)`` is the correctly rounded (half-even) binary64 value of the rational q, as an
exact Fraction; ``hex_of`` spells it exactly as Python's ``float.hex`` (``0x1.8000000000000p+1``), which C's
``strtod``/``%a`` read too;
``ulp`` is the spacing of binary64 at a value; ``decimal_of`` writes a binary64 value's exact
decimal expansion (every binary64 number has a finite one).
"""

from __future__ import annotations

from fractions import Fraction

MANT = 52
EMIN = -1022
EMAX = 1023


def _log2(num: int, den: int) -> int:
    """floor(log2(num/den)) for positive integers, by bit lengths (no Fraction arithmetic)."""
    e = num.bit_length() - den.bit_length()
    if (num << -e if e < 0 else num) < (den << e if e > 0 else den):
        e -= 1
    return e


def _split(q: Fraction) -> tuple[int, Fraction]:
    """q = 2**e · m with 1 <= m < 2 (q > 0)."""
    e = _log2(q.numerator, q.denominator)
    return e, (q / (1 << e) if e >= 0 else q * (1 << -e))


def _rounded(q: Fraction) -> tuple[int, int]:
    """(n, s) with n·2**s the binary64 value nearest to q ≠ 0 (ties to even); OverflowError beyond the
    largest finite value.  n ≥ 0 (the sign is the caller's)."""
    num, den = abs(q.numerator), q.denominator
    s = max(_log2(num, den), EMIN) - MANT   # subnormals share the quantum of the smallest normal binade
    big, small = (num, den << s) if s >= 0 else (num << -s, den)
    n, r = divmod(big, small)               # q / 2**s = n + r/small
    twice = 2 * r
    if twice > small or (twice == small and n % 2 == 1):
        n += 1
    if n.bit_length() + s > EMAX + 1:
        raise OverflowError("beyond binary64")
    return n, s


def _times_power_of_two(n: int, s: int) -> Fraction:
    return Fraction(n << s) if s >= 0 else Fraction(n, 1 << -s)


def nearest(q: Fraction) -> Fraction:
    """The binary64 value nearest to q (ties to even); OverflowError beyond the largest finite value."""
    if q == 0:
        return Fraction(0)
    q = Fraction(q)
    n, s = _rounded(q)
    return _times_power_of_two(-n if q < 0 else n, s)


def ulp(q: Fraction) -> Fraction:
    """Spacing of binary64 numbers at |q| (the quantum of its binade)."""
    if q == 0:
        return Fraction(1, 1 << (MANT - EMIN))
    q = Fraction(q)
    n, s = _rounded(q)                      # x = nearest(q) = ±n·2**s: its binade from the integers of the rounding
    if n:
        s = max(n.bit_length() - 1 + s, EMIN) - MANT
    else:                                   # q rounds to 0: the binade of q itself (the subnormal quantum)
        s = max(_log2(abs(q.numerator), q.denominator), EMIN) - MANT
    return Fraction(1 << s) if s >= 0 else Fraction(1, 1 << -s)


def neighbours(q: Fraction) -> tuple[Fraction, Fraction]:
    """(x − ulp(x), x + ulp(x)) for x = nearest(q), by the integers of one rounding."""
    q = Fraction(q)
    if q == 0:
        step = Fraction(1, 1 << (MANT - EMIN))
        return -step, step
    n, s = _rounded(q)
    d = 1 << (max(n.bit_length() - 1 + s, EMIN) - MANT - s)      # ulp(x) / 2**s: 1, or 2 where n rounded up to 2**53
    n = -n if q < 0 else n
    return _times_power_of_two(n - d, s), _times_power_of_two(n + d, s)


def hex_of(q: Fraction) -> str:
    """%a spelling of a binary64 value (q must already be one, e.g. from :func:`nearest`)."""
    if q == 0:
        return "0x0.0p+0"
    sign = "-" if q < 0 else ""
    num, den = abs(q.numerator), q.denominator
    e = _log2(num, den)
    if e < EMIN:                            # subnormal: q / 2**EMIN in 0.xxx
        return f"{sign}0x0.{(num << (MANT - EMIN)) // den:013x}p{EMIN:+d}"
    shift = MANT - e                        # the 52 fraction bits of q / 2**e (integers only)
    digits = ((num << shift) // den if shift >= 0 else num // (den << -shift)) - (1 << MANT)
    return f"{sign}0x1.{digits:013x}p{e:+d}"


def decimal_of(q: Fraction) -> str:
    """Exact decimal text of a dyadic rational (a binary64 value)."""
    num, den = q.numerator, q.denominator
    k = den.bit_length() - 1
    assert den == 1 << k, "not a dyadic rational"
    scaled = abs(num) * 5**k           # q = scaled / 10**k
    digits = str(scaled).rjust(k + 1, "0")
    text = digits if k == 0 else digits[:-k] + "." + digits[-k:]
    if "." in text:
        text = text.rstrip("0").rstrip(".")
    return ("-" if num < 0 else "") + text
