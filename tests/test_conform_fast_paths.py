"""The runner's and the oracle's fast paths give what the general routes give (issue 13, item 4):

* ``conform._decimal`` = ``reading.decimal_parts`` (the same integers, the same refusals) on its common
  spelling and on everything around it (blanks, commas, ``.5``, long or out-of-range exponents, non-ASCII
  digits, over-long text);
* ``golden.families._v`` = ``to_mpf(parse_decimal(…))`` bit for bit, at several precisions;
* ``reading.needs_exact_reader`` (str.split outside strings, the deepest prefix by accumulate) = the plain
  character loop it replaced, on nesting around MAX_NESTING with strings, escapes and unbalanced quotes;
* ``golden.names`` spells what the derivation and the convert family define, and the runner does not import
  the oracle's families.
"""

from __future__ import annotations

import subprocess
import sys

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from eo_reference import conform, reading
from eo_reference.errors import EOError
from eo_reference.golden import families, names
from eo_reference.numbers import parse_decimal
from eo_reference.precision import to_mpf, working_precision

_DIGITS = st.text("0123456789", min_size=1, max_size=40)
decimal_texts = st.one_of(
    st.builds(lambda s, w, f, e: f"{s}{w}{'.' + f if f is not None else ''}{e}", st.sampled_from(["", "-", "+"]), _DIGITS,
              st.one_of(st.none(), st.text("0123456789", max_size=40)),
              st.one_of(st.just(""), st.builds(lambda c, n: f"{c}{n}", st.sampled_from(["e", "E", "e+", "e-", "E-"]),
                                                st.integers(0, 1200)))),
    st.builds(lambda n, k: f"{n}e{k}", st.integers(-10**30, 10**30), st.integers(-450, 450)),
    st.sampled_from([" 1.5", "1.5 ", "1,5", ".5", "-.5", "5.", "1e0400", "1e-0400", "1e401", "1e-401", "1e400", "١٢٣",
                     "1٫5", "１２", "0x1p3", "", "-", "e5", "1e", "1.2.3", "1_000", "nan", "inf", "1" * 1101, "1" * 1100]),
    st.text(max_size=12),
)


def _outcome(fn, text):
    try:
        return "ok", fn(text)
    except EOError as exc:
        return exc.code, None


@settings(max_examples=400, deadline=None, derandomize=True, database=None)
@given(decimal_texts)
def test_decimal_fast_path_is_decimal_parts(text):
    assert _outcome(conform._decimal, text) == _outcome(reading.decimal_parts, text)


@settings(max_examples=150, deadline=None, derandomize=True, database=None)
@given(st.one_of(st.builds(lambda n, k: f"{n}e{k}", st.integers(-10**40, 10**40), st.integers(-60, 40)),
                 st.builds(lambda w, f: f"{w}.{f}", st.integers(-10**9, 10**9), st.text("0123456789", min_size=1, max_size=60)),
                 st.sampled_from(["0", "-0", "0.0", "1e400", "1,5", ".5", "abc", "1e401", "١٢٣"])),
       st.sampled_from([30, 60, 80]))
def test_family_inputs_round_as_to_mpf(text, dps):
    with working_precision(dps):
        fast, slow = _outcome(families._v, text), _outcome(lambda t: to_mpf(parse_decimal(t)), text)
        assert fast[0] == slow[0]
        if fast[0] == "ok":
            assert fast[1]._mpf_ == slow[1]._mpf_


def _deeper_by_loop(raw: str) -> bool:
    """needs_exact_reader as it was: a character loop over the brackets outside strings."""
    if "\\u" in raw and reading._SURROGATE_ESCAPE.search(raw) is not None:
        return True
    if raw.count("[") + raw.count("{") <= reading.MAX_NESTING:
        return False
    depth = deepest = 0
    for c in reading._NOT_BRACKET.sub("", reading._STRING.sub("", raw)):
        if c in "[{":
            depth += 1
            deepest = max(deepest, depth)
        else:
            depth -= 1
    return deepest > reading.MAX_NESTING


_PIECES = st.one_of(st.integers(0, 70).map(lambda k: "[" * k), st.integers(0, 70).map(lambda k: "]" * k),
                    st.integers(0, 40).map(lambda k: '{"a":' * k), st.integers(0, 40).map(lambda k: "}" * k),
                    st.text('[]{}a"\\', max_size=12).map(lambda t: f'"{t}"'), st.sampled_from(['"', "\\", '\\"', '"[[[', ",", "1"]))


@settings(max_examples=400, deadline=None, derandomize=True, database=None)
@given(st.lists(_PIECES, max_size=6).map("".join))
def test_nesting_test_is_the_character_loop(raw):
    assert reading.needs_exact_reader(raw) == _deeper_by_loop(raw)


@pytest.mark.parametrize("k", [63, 64, 65])
def test_nesting_limit_boundary(k):
    for raw in ("[" * k + "]" * k, '{"a":' * k + "1" + "}" * k, "]" + "[" * k, '"x' + "[" * k, '"\\"' + "[" * k + '"'):
        assert reading.needs_exact_reader(raw) == _deeper_by_loop(raw)


def test_names_agree_with_the_families():
    from eo_reference._generated import collinearity
    from eo_reference.golden import convert_family

    assert names.JACOBIAN_PARAMETERS == collinearity.PARAMETERS
    assert names.CONVERT_UNITS == convert_family.UNITS
    assert names.FAMILY_NAMES == tuple(families.FAMILIES) and families.UNITS is names.UNITS


def test_the_runner_does_not_import_the_oracle_families():
    code = "import sys, eo_reference.cli, eo_reference.conform; print('eo_reference.golden.families' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"
