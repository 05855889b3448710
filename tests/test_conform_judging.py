"""conform's per-field judging (``_parts``, ``_target``, ``_error``) against Fraction arithmetic, an independent route:
the error in integers over one denominator must be the exact ``|got − expected|`` (on the circle for angles)."""

from __future__ import annotations

import gc
from fractions import Fraction

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from eo_reference import conform
from eo_reference.errors import EOError

decimals = st.builds(lambda n, k: (n, k), st.integers(-10**60, 10**60), st.integers(-80, 20))
tolerances = st.builds(lambda n, k: (n, k), st.integers(0, 999), st.integers(-330, 5))


def _text(n: int, k: int) -> str:
    return f"{n}e{k}"


def _frac(n: int, k: int) -> Fraction:
    return Fraction(n) * Fraction(10) ** k


got_texts = st.one_of(
    st.floats(allow_nan=False, allow_infinity=False).map(float.hex),                   # binary64 hex
    st.builds(lambda n, e: f"{'-' if n < 0 else ''}0x{abs(n):x}p{e:+d}", st.integers(-2**80, 2**80), st.integers(-1100, 1100)),
    st.builds(lambda n, k: f"{n}e{k}", st.integers(-10**70, 10**70), st.integers(-400, 400)),   # decimal, any exponent
    st.builds(lambda w, f: f"{w}.{f}", st.integers(-10**5, 10**5), st.text("0123456789", min_size=1, max_size=90)),
)


def _independent(text: str) -> Fraction:
    t = text.strip()
    if "0x" in t:
        sign = -1 if t.startswith("-") else 1
        mant, _, exp = t.lstrip("+-")[2:].partition("p")
        whole, _, frac = mant.partition(".")
        return sign * Fraction(int(whole + frac or "0", 16), 16 ** len(frac)) * Fraction(2) ** int(exp or "0")
    return Fraction(t)


@settings(max_examples=100, deadline=None, derandomize=True, database=None)
@given(got_texts, decimals, tolerances, st.booleans())
def test_error_is_the_exact_distance(got, expected, tol, angle):
    err, ti, D = conform._error(conform._parts(got), conform._target(_text(*expected), _text(*tol), {}), angle)
    want = abs(_independent(got) - _frac(*expected))
    if angle:
        want %= 360
        want = min(want, 360 - want)
    assert Fraction(err, D) == want and Fraction(ti, D) == _frac(*tol)
    d = D
    while d % 10 == 0:
        d //= 10
    assert d > 0 and d & (d - 1) == 0                   # D = 2**a·10**b


def test_conform_pauses_the_collector_and_restores_it(tmp_path, monkeypatch):
    seen = []
    real = conform._conform

    def spy(*args):
        seen.append(gc.isenabled())
        return real(*args)
    monkeypatch.setattr(conform, "_conform", spy)
    missing = tmp_path / "missing.jsonl"
    try:
        assert gc.isenabled()
        with pytest.raises(EOError, match="--outputs"):
            conform.conform("dms", "smoke", outputs=missing)
        assert seen == [False] and gc.isenabled()        # paused for the run, on again after it (an error too)
        gc.disable()
        with pytest.raises(EOError):
            conform.conform("dms", "smoke", outputs=missing)
        assert not gc.isenabled()                         # a caller's paused collector stays paused
    finally:
        gc.enable()
