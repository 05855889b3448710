"""``eo-reference golden generate``: draw cases, compute certified expectations and tolerances.

Conventions
-----------
* Cases are drawn by the strategies of eo_reference.golden.strategies (case k of a family a pure
  function of (family, k): the same cases in any process), plus the named categories;
  duplicates (same id) are dropped.
* Expected values are certified (eo_reference.precision.certify at 50 digits: computed at 60 and
  120) and published with every certified digit, with the correctly rounded binary64 value in
  hex beside each.  Inputs are echoed as binary64 hex too (``inputs_binary64``).
* Tolerance for float64 candidates, per numeric field, from the case's own conditioning:
  S = the largest change of the field over three deterministic ±1-ulp perturbations of every
  numeric input together (evaluated by the oracle at 30 digits), and
  tol = 128·S + 16·ulp(scale) + 8·ulp(expected), rounded up to 3 significant digits; absolute,
  in the field's unit; angles (unit ``angle``) compared on the circle.  128·S allows a float64
  algorithm the backward error of a long chain (eigenvectors, iterations) on every input; the
  scale term — 16 ulp of the largest input of the field's kind (lengths, image coordinates,
  360° for angles, 1 for direction cosines) — covers results found by cancellation (a residual
  of exactly coplanar points is 0 whatever the inputs, but float64 computes it from numbers of
  that size); 8 ulp covers the final rounding.
* Statistics of noise-free cases (:data:`STATISTICS`: σ0 of resection and separate, where
  σ0 ≤ rules.NOISE_FREE_SIGMA0): the tolerance is also at most σ0/:data:`STATISTIC_RATIO`,
  relative to its own size, so that an answer σ0 = 0 fails (:func:`statistic_cap`).  A case
  where the rule above gives more than that (σ0 within what binary64 inputs resolve) is not
  published: the generator raises, and the case must publish its images to fewer digits.
* The same inputs give the same bytes: generation is deterministic and parallel only over
  cases, whose order is fixed before the pool starts.
"""

from __future__ import annotations

import hashlib
import json
import platform
import random
from concurrent.futures import ProcessPoolExecutor
from fractions import Fraction
from pathlib import Path
from typing import Any

import mpmath

from .. import __version__
from ..errors import EOError
from ..numbers import parse_decimal
from ..precision import Certified, certify, decimal_digits, fraction_of, working_precision
from . import DATA_VERSION, SCHEMA_VERSION, TIERS, canonical, case_id, golden_dir
from . import binary64, distribution
from .families import FAMILIES, UNITS, compute

#: cases per family and tier (cumulative counts: smoke ⊂ ci ⊂ full)
COUNTS = {
    "dms": (10, 100, 1500), "direction": (10, 100, 1500), "plane": (10, 100, 800), "nadir": (10, 100, 1000),
    "tacheometer": (10, 100, 800), "rotation": (10, 100, 2000), "collinearity": (10, 100, 1200),
    "jacobian": (10, 100, 600), "resection": (10, 60, 400), "separate": (10, 40, 200),
}
#: keys whose string values are never numbers (ids, names, DMS text, modes)
NON_NUMERIC = {"id", "text", "convention", "mode", "kind", "model", "angle_unit", "places", "unknowns",
               "image_unit", "object_unit", "length_unit", "normalise"}
DIGITS = 50
SENSITIVITY_DIGITS = 30
PERTURBATIONS = 3
SENSITIVITY_FACTOR = 128     # tol = 128·S + 16·ulp(scale of the field) + 8·ulp(value)
#: fields that are statistics of the fit, per family: their tolerance in a noise-free case is relative
STATISTICS = {"resection": ("sigma0",), "separate": ("sigma0",)}
STATISTIC_RATIO = 4          # a noise-free case's statistic: tol ≤ value / 4 (σ0 = 0, or 25 % off, fails)
#: input keys holding lengths in the object unit (the scale of a length field's rounding)
LENGTH_KEYS = {"points", "point", "towards", "xyz", "station", "camera_offset", "camera_centre", "position", "object", "plane"}
IMAGE_KEYS = {"image", "f", "x0", "y0"}


def _map_numbers(obj: Any, fn, key: str | None = None) -> Any:
    """Apply fn to every numeric decimal string in the inputs (by key, see NON_NUMERIC)."""
    if isinstance(obj, dict):
        return {k: _map_numbers(v, fn, k) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_map_numbers(v, fn, key) for v in obj]
    if isinstance(obj, str) and key not in NON_NUMERIC:
        try:
            q = parse_decimal(obj)
        except EOError:
            return obj
        return fn(q)
    return obj


def _hexes(inputs: dict) -> dict:
    return _map_numbers(inputs, lambda q: binary64.hex_of(binary64.nearest(q)))


def _perturbed(inputs: dict, rnd: random.Random) -> dict:
    return _perturbations(inputs, rnd, 1)[0]


def _perturbations(inputs: dict, rnd: random.Random, count: int) -> list[dict]:
    """``count`` successive draws of :func:`_perturbed` (the same bits of ``rnd``, in the same order): every
    numeric input x (its binary64 value) moved to x + ulp(x) or x − ulp(x) by one random bit each, input
    after input in key order, one perturbation after the other.  Each input is read and rounded once."""
    leaves: list[tuple[Fraction, Fraction]] = []     # (x − ulp(x), x + ulp(x)) of each numeric input x

    def collect(q: Fraction) -> int:
        leaves.append(binary64.neighbours(q))
        return len(leaves) - 1
    shape = _map_numbers(inputs, collect)
    out = []
    for _ in range(count):
        texts = [binary64.decimal_of(up if rnd.getrandbits(1) else down) for down, up in leaves]
        out.append(_fill(shape, texts))
    return out


def _fill(shape: Any, texts: list[str]) -> Any:
    """``shape`` (inputs whose numbers were replaced by their index) with each index replaced by its text."""
    if isinstance(shape, dict):
        return {k: _fill(v, texts) for k, v in shape.items()}
    if isinstance(shape, list):
        return [_fill(v, texts) for v in shape]
    if isinstance(shape, int) and not isinstance(shape, bool):
        return texts[shape]
    return shape


def _scales(inputs: dict) -> dict[str, Fraction]:
    """The largest magnitude among the inputs of each kind: the size of the numbers a float64
    algorithm must combine, whose roundings bound the error of a result found by cancellation."""
    found = {"m": Fraction(0), "image": Fraction(0)}

    def visit(obj, key=None):
        if isinstance(obj, dict):
            for k, v in obj.items():
                visit(v, k)
        elif isinstance(obj, list):
            for v in obj:
                visit(v, key)
        elif isinstance(obj, str) and key not in NON_NUMERIC:
            try:
                q = abs(parse_decimal(obj))
            except EOError:
                return
            if key in LENGTH_KEYS:
                found["m"] = max(found["m"], q)
            elif key in IMAGE_KEYS:
                found["image"] = max(found["image"], q)

    visit(inputs)
    return {"m": found["m"], "image": found["image"], "deg": Fraction(360), "angle": Fraction(360), "1": Fraction(1),
            "mixed": Fraction(0)}


def _round_up(q: Fraction) -> str:
    """A positive rational rounded up to 3 significant digits, as decimal text ``NNNeK``."""
    if q <= 0:
        return "0"
    a, b = q.numerator, q.denominator
    e = decimal_digits(a) - decimal_digits(b)      # floor(log10 q) is e or e − 1
    if (a if e >= 0 else a * 10 ** -e) < (b * 10 ** e if e >= 0 else b):
        e -= 1
    k = e - 2
    n = -(-a // (b * 10 ** k)) if k >= 0 else -(-(a * 10 ** -k) // b)      # ceiling of q / 10**k
    if n >= 1000:
        n, k = -((-n) // 10), k + 1
    return f"{n}e{k}"


def perturbation_seed(cid: str) -> int:
    return int(hashlib.sha256(cid.encode()).hexdigest()[:16], 16)


def sensitivity(family: str, inputs: dict, cid: str, reference: dict[str, Fraction], prepare=None) -> dict[str, Fraction]:
    """S per numeric field: the largest change from ``reference`` over the PERTURBATIONS seeded
    ±1-ulp perturbations of every numeric input (at SENSITIVITY_DIGITS; a perturbation the oracle
    refuses is skipped).  ``inputs`` must be in generation key order (the order decides which input
    each random bit moves).  ``prepare`` may amend each perturbed input (verify adds a start)."""
    units = UNITS[family]
    # the largest distance so far per field as integers (numerator, denominator): a moved value is an exact
    # mpf and a reference an exact rational, so the distance is exact; one Fraction per field at the end
    refs = {k: (Fraction(b).numerator, Fraction(b).denominator) for k, b in reference.items()}
    worst = {k: (0, 1) for k in reference}
    rnd = random.Random(perturbation_seed(cid))
    for moved_inputs in _perturbations(inputs, rnd, PERTURBATIONS):
        if prepare is not None:
            moved_inputs = prepare(moved_inputs)
        try:
            with working_precision(SENSITIVITY_DIGITS):
                moved = compute(family, moved_inputs)
        except EOError:
            continue
        for k, ref in refs.items():
            if k in moved and isinstance(moved[k], mpmath.mpf):
                (n, d), (wn, wd) = _exact_distance(units[k] == "angle", moved[k], ref), worst[k]
                if n * wd > wn * d:
                    worst[k] = (n, d)
    return {k: Fraction(n, d) for k, (n, d) in worst.items()}


def _exact_distance(angle: bool, x: mpmath.mpf, ref: tuple[int, int]) -> tuple[int, int]:
    """families.distance(unit, fraction_of(x), n/d) for ref = (n, d), as (numerator, denominator) in integers
    (``angle``: on the circle, mod 360)."""
    sign, man, exp, _ = x._mpf_
    if not man and exp:
        raise ValueError(f"not a finite number: {x}")
    m = -int(man) if sign else int(man)
    rn, den = ref
    if exp >= 0:                       # x = m·2**exp over den
        diff = abs((m << exp) * den - rn)
    else:                              # both over den·2**-exp
        diff, den = abs(m * den - (rn << -exp)), den << -exp
    if angle:
        turn = 360 * den
        diff %= turn
        diff = min(diff, turn - diff)
    return diff, den


def tolerance_value(sens: Fraction, value: Fraction, scale: Fraction) -> Fraction:
    """The exact tolerance before rounding: 128·S + 8·ulp(value) + 16·ulp(scale)."""
    return SENSITIVITY_FACTOR * sens + value_ulps(value) + scale_ulps(scale)


def value_ulps(value: Fraction) -> Fraction:
    """The rule's final-rounding term, 8·ulp(value)."""
    return 8 * binary64.ulp(binary64.nearest(value))


def scale_ulps(scale: Fraction) -> Fraction:
    """The rule's cancellation term, 16·ulp(scale) (0 for a field without a scale)."""
    return 16 * binary64.ulp(binary64.nearest(scale)) if scale else Fraction(0)


def statistic_cap(family: str, field: str, expected: dict[str, Fraction]) -> Fraction | None:
    """The relative bound value/STATISTIC_RATIO on the tolerance of a statistic of a noise-free case
    (σ0 ≤ rules.NOISE_FREE_SIGMA0), or None where the field has none."""
    from .rules import NOISE_FREE_SIGMA0

    if field not in STATISTICS.get(family, ()) or not 0 < expected["sigma0"] <= NOISE_FREE_SIGMA0:
        return None
    return abs(expected[field]) / STATISTIC_RATIO


def capped_tolerance(family: str, field: str, expected: dict[str, Fraction], tol: Fraction) -> Fraction:
    """``tol`` (:func:`tolerance_value`) under :func:`statistic_cap`, before rounding."""
    cap = statistic_cap(family, field, expected)
    return tol if cap is None else min(tol, cap)


def tolerance_entry(unit_name: str, tol: Fraction) -> dict:
    return {"abs": _round_up(tol), "unit": unit_name, "norm": "circular" if unit_name == "angle" else "absolute"}


def provenance(tags: list[str], strategy: str) -> dict:
    return {"generator": "drawn" if strategy.startswith("strategies.") else "named", "strategy": strategy,
            "reference": __version__}


def build(task: tuple) -> dict:
    """One case line (runs in a worker process)."""
    family, inputs, tags, tier, strategy = task
    cid = case_id(family, inputs)
    line = {"id": cid, "family": family, "tier": tier, "inputs": inputs, "inputs_binary64": _hexes(inputs)}
    try:
        expected = certify(lambda: compute(family, inputs), DIGITS)
    except EOError as exc:
        line.update(expected=None, expected_binary64=None, expected_error=exc.code, tolerance=None, certified_digits=None,
                    certificates=None)
        if "expected-error" not in tags:
            if strategy.startswith("named."):
                raise RuntimeError(f"{cid}: a named case not tagged expected-error raised {exc.code}: {exc.message}")
            tags = [t for t in tags if t != "generic"] + ["expected-error", f"error:{exc.code}"]
        elif f"error:{exc.code}" not in tags:
            raise RuntimeError(f"{cid}: tagged {[t for t in tags if t.startswith('error:')]}, the oracle raised {exc.code}")
    else:
        if "expected-error" in tags:
            raise RuntimeError(f"{cid}: tagged expected-error, but the oracle computes a value")
        units = UNITS[family]
        numeric = {k: v for k, v in expected.items() if isinstance(v, Certified)}
        sens = sensitivity(family, inputs, cid, {k: fraction_of(v.value) for k, v in numeric.items()})
        line["expected"] = {k: (v.text if isinstance(v, Certified) else v) for k, v in expected.items()}
        line["expected_binary64"] = {k: binary64.hex_of(binary64.nearest(parse_decimal(v.text))) for k, v in numeric.items()}
        line["expected_error"] = None
        line["tolerance"] = {}
        scales = _scales(inputs)
        published = {k: parse_decimal(v.text) for k, v in numeric.items()}
        for k, v in numeric.items():
            tol = tolerance_value(sens[k], published[k], scales[units[k]])
            cap = statistic_cap(family, k, published)
            if cap is not None and tol > cap:
                raise RuntimeError(f"{cid}: noise-free {k} = {v.text} lies within what binary64 inputs resolve "
                                   f"(the rule's tolerance {_round_up(tol)} exceeds {k}/{STATISTIC_RATIO}): "
                                   "publish the case's images to fewer digits")
            line["tolerance"][k] = tolerance_entry(units[k], capped_tolerance(family, k, published, tol))
        line["certified_digits"] = {k: v.digits for k, v in numeric.items()}
        line["certificates"] = certificates(family, inputs, line["expected"])
    line["tags"] = tags
    line["provenance"] = provenance(tags, strategy)
    return line


def certificates(family: str, inputs: dict, expected: dict) -> dict:
    """The certificate of each numeric field: ``ball`` (an Arb ball inside the published last-place interval),
    ``krawczyk`` (an Arb enclosure of the optimum inside it), else ``two-precision`` (eo_reference.golden.arb)."""
    from . import arb

    return arb.certificates(family, inputs, expected)


def draw(family: str, n: int) -> list[tuple[dict, list[str]]]:
    """The first n drawn cases of the family: case k is a pure function of (family, k)
    (eo_reference.golden.strategies.Draw), whatever the process has imported or run before."""
    from .strategies import drawn

    return [drawn(family, k) for k in range(n)]


def layout(family: str, n_named: int) -> dict[str, tuple[int, int]]:
    """(named, drawn) cases of each tier, not cumulative, for a family with ``n_named`` named cases.

    smoke: half its quota from the named cases, the rest drawn; ci: the other named cases and
    drawn ones up to the ci count (at least half of it drawn); full: drawn ones up to the full count.
    """
    quota = dict(zip(TIERS, COUNTS[family]))
    n_named_smoke = min(n_named, quota["smoke"] // 2)
    n_drawn_smoke = quota["smoke"] - n_named_smoke
    n_ci = max(quota["ci"] - n_named, quota["ci"] // 2) - n_drawn_smoke
    n_full = max(quota["full"] - n_named, quota["full"] // 2) - n_drawn_smoke - n_ci
    return {"smoke": (n_named_smoke, n_drawn_smoke), "ci": (n_named - n_named_smoke, n_ci), "full": (0, n_full)}


def named_cases(family: str) -> list[tuple[dict, list[str]]]:
    """The family's named cases in plan order, duplicates (same id) dropped."""
    from .strategies import named

    seen: set[str] = set()
    out = []
    for inputs, tags, _reason in named(family):
        cid = case_id(family, inputs)
        if cid not in seen:
            seen.add(cid)
            out.append((inputs, tags))
    return out


def plan(family: str, tier: str) -> list[tuple]:
    """The ordered tasks of a family up to ``tier`` (the sizes of :func:`layout`)."""
    named = named_cases(family)
    seen = {case_id(family, i) for i, _ in named}
    sizes = layout(family, len(named))
    # draws are a pure function of (family, k): every tier is a prefix of the same sequence
    from .strategies import drawn as drawn_case

    need = sum(sizes[t][1] for t in TIERS[: TIERS.index(tier) + 1])
    drawn, k = [], 0
    while len(drawn) < need:      # the first `need` draws whose id is new
        inputs, tags = drawn_case(family, k)
        k += 1
        cid = case_id(family, inputs)
        if cid not in seen:
            seen.add(cid)
            drawn.append((inputs, tags))
    tasks, used_named, used_drawn = [], 0, 0
    for t in TIERS[: TIERS.index(tier) + 1]:
        n_named, n_drawn = sizes[t]
        tasks += [(family, i, g, t, f"named.{family}") for i, g in named[used_named:used_named + n_named]]
        tasks += [(family, i, g, t, f"strategies.{family}") for i, g in drawn[used_drawn:used_drawn + n_drawn]]
        used_named += n_named
        used_drawn += n_drawn
    return tasks


def family_text(lines: list[dict]) -> str:
    order = {t: i for i, t in enumerate(TIERS)}
    lines = sorted(lines, key=lambda l: order[l["tier"]])          # stable: generation order within a tier
    return "".join(canonical(l) + "\n" for l in lines)


def family_entry(family: str, lines: list[dict], text: str, tier: str) -> dict:
    order = {t: i for i, t in enumerate(TIERS)}
    counts = {t: sum(1 for l in lines if order[l["tier"]] <= order[t]) for t in TIERS}
    data = text.encode("utf-8")
    return {"path": f"{family}.jsonl", "sha256": hashlib.sha256(data).hexdigest(), "cases": counts,
            "bytes": len(data), "tier": tier}


def versions() -> dict:
    import flint
    import sympy

    return {"eo-reference": __version__, "mpmath": mpmath.__version__, "python-flint": flint.__version__,
            "sympy": sympy.__version__, "python": platform.python_version()}


def _existing(folder: Path, families: list[str], tier: str) -> dict:
    """The manifest already in ``folder`` (``{"files": {}}`` if none), after the no-truncation rule:
    a family is never rewritten to a lower tier than the folder holds (``usage``: write the subset
    to a new folder with --dir).  A folder whose manifest does not read is only overwritten whole
    (every family, tier full)."""
    from .manifest import MANIFEST, read_manifest

    if not (folder / MANIFEST).exists():
        stray = sorted(p.name for p in folder.glob("*.jsonl")) if folder.is_dir() else []
        if stray and (sorted(families) != sorted(FAMILIES) or tier != "full"):
            raise EOError("usage", f"{folder} holds golden files ({', '.join(stray[:3])}…) but no manifest: "
                                   "only a complete full generation may write there; use a new folder (--dir)")
        return {"files": {}}
    try:
        manifest = read_manifest(folder)
    except EOError as exc:
        if sorted(families) == sorted(FAMILIES) and tier == "full":
            return {"files": {}}
        raise EOError("usage", f"the golden data in {folder} does not read ({exc.code}: {exc.message}); only a "
                               "complete full generation may replace it; use a new folder (--dir)") from None
    for family in families:
        held = manifest["files"].get(family)
        if held and TIERS.index(held["tier"]) > TIERS.index(tier):
            raise EOError("usage", f"{folder} holds {family} to tier {held['tier']} ({held['cases'][held['tier']]} cases); "
                                   f"generating tier {tier} there would truncate it: use a new folder (--dir)")
    return {"files": dict(manifest["files"]), "generator": manifest.get("generator")}


def generate(families: list[str] | None = None, tier: str = "full", jobs: int = 1, folder: Path | None = None,
             progress: bool = True) -> dict:
    """Generate ``families`` up to ``tier`` into ``folder``, merging with what it holds.

    Nothing is truncated (:func:`_existing`); every file is first written to a temporary folder
    beside the data, then moved into place by rename, MANIFEST.json last (a run that stops half way
    leaves the old manifest, which then names the changed files: verify fails, nothing passes).
    """
    import os
    import shutil
    import tempfile

    from .manifest import MANIFEST, REQUIRED, set_digest
    from .readme import write_readme
    from .schema import write_schemas

    folder = folder or golden_dir()
    families = families or list(FAMILIES)
    unknown = [f for f in families if f not in FAMILIES]
    if unknown:
        raise EOError("usage", f"unknown families {unknown}; families: {', '.join(FAMILIES)}")
    if folder.exists() and not folder.is_dir():
        raise EOError("output-path", f"{folder} is not a folder")
    if not folder.parent.resolve().is_dir():
        raise EOError("output-path", f"the folder of {folder} does not exist")
    existing = _existing(folder, families, tier)
    texts: dict[str, str] = {}
    files = dict(existing["files"])
    for family in families:
        tasks = plan(family, tier)
        if jobs > 1:
            with ProcessPoolExecutor(max_workers=jobs) as pool:
                results = pool.map(build, tasks, chunksize=4)
                lines = list(_bar(results, len(tasks), family, progress))
        else:
            lines = list(_bar(map(build, tasks), len(tasks), family, progress))
        texts[family] = family_text(lines)
        files[family] = family_entry(family, lines, texts[family], tier)
        files[family]["distribution"] = distribution.summary(lines)
    files = dict(sorted(files.items()))
    tiers = {info["tier"] for info in files.values()}
    manifest = {"files": files, "families": list(REQUIRED), "digest": set_digest(files),
                "schema_version": SCHEMA_VERSION, "data_version": DATA_VERSION, "generator": versions(),
                "tier_generated": tiers.pop() if len(tiers) == 1 else "mixed"}
    folder.mkdir(exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=".generate-", dir=folder))
    try:
        for family, text in texts.items():
            (tmp / f"{family}.jsonl").write_text(text, encoding="utf-8")
        write_schemas(tmp / "schema")
        write_readme(tmp, manifest)
        (tmp / MANIFEST).write_text(json.dumps(manifest, indent=2, ensure_ascii=False) + "\n", encoding="utf-8")
        (folder / "schema").mkdir(exist_ok=True)
        for name in sorted(p.name for p in (tmp / "schema").iterdir()):
            os.replace(tmp / "schema" / name, folder / "schema" / name)
        for name in [f"{f}.jsonl" for f in texts] + ["README.md", MANIFEST]:      # the manifest last
            os.replace(tmp / name, folder / name)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return manifest


def _bar(iterable, total: int, family: str, progress: bool):
    if not progress:
        return iterable
    from tqdm import tqdm
    return tqdm(iterable, total=total, desc=family, unit="case", leave=False)


COUNTS["convert"] = (10, 300, 1200)  # the convert family (reference/golden/convert_family.py)
NON_NUMERIC |= {"from", "to"}


def remanifest(folder: Path | None = None) -> dict:
    """Rewrite MANIFEST.json and README.md of ``folder`` from the family files it holds, recomputing
    nothing but hashes, counts and the distribution (after a merge of separately generated families)."""
    from .manifest import MANIFEST, REQUIRED, set_digest
    from .readme import write_readme
    from .schema import write_schemas

    folder = folder or golden_dir()
    files = {}
    for family in REQUIRED:
        text = (folder / f"{family}.jsonl").read_text(encoding="utf-8")
        lines = [json.loads(raw) for raw in text.splitlines()]
        files[family] = family_entry(family, lines, text, "full")
        files[family]["distribution"] = distribution.summary(lines)
    manifest = {"files": files, "families": list(REQUIRED), "digest": set_digest(files),
                "schema_version": SCHEMA_VERSION, "data_version": DATA_VERSION, "generator": versions(),
                "tier_generated": "full"}
    write_schemas(folder / "schema")
    write_readme(folder, manifest)
    from ..output import write_atomic
    write_atomic(folder / MANIFEST, json.dumps(manifest, indent=2, ensure_ascii=False) + "\n")
    return manifest
