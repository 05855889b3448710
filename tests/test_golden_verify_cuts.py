"""Issue 13 item 4: the cheaper routes of ``golden verify`` compute what the generator's routes compute.

Each is checked against a route it does not use: Python's binary64 floats (math.ulp, exact
float → Fraction), the decimal module's rounding, and the oracle's own res.solve / res.gauss_newton.
"""

from __future__ import annotations

import json
import math
import random
from decimal import ROUND_CEILING, ROUND_HALF_EVEN, Context, Decimal
from fractions import Fraction

import mpmath
import pytest

from eo_reference import casefile
from eo_reference import resection as res
from eo_reference.golden import binary64, families, generate, golden_dir, verify
from eo_reference.golden.rules import generation_order
from eo_reference.precision import fraction_of, to_mpf, working_precision


def _lines(family: str, n: int, skip: int = 0) -> list[dict]:
    out = []
    with (golden_dir() / f"{family}.jsonl").open(encoding="utf-8") as fh:
        for k, raw in enumerate(fh):
            case = json.loads(raw)
            if k >= skip and case["expected"] is not None:
                out.append(case)
            if len(out) == n:
                break
    return out


def _floats(rnd: random.Random, n: int) -> list[float]:
    out = [0.0, 5e-324, -5e-324, 2.2250738585072014e-308, 1.0, -1.0, 2.0, 0.5, 1.7976931348623157e308 / 2]
    out += [math.ldexp(rnd.random() + 0.5, rnd.randint(-1070, 1020)) * rnd.choice((1, -1)) for _ in range(n)]
    out += [math.ldexp(1.0, rnd.randint(-1074, 1020)) for _ in range(n // 10)]       # powers of two
    return out


def test_neighbours_are_one_float_ulp_away():
    rnd = random.Random(13)
    for x in _floats(rnd, 800):
        step = Fraction(math.ulp(x))              # the spacing of the binade of |x| (math.ulp(0) = 5e-324)
        assert binary64.neighbours(Fraction(x)) == (Fraction(x) - step, Fraction(x) + step), x


def test_neighbours_round_first():
    rnd = random.Random(14)
    for _ in range(800):
        q = Fraction(rnd.randint(-10**25, 10**25), 10 ** rnd.randint(0, 45)) or Fraction(1, 3)
        x = float(q)                              # Python's Fraction → float is correctly rounded (half even)
        step = Fraction(math.ulp(x))
        assert binary64.neighbours(q) == (Fraction(x) - step, Fraction(x) + step), q


def test_round_up_is_the_decimal_ceiling_to_three_digits():
    rnd = random.Random(15)
    ctx = Context(prec=3, rounding=ROUND_CEILING, Emin=-10**6, Emax=10**6)
    values = [Fraction(999, 1000), Fraction(1), Fraction(9995, 10), Fraction(1000), Fraction(1, 10**30)]
    values += [Fraction(rnd.randint(1, 10**30), rnd.randint(1, 10**30)) * Fraction(10) ** rnd.randint(-60, 60)
               for _ in range(800)]
    for q in values:
        want = ctx.divide(Decimal(q.numerator), Decimal(q.denominator))
        assert Fraction(generate._round_up(q)) == Fraction(want), q
        assert len(generate._round_up(q).split("e")[0]) <= 3


def test_perturbations_move_every_input_by_one_ulp_with_the_seeded_bits():
    for family in ("tacheometer", "resection", "convert"):
        case = _lines(family, 1, skip=30)[0]
        inputs = generation_order(family, case["inputs"])
        moved = generate._perturbations(inputs, random.Random(generate.perturbation_seed(case["id"])), 3)
        bits = random.Random(generate.perturbation_seed(case["id"]))
        flat = []
        generate._map_numbers(inputs, lambda q: flat.append(q))
        for m in moved:
            got = []
            generate._map_numbers(m, lambda q: got.append(q))
            assert len(got) == len(flat)
            for q, p in zip(flat, got):
                x = float(q)
                assert p == Fraction(x) + (1 if bits.getrandbits(1) else -1) * Fraction(math.ulp(x))


def test_rounds_to_agrees_with_decimal_half_even():
    rnd = random.Random(16)
    for _ in range(500):
        digits = rnd.randint(1, 40)
        text = f"{rnd.choice(('', '-'))}{rnd.randint(0, 10**digits)}.{rnd.randint(0, 10**digits):0{digits}d}"
        place = Fraction(1, 10**digits)
        value = Fraction(Decimal(text)) + Fraction(rnd.randint(-300, 300), 1000) * place
        resolution = Fraction(1, 10**(digits + 12))
        width = place / 10 + resolution
        ctx = Context(prec=200, rounding=ROUND_HALF_EVEN)       # the ends are never a tie: exact enough
        low, high = (Fraction(ctx.divide(Decimal(v.numerator), Decimal(v.denominator)).quantize(Decimal(1).scaleb(-digits),
                                                                                              context=ctx))
                     for v in (value - width, value + width))
        assert verify._rounds_to(text, value, place, resolution) == (low <= Fraction(Decimal(text)) <= high), text


def test_separate_from_the_published_pose_is_what_solve_gives():
    for case in _lines("separate", 1, skip=12):
        pose = verify._published_pose(case)
        with working_precision(30):
            with families.warm_start(pose):
                fast = families.compute("separate", case["inputs"])
            slow = res.solve(casefile.resection_case(case["inputs"]), "separate", pose, full=False)
        assert fast["sigma0"] == slow["sigma0"]
        assert [fast[f"{k}_S"] for k in "XYZ"] == [slow["position"][k] for k in "XYZ"]
        assert all(fast[k] == a["deg"] for k, a in slow["angles"].items())


@pytest.mark.parametrize("digits", [30, 60])
def test_newton_from_the_published_pose_is_gauss_newtons_fixed_point(digits):
    for case in _lines("resection", 3, skip=20):
        inputs = generation_order("resection", case["inputs"])
        if digits == 30:
            inputs = generate._perturbed(inputs, random.Random(generate.perturbation_seed(case["id"])))
        with working_precision(digits):
            prob = res._Problem(casefile.resection_case(inputs))
            start = [to_mpf(v) for v in verify._published_pose(case)]
            fast, it, _, ok = families._newton_from(prob, start)
            slow, *_ = res.gauss_newton(prob, start)
        assert ok and it == 1
        scale = 1 + max(abs(fraction_of(v)) for v in slow)
        assert max(abs(fraction_of(a) - fraction_of(b)) for a, b in zip(fast, slow)) <= verify.RESTART_SLACK * scale / 10**3


def test_polar_newton_is_nearest_rotations_polar_factor():
    from eo_reference import rotation

    cases = [c for c in _lines("rotation", 60) if c["inputs"]["mode"] == "matrix-to-angles"][:4]
    assert cases
    for case in cases:
        inputs = generation_order("rotation", case["inputs"])
        for moved in generate._perturbations(inputs, random.Random(generate.perturbation_seed(case["id"])), 3):
            with working_precision(30):
                M = [[to_mpf(Fraction(x)) for x in row] for row in moved["matrix"]]
                fast, _ = families._polar_rotation(M, mpmath.mpf(10) ** -9)
                slow, _ = rotation.nearest_rotation(M, mpmath.mpf(10) ** -9)
            assert max(abs(fraction_of(a) - fraction_of(b)) for r, s in zip(fast, slow) for a, b in zip(r, s)) \
                <= verify.RESTART_SLACK / 10**3
    bad = [["1", "0", "0"], ["0", "1", "0"], ["0", "0", "-1"]]          # a reflection: nearest_rotation's refusal
    with working_precision(30), pytest.raises(Exception) as fast_error:
        families._polar_rotation([[to_mpf(Fraction(x)) for x in r] for r in bad], mpmath.mpf(10) ** -9)
    with working_precision(30), pytest.raises(Exception) as slow_error:
        rotation.nearest_rotation([[to_mpf(Fraction(x)) for x in r] for r in bad], mpmath.mpf(10) ** -9)
    assert str(fast_error.value) == str(slow_error.value)


def _fraction_route(text, x, angle):
    """verify's check of one published value by Fractions (the route _published_check replaces)."""
    value = fraction_of(x)
    published = Fraction(Decimal(text))
    if angle:
        value += 360 * round((published - value) / 360)
    place = verify._place(text)
    return (verify._rounds_to(text, value, place, verify.RESOLUTION * (1 + abs(published))), value,
            abs(value - published), place, published)


def test_published_check_in_integers_is_the_fraction_route():

    rnd = random.Random(23)
    texts = ["0.0", "-0.0", "359.99999", "0.5", "-180.25"]
    for _ in range(70):
        digits = rnd.randint(1, 55)
        texts.append(f"{rnd.choice(('', '-'))}{rnd.randint(0, 10**rnd.randint(0, 6))}.{rnd.randint(0, 10**digits):0{digits}d}")
    seen = {True: 0, False: 0}
    for text in texts:
        place = Fraction(1, 10 ** len(text.split(".")[1]))
        for shift in (Fraction(0), place * Fraction(rnd.randint(-200, 200), 1000), place / 10, -place / 10,
                      360 * rnd.choice((-1, 1)) + place / 10):
            for dps in (30, 60):
                with working_precision(dps):
                    x = to_mpf(Fraction(Decimal(text)) + shift)
                for angle in (False, True):
                    fast = verify._published_check(text, x, angle)
                    assert fast == _fraction_route(text, x, angle), (text, shift, angle)
                    seen[fast[0]] += 1
    assert seen[True] > 150 and seen[False] > 150          # both verdicts exercised
    for text in ("0", "12", "1.5e3", "1,5", " 1.5", "١.٥"):           # other spellings: the Fraction route decides
        assert verify._published_check(text, mpmath.mpf(1), False) is None


def test_ulp_from_the_rounding_integers_is_math_ulp():
    rnd = random.Random(31)
    for _ in range(3000):
        q = Fraction(rnd.randint(-10**20, 10**20) or 1, rnd.randint(1, 10**20)) * Fraction(2) ** rnd.randint(-1090, 950)
        assert binary64.ulp(q) == Fraction(math.ulp(float(q))), q


def test_tolerance_check_on_the_grid_is_the_rounded_check():
    """verify compares the rule's unrounded ends with the published grid point (and the one below it); the same
    verdict as rounding both ends up with generate._round_up and comparing the Fractions."""
    rnd = random.Random(31)
    checked = {True: 0, False: 0}
    for _ in range(3000):
        k = rnd.randint(-40, 5)
        n = rnd.choice((100, 101, 999, rnd.randint(100, 999)))
        text = f"{n}e{k}"
        t = Fraction(n) * Fraction(10) ** k
        ends = []
        for _ in range(2):
            pick = rnd.random()
            if pick < 0.2:
                ends.append(t * Fraction(rnd.choice((-1, 0, 1)), 10**rnd.randint(0, 3)) + t)   # at or near t
            elif pick < 0.3:
                ends.append(Fraction(-rnd.randint(0, 5), 10**40))                              # ≤ 0: "0"
            else:
                ends.append(t * Fraction(rnd.randint(1, 3000), 1000))
        low, high = min(ends), max(ends)
        grid = verify._grid_neighbours(text)
        fast = low <= grid[0] and high > grid[1]
        slow = Fraction(generate._round_up(low)) <= t <= Fraction(generate._round_up(high))
        assert fast == slow, (text, low, high)
        checked[fast] += 1
    assert min(checked.values()) > 300
    for text in ("0", "1.5e-3", "1000e-3", "99e-2", "123e", "123E-4", "0123e-5", "١٢٣e-4"):   # not _round_up's spelling
        assert verify._grid_neighbours(text) is None


def test_sensitivity_distances_in_integers_are_the_fraction_distances():
    rnd = random.Random(37)
    for _ in range(2000):
        angle = rnd.random() < 0.5
        with working_precision(rnd.choice((30, 60))):
            x = to_mpf(Fraction(rnd.randint(-10**30, 10**30), 10**rnd.randint(0, 40)) + 360 * rnd.randint(-3, 3))
        with working_precision(120):
            b = fraction_of(to_mpf(Fraction(rnd.randint(-10**40, 10**40), 10**rnd.randint(0, 45))))
        if rnd.random() < 0.1:
            b = fraction_of(x) + 360 * rnd.randint(-2, 2)        # the same angle, whole turns apart
        elif rnd.random() < 0.2:
            b = Fraction(rnd.randint(-10**20, 10**20), 10**rnd.randint(0, 25))   # a decimal reference (not dyadic)
        n, d = generate._exact_distance(angle, x, (b.numerator, b.denominator))
        assert Fraction(n, d) == families.distance("angle" if angle else "m", fraction_of(x), b)


def test_a_grid_tolerance_beyond_the_readers_limits_is_refused_as_before():
    """'100e500' matches the grid spelling but the reading layer refuses its exponent, on either route."""
    from eo_reference.errors import EOError

    with pytest.raises(EOError) as exc:
        verify._grid_neighbours("100e500")
    assert exc.value.code == "too-large"
