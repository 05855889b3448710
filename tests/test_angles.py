"""DMS text, exact rounding with carry, normalisation, rhumb and quarter (paper (4))."""

from __future__ import annotations

from fractions import Fraction

import mpmath
import pytest
from hypothesis import given, strategies as st
from mpmath import mp

from eo_reference.angles import direction_from_increments, format_dms, normalise, parse_angle, parse_dms
from eo_reference.errors import EOError
from eo_reference.precision import working_precision

F = Fraction


@pytest.mark.parametrize("text", [
    "241°20'44\",7", "241°20'44,7\"", "241°20'44.7\"", "241 20 44.7", "241d20m44.7s", "241°20′44.7″",
    "+241°20'44\",7",
])
def test_every_accepted_form_reads_the_same_exact_value(text):
    assert parse_dms(text) == 241 + F(20, 60) + F(447, 10) / 3600


def test_seed_figures_of_table_7_read_exactly():
    assert parse_dms("342°20'07,961\"") == 342 + F(20, 60) + F(7961, 1000) / 3600
    assert parse_dms("342°41'46\",16") == 342 + F(41, 60) + F(4616, 100) / 3600
    assert parse_dms("-0°07'38.6\"") == -(F(7, 60) + F(386, 10) / 3600)


@pytest.mark.parametrize("text", ["241°60'00\"", "241°20'60\"", "241°20'75.5\"", "abc", "", "241°20'44\"7",
                                  "241.5°20'", "12 61", "1°2'3\",4,5"])
def test_malformed_or_out_of_range_dms_is_refused(text):
    with pytest.raises(EOError) as e:
        parse_dms(text)
    assert e.value.code == "dms-syntax"


def test_carry_59_9995_seconds_becomes_next_minute():
    """Guards the classic slip of rounding seconds without carrying into minutes and degrees."""
    assert format_dms(F(599995, 10**4) / 3600, 3) == "0°01'00.000\""
    assert format_dms(F(59, 60) + F(599995, 10**4) / 3600, 3) == "1°00'00.000\""
    assert format_dms(359 + F(59, 60) + F(599996, 10**4) / 3600, 3) == "360°00'00.000\""
    assert format_dms(359 + F(59, 60) + F(599996, 10**4) / 3600, 3, normalise=True) == "0°00'00.000\""


def test_half_even_rounding_of_seconds():
    assert format_dms(F(125, 100) / 3600, 1) == "0°00'01.2\""   # 1.25 -> 1.2 (even)
    assert format_dms(F(135, 100) / 3600, 1) == "0°00'01.4\""   # 1.35 -> 1.4
    assert format_dms(-(F(7, 60) + F(386, 10) / 3600), 1) == "-0°07'38.6\""


def test_seed_style_output():
    assert format_dms(parse_dms("342°41'46\",16"), 2, style="seed") == "342°41'46\",16"


seconds_text = st.tuples(st.integers(0, 719), st.integers(0, 59), st.integers(0, 59), st.integers(0, 10**6 - 1),
                         st.integers(0, 6), st.booleans())


@given(seconds_text)
def test_parse_format_round_trip_is_exact(parts):
    d, m, s, frac, places, negative = parts
    frac_text = str(frac).rjust(6, "0")[:places]
    text = f"{'-' if negative else ''}{d}°{m:02d}'{s:02d}" + (f".{frac_text}" if places else "") + '"'
    value = parse_dms(text)
    assert parse_dms(format_dms(value, places)) == value
    if value != 0 or not negative:
        assert format_dms(value, places) == text


def test_units():
    assert parse_angle("200", "gon").degrees() == 180
    with working_precision(40):
        assert abs(parse_angle("1", "rad").radians() - 1) == 0
        assert abs(parse_angle("180", "deg").radians() - mp.pi) < mpmath.mpf(10) ** -39


# --- paper (4): rhumb and quarter -----------------------------------------------------

@pytest.mark.parametrize("dX,dY,quarter,axis,direction_deg", [
    (1, 0, "I", "+X", 0), (0, 1, "II", "+Y", 90), (-1, 0, "III", "-X", 180), (0, -1, "IV", "-Y", 270),
    (1, 1, "I", None, 45), (-1, 1, "II", None, 135), (-1, -1, "III", None, 225), (1, -1, "IV", None, 315),
])
def test_geodetic_quarters_and_axes(dX, dY, quarter, axis, direction_deg):
    with working_precision(40):
        d = direction_from_increments(mpmath.mpf(dX), mpmath.mpf(dY))
        assert (d.quarter, d.axis) == (quarter, axis)
        assert abs(d.direction * 180 / mp.pi - direction_deg) < mpmath.mpf(10) ** -35


def test_zero_increment_is_refused():
    with working_precision(30), pytest.raises(EOError) as e:
        direction_from_increments(mpmath.mpf(0), mpmath.mpf(0))
    assert e.value.code == "undefined-direction"


nonzero = st.integers(-10**6, 10**6).filter(bool)


@given(nonzero, nonzero)
def test_direction_agrees_with_atan2(x, y):
    """Independent route: the quarter rule against mpmath's two-argument arctangent."""
    with working_precision(40):
        dX, dY = mpmath.mpf(x) / 1000, mpmath.mpf(y) / 1000
        d = direction_from_increments(dX, dY)
        assert abs(d.direction - normalise(mpmath.atan2(dY, dX))) < mpmath.mpf(10) ** -38


@given(nonzero, nonzero, st.integers(0, 359_999))
def test_direction_is_equivariant_under_rotation_of_the_frame(x, y, milli_deg):
    """Turning the increments by θ (in the +X→+Y sense) turns the direction angle by θ."""
    with working_precision(40):
        theta = mpmath.mpf(milli_deg) / 1000 * mp.pi / 180
        dX, dY = mpmath.mpf(x), mpmath.mpf(y)
        rX = dX * mpmath.cos(theta) - dY * mpmath.sin(theta)
        rY = dX * mpmath.sin(theta) + dY * mpmath.cos(theta)
        before = direction_from_increments(dX, dY).direction
        after = direction_from_increments(rX, rY).direction
        diff = normalise(after - before - theta)
        assert min(diff, 2 * mp.pi - diff) < mpmath.mpf(10) ** -30


def test_floor_log10_is_exact_next_to_a_power_of_ten():
    """Regression: abs() in mpmath rounds to the working precision, which once made 1 − 5e-23 count as 1."""
    from eo_reference.precision import _floor_log10
    with working_precision(80):
        x = 1 - mpmath.mpf("5.3e-23")
        y = mpmath.mpf(10) ** 5
    assert _floor_log10(x) == -1 and _floor_log10(y) == 5 and _floor_log10(-y) == 5
