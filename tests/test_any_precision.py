"""Any precision: digits far past the interpreter's int-string limit (4300 digits) answer.

The values are confirmed by a route other than the code under test: the rotation of (10°, 20°, 30°)
against mpmath's own cos/sin evaluated at the same precision, and the digit-text helpers against
Python's str/int under a raised int-string limit.
"""

from __future__ import annotations

import json
import sys
from fractions import Fraction

import mpmath
import pytest

from eo_reference import cli
from eo_reference.precision import decimal_digits, floor_log10_rational, int_text, text_int


def test_text_helpers_agree_with_python_beyond_the_limit():
    old = sys.get_int_max_str_digits()
    sys.set_int_max_str_digits(0)
    try:
        for n in (1, 9, 10, 12345, 10**4299 + 3, 7 * 10**4300 - 1, 3**20000):
            assert int_text(n) == str(n)
            assert text_int(str(n)) == n
            assert decimal_digits(n) == len(str(n))
        assert int_text(-(10**5000)) == "-" + str(10**5000)
    finally:
        sys.set_int_max_str_digits(old)
    assert floor_log10_rational(Fraction(10**6000 - 1)) == 5999
    assert floor_log10_rational(Fraction(1, 10**6000)) == -6000


def _json(argv, capsys):
    status = cli.main(argv + ["--json"])
    out = capsys.readouterr().out
    assert status == 0, out[-500:]
    return json.loads(out)


def test_rotation_at_5000_digits(capsys):
    data = _json(["rotation", "--convention", "wolf-opk", "--angles", "10", "20", "30", "--digits", "5000"], capsys)
    text = json.dumps(data)
    # the matrix entry m11 of omega-phi-kappa is cos(phi)·cos(kappa), here cos 20°·cos 30°
    with mpmath.workdps(5050):
        expected = mpmath.cos(mpmath.pi / 9) * mpmath.cos(mpmath.pi / 6)
        want = mpmath.nstr(expected, 4990, strip_zeros=False)[:4990]
    assert want in text


@pytest.mark.slow
def test_solve_tacheometer_at_10000_digits(capsys):
    from importlib.resources import as_file, files

    with as_file(files("eo_reference.example_data") / "tacheometer-357.json") as path:
        data = _json(["solve", "tacheometer", "--input", str(path), "--digits", "10000"], capsys)
    assert data["digits"] == "10000"
    digits = [len(v.lstrip("-").replace(".", "").lstrip("0")) for v in _leaves(data["exact"]) if v[:1].isdigit() or v[:1] == "-"]
    assert max(digits) >= 9990


@pytest.mark.slow
def test_rotation_at_10000_digits(capsys):
    data = _json(["rotation", "--convention", "lecture-first-system", "--angles", "1", "2", "3", "--digits", "10000"], capsys)
    lengths = [len(v.lstrip("-").replace(".", "").lstrip("0")) for v in _leaves(data) if _numeric(v)]
    assert max(lengths) >= 9990


def _numeric(v: str) -> bool:
    try:
        Fraction(v[:50])
        return True
    except ValueError:
        return False


def _leaves(obj):
    if isinstance(obj, dict):
        for v in obj.values():
            yield from _leaves(v)
    elif isinstance(obj, list):
        for v in obj:
            yield from _leaves(v)
    elif isinstance(obj, str):
        yield obj


def test_ten_power_is_the_power_at_each_precision():
    import mpmath
    from mpmath import mp

    from eo_reference.precision import ten_power
    for dps in (15, 60, 120, 60, 15):          # a power cached at one precision is not served at another
        with mp.workdps(dps):
            for k in (-52, -30, -6, 0, 3, 10):
                assert ten_power(k) == mpmath.mpf(10) ** k and ten_power(k)._mpf_ == (mpmath.mpf(10) ** k)._mpf_
