"""``eo-reference golden verify``: any altered byte, case, digit or field fails, naming the case.

Checks, in order (docs/golden-integrity.md):

1. the manifest (golden.manifest): every shape, the required family list, the set digest, and —
   without ``--family`` — that the set is complete; each file's sha256;
2. each line of the tier asked for: JSON object, strict schema of its family, id = hash of its
   inputs (lines of other tiers: covered by the sha256, checked for layout and repeats only); tiers
   in order; the tier layout (named and drawn cases per tier, as generate.layout plans them) and
   the manifest's counts; named cases equal to the named list (inputs, tags, tier);
3. every derived field exactly: ``inputs_binary64`` re-rounded, ``expected_binary64`` re-rounded
   from the published digits, ``certified_digits`` recounted, ``tags`` by the generator's rules
   (golden.rules), ``provenance`` (generator, strategy, the manifest's eo-reference version),
   tolerance ``unit``/``norm``, and the key sets of expected / binary64 / tolerance / digits;
4. the values, recomputed by the oracle at 60 digits (the published digits were certified
   against a 120-digit run when generated; the 60-digit run is that certification's low run, so
   the 120-digit value lies within a tenth of a unit of the last published place of it, so the
   published text must be the correct rounding of a number that close to the 60-digit value —
   widened by 1e-52 of the field's scale, what 60 digits resolve).  Resection and separate cases are
   re-certified more cheaply: solved at 60 digits from the published pose (no closed-form start;
   Newton's steps, stopped as soon as the next would be below gauss_newton's rule with a margin of 10⁴,
   families._newton_from: one step from the 50-digit pose; separate: the equal-angle iteration from the
   pose, without the Gauss–Newton solve whose only use is the unpublished difference from it; the pose
   and σ0, no statistics); a rotation from a matrix by the polar factor's Newton iteration
   (families.polar_newton: within 7e-54 of the SVD's angles at 60 digits on the 983 committed cases, more
   near gimbal lock, inside the 1e-52 of the field's scale the published check resolves) instead of mpmath's SVD;
5. every tolerance, re-derived by the generator's own rule (with its relative cap on the statistics of
   noise-free cases, generate.statistic_cap): the same seeded ±1-ulp perturbations
   (generate.sensitivity, inputs restored to generation key order), the sensitivity bracketed by
   the distance between the 60-digit value and the 120-digit one the generator used, and the
   published tolerance required to lie between the rule's results at the two ends (compared, for the
   generator's spelling NNNeK, as the unrounded ends against that grid point and the one below it,
   :func:`_grid_neighbours`: the same verdict without rounding either end).  Where the
   perturbed evaluations take another route to the same numbers (:func:`_other_route`: resection and
   separate from the published pose, one Newton step from a 1-ulp move; a rotation from a matrix by the
   polar factor's Newton iteration, families.polar_newton, instead of an SVD) the bracket is widened by
   RESTART_SLACK of the field's scale (the routes agree to ~1e-29 of it at 30 digits).
"""

from __future__ import annotations

import contextlib
import json
import re
from concurrent.futures import ProcessPoolExecutor
from fractions import Fraction
from pathlib import Path

import jsonschema

from ..errors import EOError
from ..numbers import last_place, parse_decimal
from ..precision import _round_half_even, fraction_of, to_mpf, working_precision
from ..reading import MAX_NUMBER_CHARS
from . import TIERS, case_id, golden_dir, in_tier
from . import binary64
from .families import UNITS, compute, distance, polar_newton, warm_start
from .manifest import MANIFEST, GoldenAltered, family_entry, family_lines, read_manifest, require_complete
from .rules import generation_order, significant_digits
from .schema import compile_schema, line_schema

VERIFY_DIGITS = 60
#: what a 60-digit recomputation resolves: one unit of the last published place, or 1e-52 of the
#: field's scale (8 guard digits below the working precision) where the place lies deeper
RESOLUTION = Fraction(1, 10**52)
#: a Gauss–Newton solve at 30 digits from another start agrees to about this share of its scale
RESTART_SLACK = Fraction(1, 10**24)


VerifyError = GoldenAltered   # the historical name

def _published_pose(case: dict) -> list | None:
    """For resection and separate: the published pose (exact; angles in radians) to start from."""
    if case["family"] not in ("resection", "separate") or case["expected"] is None:
        return None
    import mpmath

    from .. import rotation
    names = rotation.convention(case["inputs"]["convention"])["angles"]      # the file's keys are sorted
    with working_precision(VERIFY_DIGITS + 20):
        angles = [fraction_of(mpmath.radians(to_mpf(parse_decimal(case["expected"][a])))) for a in names]
    return [parse_decimal(case["expected"][f"{k}_S"]) for k in "XYZ"] + angles


def _recompute(family: str, case: dict) -> dict:
    """The oracle's values at the working precision (VERIFY_DIGITS): resection and separate from the published
    pose; a rotation from a matrix by the polar factor's Newton iteration (families.polar_newton), which at 60
    digits agrees with mpmath's SVD within 7e-54 of the angles, inside the 1e-52 the published check resolves."""
    with warm_start(_published_pose(case)), polar_newton():
        return compute(family, case["inputs"])


def check_case(item: tuple[str, dict]) -> str | None:
    """None if the case re-verifies (values and tolerances), else the reason (runs in a worker)."""
    try:
        return _check_case(item)
    except EOError as exc:               # a published number the reading layer refuses
        return f"{item[1]['id']}: {exc.code}: {exc.message}"


def _check_case(item: tuple[str, dict]) -> str | None:
    family, case = item
    try:
        with working_precision(VERIFY_DIGITS):
            got = _recompute(family, case)
    except EOError as exc:
        if case["expected_error"] == exc.code:
            return None
        return f"{case['id']}: the oracle now answers {exc.code}, the file says {case['expected_error'] or 'a value'}"
    if case["expected_error"] is not None:
        return f"{case['id']}: the file expects {case['expected_error']}, the oracle now computes a value"
    units = UNITS[family]
    if set(got) != set(case["expected"]):
        return f"{case['id']}: the file's fields {sorted(case['expected'])} differ from the oracle's {sorted(got)}"
    reference, slack = {}, {}
    for field, text in case["expected"].items():
        if units[field] == "text":
            if got.get(field) != text:
                return f"{case['id']}: {field} is {text!r} in the file, {got.get(field)!r} now"
            continue
        checked = _published_check(text, got[field], units[field] == "angle")
        if checked is None:                    # the general route (texts with an exponent or a comma, "0", …)
            value = fraction_of(got[field])
            published = parse_decimal(text)
            if units[field] == "angle":            # the same turn as the published angle
                value += 360 * round((published - value) / 360)
            diff = abs(value - published)
            place = _place(text)
            ok = _rounds_to(text, value, place, RESOLUTION * (1 + abs(published)))
        else:
            ok, value, diff, place, published = checked
        if not ok:
            return (f"{case['id']}: {field} = {text} is not the correct rounding at its last place of the recomputed "
                    "value (which the 120-digit value it was rounded from lies within a tenth of a unit of)")
        reference[field] = value
        # |the generator's 120-digit value − ours| ≤ half a unit of the last place + our distance to the text
        slack[field] = place / 2 + diff + (RESTART_SLACK * (1 + abs(published)) if _other_route(family, case) else 0)
    return tolerance_problem(family, case, reference, slack)


def _other_route(family: str, case: dict) -> bool:
    """Whether verify's 30-digit evaluations take another route to the same numbers than the generator's
    (resection, separate: from the published pose; rotation from a matrix: the polar factor by Newton's
    iteration, families.polar_newton), agreeing to about RESTART_SLACK of the scale, not bit for bit."""
    return family in ("resection", "separate") or (family == "rotation" and case["inputs"].get("mode") == "matrix-to-angles")


def _rounds_to(text: str, value: Fraction, place: Fraction, resolution: Fraction) -> bool:
    """Whether ``text`` is the half-even rounding, at its own last place, of some number within a
    tenth of a unit of that place (+ ``resolution``) of ``value``: certify publishes the rounding of
    its 120-digit value, which lies within a tenth of a unit of the 60-digit one (precision.certify_leaf)."""
    from ..precision import _round_half_even
    published = parse_decimal(text)
    if place == 0:
        return abs(value - published) <= resolution
    width = place / 10 + resolution
    # the half-even roundings at the place of the two ends, in units of the place (rounding is monotone)
    low, high = (value - width) / place, (value + width) / place
    low_n, high_n = (-_round_half_even(-v.numerator, v.denominator) if v < 0 else _round_half_even(v.numerator, v.denominator)
                     for v in (low, high))
    return low_n <= published / place <= high_n


#: the generator's spelling of a published value: sign, ASCII digits, a point and at least one decimal
_PLAIN_DECIMAL = re.compile(r"(-?)([0-9]+)\.([0-9]+)")
_TEN_52 = 10**52
assert RESOLUTION == Fraction(1, _TEN_52)


def _published_check(text: str, x, angle: bool) -> tuple | None:
    """The recomputed value ``x`` (an mpf) against the published ``text`` as :func:`_rounds_to` checks it, in
    integers: ``(ok, value, |value − published|, place, published)`` — value the exact x (on the published turn
    for an angle), place the last published place —, for the generator's spelling ``[-]digits.digits`` (N·10⁻ᵈ); None
    for any other text (the Fraction route decides it).  tests/test_golden_verify_cuts.py compares the two."""
    m = _PLAIN_DECIMAL.fullmatch(text) if isinstance(text, str) and len(text) <= MAX_NUMBER_CHARS else None
    if m is None:
        return None
    sign, whole, frac = m.groups()
    d = len(frac)
    N = int(whole + frac)
    N = -N if sign else N
    xs, man, exp, _ = x._mpf_
    if not man:
        if exp:                          # inf or nan: the Fraction route raises as before
            return None
        a, s = 0, 0
    elif exp >= 0:
        a, s = man << exp, 0
    else:
        a, s = man, -exp
    a = -a if xs else a
    two_s, ten_d = 1 << s, 10**d
    # value = a / 2**s exactly; published = N / 10**d; the place 10**-d
    if angle:                            # value += 360·round((published − value)/360), half-even as round()
        num, den = N * two_s - a * ten_d, 360 * ten_d * two_s
        a += 360 * _round_half_even(num, den) * two_s
    av = a * ten_d                       # value·10**d·2**s
    width = two_s * (_TEN_52 // 10) + (ten_d + abs(N)) * two_s    # (place/10 + resolution)/place · 2**s·10**52
    L = two_s * _TEN_52
    centre = av * _TEN_52
    low_n, high_n = _round_half_even(centre - width, L), _round_half_even(centre + width, L)
    ok = low_n <= N <= high_n
    return ok, Fraction(a, two_s), Fraction(abs(av - N * two_s), two_s * ten_d), Fraction(1, ten_d), Fraction(N, ten_d)


def _place(text: str) -> Fraction:
    """The last published place; 0 for the text "0", which certify publishes only for an exact zero."""
    return Fraction(0) if text.lstrip("-") == "0" else last_place(text)


def tolerance_problem(family: str, case: dict, reference: dict[str, Fraction], slack: dict[str, Fraction]) -> str | None:
    """Re-derive each tolerance by the generator's rule (generate.sensitivity); None if all agree."""
    from .generate import SENSITIVITY_FACTOR, _round_up, _scales, capped_tolerance, scale_ulps, sensitivity, value_ulps

    inputs = generation_order(family, case["inputs"])
    with warm_start(_published_pose(case)), polar_newton():
        sens = sensitivity(family, inputs, case["id"], reference)
    scales = _scales(inputs)
    published = {k: parse_decimal(case["expected"][k]) for k in case["tolerance"]}
    cancellation: dict = {}              # the rule's scale term of each kind, once per line
    for field, tol in case["tolerance"].items():
        value = published[field]
        kind = UNITS[family][field]
        if kind not in cancellation:
            cancellation[kind] = scale_ulps(scales[kind])
        base = value_ulps(value) + cancellation[kind]        # tolerance_value(0, value, scale)

        def rule_exact(s: Fraction) -> Fraction:    # the generator's rule before rounding up, with its cap
            return capped_tolerance(family, field, published, SENSITIVITY_FACTOR * s + base)
        low, high = rule_exact(max(Fraction(0), sens[field] - slack[field])), rule_exact(sens[field] + slack[field])
        grid = _grid_neighbours(tol["abs"])
        if grid is not None:     # the published text on the rule's grid: compare the unrounded ends with it
            ok = low <= grid[0] and high > grid[1]
        else:
            ok = Fraction(_round_up(low)) <= parse_decimal(tol["abs"]) <= Fraction(_round_up(high))
        if not ok:
            want = _round_up(rule_exact(sens[field]))
            return f"{case['id']}: tolerance of {field} is {tol['abs']}, the generator's rule gives {want}"
    return None


_GRID_TEXT = re.compile(r"([1-9][0-9][0-9])e(-?[0-9]{1,4})")


def _grid_neighbours(text: str) -> tuple[Fraction, Fraction] | None:
    """For a tolerance spelt as generate._round_up spells one, ``NNNeK`` with 100 ≤ NNN ≤ 999 (a point t of
    the grid G of 3-significant-digit numbers): (t, the point of G below t); None for any other text.

    _round_up(A) is the least point of G ≥ A (A > 0; "0" for A ≤ 0), so for t in G
    _round_up(A) ≤ t ⟺ A ≤ t, and t ≤ _round_up(B) ⟺ B > the point of G below t — the check
    _round_up(low) ≤ t ≤ _round_up(high) without rounding (tests/test_golden_verify_cuts.py compares them)."""
    m = _GRID_TEXT.fullmatch(text) if isinstance(text, str) else None
    if m is None:
        return None
    t = parse_decimal(text)          # the reading layer's limits, as on the rounding route (too-large, …)
    n, k = int(m.group(1)), int(m.group(2))
    below = Fraction(n - 1) * Fraction(10) ** k if n > 100 else Fraction(999) * Fraction(10) ** (k - 1)
    return t, below


def fields_problem(family: str, case: dict, reference_version: str, draws: bool = True) -> str | None:
    """Every field that needs no oracle run: binary64 twins, digits, tolerance units, provenance, key sets,
    and (``draws``) a drawn case's draw and tags."""
    from .generate import DIGITS, _hexes, provenance

    cid = case["id"]
    if case["inputs_binary64"] != _hexes(case["inputs"]):
        return f"{cid}: inputs_binary64 is not the correctly rounded binary64 of the inputs"
    units = UNITS[family]
    nulls = [k for k in ("expected", "expected_binary64", "tolerance", "certified_digits") if case[k] is None]
    if case["expected_error"] is not None:
        if len(nulls) != 4:
            return f"{cid}: a case expecting {case['expected_error']} must have null expected, binary64, tolerance, digits"
    else:
        if nulls:
            return f"{cid}: {', '.join(nulls)} null in a case that expects a value"
        numeric = {k for k in case["expected"] if units[k] != "text"}
        for key in ("expected_binary64", "tolerance", "certified_digits"):
            if set(case[key]) != numeric:
                return f"{cid}: {key} covers {sorted(case[key])}, the numeric fields are {sorted(numeric)}"
        for k in sorted(numeric):
            text = case["expected"][k]
            if case["expected_binary64"][k] != binary64.hex_of(binary64.nearest(parse_decimal(text))):
                return f"{cid}: expected_binary64.{k} is not the correctly rounded binary64 of {text}"
            digits = significant_digits(text, DIGITS)
            if case["certified_digits"][k] != digits:
                return f"{cid}: certified_digits.{k} is {case['certified_digits'][k]}, the published text has {digits}"
            if digits > DIGITS or (digits < 30 and last_place(text) > Fraction(1, 10**30)):
                return f"{cid}: {k} keeps {digits} certified digits (the rule: 30 to {DIGITS}, or a last place ≤ 1e-30)"
            tol = case["tolerance"][k]
            if tol["unit"] != units[k] or tol["norm"] != ("circular" if units[k] == "angle" else "absolute"):
                return f"{cid}: tolerance.{k} has unit {tol['unit']}, norm {tol['norm']}; the field is {units[k]}"
    strategy = case["provenance"].get("strategy")
    want = provenance(case["tags"], strategy)
    want["reference"] = reference_version
    if case["provenance"] != want or strategy not in (f"named.{family}", f"strategies.{family}") or \
            (strategy == f"named.{family}") != (want["generator"] == "named"):
        return f"{cid}: provenance {case['provenance']} is not what the generator records"
    if want["generator"] == "drawn" and draws:
        return _prefixed(cid, drawn_tags_problem(family, case))
    return None


#: draws made so far per family: (next k, {id: tags of the draw})
_DRAWS: dict[str, tuple[int, dict]] = {}
#: the furthest draw index searched for a case's id (the full tiers use at most a few thousand)
MAX_DRAW_INDEX = 20_000


def drawn_tags_problem(family: str, case: dict) -> str | None:
    """A drawn case must be a draw of its family's strategy (case k is a pure function of (family, k)),
    with the draw's own tags, and for an expected error the generator's error tags in place of
    ``generic``; None if so, else what is wrong."""
    from .strategies import drawn

    k, seen = _DRAWS.get(family, (0, {}))
    while case["id"] not in seen and k < MAX_DRAW_INDEX:
        inputs, tags = drawn(family, k)
        seen.setdefault(case_id(family, inputs), tags)
        k += 1
    _DRAWS[family] = (k, seen)
    if case["id"] not in seen:
        return f"its inputs are not among the first {MAX_DRAW_INDEX} draws of the {family} strategy"
    want = list(seen[case["id"]])
    if case["expected_error"] is not None:
        want = [t for t in want if t != "generic"] + ["expected-error", f"error:{case['expected_error']}"]
    return None if case["tags"] == want else f"tags {case['tags']} are not the draw's {want}"


def _prefixed(cid: str, problem: str | None) -> str | None:
    return f"{cid}: {problem}" if problem else None


def _named(family: str):
    """{id: (tags, tier)} of the named cases, or None when Hypothesis (the golden extra) is missing."""
    try:
        from .generate import layout, named_cases
    except ImportError:
        return None
    named = named_cases(family)
    sizes = layout(family, len(named))
    out = {}
    for i, (inputs, tags) in enumerate(named):
        out[case_id(family, inputs)] = (tags, "smoke" if i < sizes["smoke"][0] else "ci")
    return out, sizes


def layout_problem(family: str, lines: list[tuple[int, dict]], info: dict) -> str | None:
    """Tiers in order, manifest counts, and the named/drawn layout of every tier generated."""
    order = [TIERS.index(c["tier"]) for _, c in lines]
    if order != sorted(order):
        return f"{family}.jsonl: the lines are not in tier order"
    for t in TIERS:
        n = sum(1 for _, c in lines if in_tier(c["tier"], t))
        if n != info["cases"][t]:
            return f"{family}.jsonl: {n} cases of tier {t}, the manifest says {info['cases'][t]}"
    if any(TIERS.index(c["tier"]) > TIERS.index(info["tier"]) for _, c in lines):
        return f"{family}.jsonl: cases beyond the tier {info['tier']} the manifest says it was generated to"
    found = _named(family)
    if found is None:
        return None
    named, sizes = found
    for n, case in lines:
        if case["provenance"].get("generator") == "named":
            if case["id"] not in named:
                return f"{family}.jsonl:{n} ({case['id']}): marked named, but no named case has these inputs"
            tags, tier = named[case["id"]]
            want = tags + (["expected-error"] if case["expected_error"] is not None and "expected-error" not in tags else [])
            if case["tags"] != want or case["tier"] != tier:
                return f"{family}.jsonl:{n} ({case['id']}): named case with tags {case['tags']}, tier {case['tier']}; " \
                       f"the named list says {want}, {tier}"
        elif case["id"] in named:
            return f"{family}.jsonl:{n} ({case['id']}): a named case marked as drawn"
    upto = TIERS[: TIERS.index(info["tier"]) + 1]
    for t in upto:
        n_named = sum(1 for _, c in lines if c["tier"] == t and c["provenance"].get("generator") == "named")
        n_drawn = sum(1 for _, c in lines if c["tier"] == t and c["provenance"].get("generator") != "named")
        if (n_named, n_drawn) != sizes[t]:
            return (f"{family}.jsonl: tier {t} holds {n_named} named and {n_drawn} drawn cases; "
                    f"the generator puts {sizes[t][0]} and {sizes[t][1]} there")
    return None


def verify(families: list[str] | None = None, tier: str = "full", jobs: int = 1, folder: Path | None = None,
           progress: bool = True, engine: str = "mpmath") -> dict:
    """Raise VerifyError (golden-altered) or EOError (golden-missing) with the first failure; counts per family.

    The first failure is the one a check of the families in order would meet first (per family: the lines
    in order — schema, id, fields, the draw's tags —, the layout, the distribution, then the recomputed
    values in order), however the work is spread: with ``jobs`` > 1 one pool for the whole run takes every
    line's checks and recomputation and the strategies' draws, the costliest families first, while this
    process reads the next family; the findings are then read in that order."""
    if engine == "arb":
        from . import arb
        arb._ctx()                       # missing-extra before any line is read, not a failure of every line
    manifest = read_manifest(folder)
    if not families:
        require_complete(manifest)
    families = families or sorted(manifest["files"])
    version = (manifest.get("generator") or {}).get("eo-reference") if isinstance(manifest.get("generator"), dict) else None
    if not isinstance(version, str):
        raise VerifyError(f"{MANIFEST}: 'generator' does not record the eo-reference version")
    if jobs <= 1:
        return {family: _verify_family(family, manifest, version, tier, engine, None, progress) for family in families}
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        try:
            planned = []
            for family in sorted(families, key=lambda f: -COST.get(f, 1)):      # costliest first: no straggler at the end
                planned.append((family, _submit(pool, family, manifest, version, tier, engine)))
            by_family = dict(planned)
            return {family: _verify_family(family, manifest, version, tier, engine, by_family[family], progress)
                    for family in families}
        except BaseException:
            pool.shutdown(wait=True, cancel_futures=True)
            raise


#: relative cost of one line's recomputation (orders the pool's work, never what is checked)
COST = {"separate": 400, "resection": 60, "tacheometer": 4, "convert": 3, "plane": 3, "jacobian": 2}
#: lines per task sent to a worker (resection and separate: one, they are the long ones)
CHUNK = 24


def _submit(pool, family: str, manifest: dict, version: str, tier: str, engine: str):
    """Every task of one family, submitted: the line tasks (chunks) and the draw blocks; or the exception
    reading the family raised (it is raised when the family's turn comes)."""
    try:
        lines = family_lines(manifest, family)
    except EOError as exc:
        return exc
    items = [(family, n, case, version, tier, engine) for n, case in lines if in_tier(case["tier"], tier)]
    size = 1 if COST.get(family, 1) >= 60 else CHUNK
    line_futures = [pool.submit(_line_tasks, items[i:i + size]) for i in range(0, len(items), size)]
    n_drawn = sum(1 for _, _, c, *_ in items if isinstance(c.get("provenance"), dict) and c["provenance"].get("generator") == "drawn")
    upto = min(MAX_DRAW_INDEX, n_drawn + n_drawn // 20 + 8) if n_drawn else 0
    step = max(50, upto // 8)
    draw_futures = [pool.submit(_draw_block, family, k, min(k + step, upto)) for k in range(0, upto, step)]
    return lines, line_futures, (upto, draw_futures)


def _verify_family(family: str, manifest: dict, version: str, tier: str, engine: str, submitted, progress: bool) -> int:
    """The checks of one family in their order (module doc), from the pool's results when ``submitted``."""
    info = family_entry(manifest, family)
    if submitted is None:
        lines = family_lines(manifest, family)
        # serial: every line's checks first, the recomputations after them, each only when its turn comes
        results = ((_line_task((family, n, case, version, tier, engine), recompute=False)) for n, case in lines
                   if in_tier(case["tier"], tier))
    else:
        if isinstance(submitted, BaseException):
            raise submitted
        lines, line_futures, (upto, draw_futures) = submitted
        results = (r for f in line_futures for r in f.result())
        if draw_futures and family not in _DRAWS:       # the draws the pool made, merged in k order
            seen: dict = {}
            for f in draw_futures:
                for cid, tags in f.result():
                    seen.setdefault(cid, tags)
            _DRAWS[family] = (upto, seen)
    # one tick per case of the tier asked for, when its recomputation is done (in the pool: with its line checks)
    with contextlib.closing(_bar(sum(1 for _, c in lines if isinstance(c, dict) and c.get("tier") in TIERS
                                     and in_tier(c["tier"], tier)), family, progress)) as bar:
        recomputed = []
        seen_ids: set = set()
        for n, case in lines:
            if not in_tier(case["tier"], tier):
                # the lines of other tiers are covered by the manifest's sha256 and the layout check below;
                # the schema, id and field rules are checked on the tier asked for (`--tier smoke` reads 10 of 10,000)
                if not isinstance(case.get("provenance"), dict) or case.get("id") in seen_ids:
                    raise VerifyError(f"{family}.jsonl:{n} ({case.get('id')}): schema: no provenance object, or a repeated id")
                seen_ids.add(case.get("id"))
                continue
            line_problem, value_problem = next(results)
            if submitted is not None:
                bar.update(1)
            if line_problem is not None and line_problem[0] == "crash":
                raise line_problem[1]
            if line_problem is not None and line_problem[0] == "schema":
                raise VerifyError(line_problem[1])
            if (line_problem is not None and line_problem[0] == "id") or case["id"] in seen_ids:
                raise VerifyError(f"{family}.jsonl:{n}: id {case['id']} does not match its inputs, or repeats")
            seen_ids.add(case["id"])
            problem = line_problem[1] if line_problem is not None else None
            if problem is None and case["provenance"]["strategy"].startswith("strategies."):   # generate.provenance: drawn
                try:
                    problem = _prefixed(case["id"], drawn_tags_problem(family, case))
                except EOError as exc:
                    problem = f"{case['id']}: {exc.code}: {exc.message}"
            if problem:
                raise VerifyError(f"{family}.jsonl:{n}: {problem}")
            recomputed.append(value_problem if submitted is not None else (family, case, engine))
        problem = layout_problem(family, lines, info)
        if problem:
            raise VerifyError(problem)
        if "distribution" in info:   # the stated mix (generic share, tags, errors, certificates) is recomputed too
            from . import distribution
            if distribution.summary([case for _, case in lines]) != info["distribution"]:
                raise VerifyError(f"{MANIFEST}: the distribution of {family} differs from its lines")
        values = recomputed if submitted is not None else (_ticked(bar, _value_problem(*item)) for item in recomputed)
        bad = next((r for r in values if r), None)
        if bad:
            raise VerifyError(bad)
        return len(recomputed)


def _ticked(bar, value):
    bar.update(1)
    return value


_VALIDATORS: dict = {}


def _line_tasks(items: list) -> list:
    out = []
    for item in items:
        try:
            out.append(_line_task(item))
        except Exception as exc:      # what the serial run would raise, raised at this line's turn
            out.append((("crash", exc), None))
    return out


def _line_task(item: tuple, recompute: bool = True) -> tuple:
    """(line problem, value problem) of one line of the tier asked for (runs in a worker): the line problem is
    ("schema", message), ("id", None) for an id that is not the hash of the inputs, ("fields", message) or None;
    the value problem (the oracle's recomputation and the tolerances; with ``recompute``) only when it is None."""
    family, n, case, version, tier, engine = item
    line = _line_problem(family, n, case, version)
    if line is not None or not recompute:
        return line, None
    return None, _value_problem(family, case, engine)


def _value_problem(family: str, case: dict, engine: str) -> str | None:
    checker = check_case
    if engine == "arb":                     # the second, independent certifier (eo_reference.golden.arb)
        from .arb import check_item as checker
    try:
        return checker((family, case))
    except Exception as exc:                # reported only if the line's turn comes (a line that fails a later check)
        return f"{case['id']}: the recomputation failed: {type(exc).__name__}: {exc}"


def _line_problem(family: str, n: int, case: dict, version: str) -> tuple | None:
    """Steps 2 and 3 of one line of the tier asked for, but the repeat and the draw (they need the other lines)."""
    if family not in _VALIDATORS:
        _VALIDATORS[family] = (compile_schema(line_schema(family)), jsonschema.Draft202012Validator(line_schema(family)))
    valid, validator = _VALIDATORS[family]
    if not valid(case):
        errors = list(validator.iter_errors(case))
        if errors:            # the compiled validator only decides; jsonschema names the failure
            return "schema", f"{family}.jsonl:{n} ({case.get('id')}): schema: {jsonschema.exceptions.best_match(errors).message}"
        raise AssertionError(f"{family}.jsonl:{n}: the compiled schema and jsonschema disagree")
    if case["id"] != case_id(family, case["inputs"]):
        return "id", None
    try:
        problem = fields_problem(family, case, version, draws=False)
    except EOError as exc:            # a number the reading layer refuses (too long, bad exponent)
        problem = f"{case['id']}: {exc.code}: {exc.message}"
    except OverflowError:             # binary64.nearest of a number no generated line holds
        problem = f"{case['id']}: a number of the line lies beyond the largest binary64 value"
    return ("fields", problem) if problem else None


def _draw_block(family: str, start: int, stop: int) -> list:
    """(id, tags) of the draws start ≤ k < stop of the family's strategy (runs in a worker)."""
    from .strategies import drawn

    out = []
    for k in range(start, stop):
        inputs, tags = drawn(family, k)
        out.append((case_id(family, inputs), tags))
    return out


def toolchain_differences(folder: Path | None = None) -> list[str]:
    """The tools recorded in MANIFEST.json whose installed version differs (they decide generated bytes)."""
    import importlib.metadata
    import platform

    try:
        recorded = json.loads(((folder or golden_dir()) / "MANIFEST.json").read_text(encoding="utf-8")).get("generator", {})
    except (OSError, ValueError, AttributeError):
        return []
    notes = []
    for tool, version in recorded.items():
        if tool == "python":
            installed = platform.python_version()
        else:
            try:
                installed = importlib.metadata.version(tool)
            except importlib.metadata.PackageNotFoundError:
                installed = None
        if installed != version:
            notes.append(f"{tool}: the golden data was made with {version}, "
                         + ("which is not installed" if installed is None else f"{installed} is installed"))
    return notes


class _NoBar:
    def update(self, n):
        pass

    def close(self):
        pass


def _bar(total, family, progress):
    """A progress bar of ``total`` cases (tqdm), or one that shows nothing."""
    if not progress:
        return _NoBar()
    from tqdm import tqdm
    return tqdm(total=total, desc=f"verify {family}", unit="case", leave=False)
