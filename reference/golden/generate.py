"""``eo-reference golden generate``: draw cases, compute certified expectations and tolerances.

Conventions
-----------
* Cases are drawn by the strategies of eo_reference.golden.strategies (case k of a family a pure
  function of (family, k): the same cases in any process), plus the named categories;
  duplicates (same id) are dropped.
* Expected values are certified (reference.precision.certify at 50 digits: computed at 60 and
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
from ..precision import Certified, certify, fraction_of, working_precision
from . import DATA_VERSION, SCHEMA_VERSION, TIERS, canonical, case_id, golden_dir
from . import binary64, distribution
from .families import FAMILIES, UNITS, compute, distance

#: cases per family and tier (cumulative counts: smoke ⊂ ci ⊂ full)
COUNTS = {
    "dms": (10, 100, 1660), "direction": (10, 100, 1500), "plane": (10, 100, 800), "nadir": (10, 100, 1000),
    "tacheometer": (10, 100, 800), "rotation": (10, 100, 2000), "collinearity": (10, 100, 1200),
    "jacobian": (10, 100, 600), "resection": (10, 60, 400), "separate": (10, 40, 40),
}
# (separate: its full tier is its ci tier for now — 200 cases of it take about an hour of a shared core;
# dms carries the 160 cases more, so that the golden data still holds 10,000 cases)
#: keys whose string values are never numbers (ids, names, DMS text, modes)
NON_NUMERIC = {"id", "text", "convention", "mode", "kind", "model", "angle_unit", "places", "unknowns",
               "image_unit", "object_unit", "length_unit", "normalise"}
DIGITS = 50
SENSITIVITY_DIGITS = 30
PERTURBATIONS = 3
SENSITIVITY_FACTOR = 128     # tol = 128·S + 16·ulp(scale of the field) + 8·ulp(value)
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
    def bump(q: Fraction) -> str:
        x = binary64.nearest(q)
        step = binary64.ulp(x)
        return binary64.decimal_of(x + step if rnd.getrandbits(1) else x - step)
    return _map_numbers(inputs, bump)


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
    e = len(str(q.numerator)) - len(str(q.denominator))
    while Fraction(10) ** e > q:
        e -= 1
    while Fraction(10) ** (e + 1) <= q:
        e += 1
    k = e - 2
    n = -((-q) // (Fraction(10) ** k))      # ceiling
    if n >= 1000:
        n, k = -((-n) // 10), k + 1
    return f"{n}e{k}"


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
        sens = {k: Fraction(0) for k in numeric}
        rnd = random.Random(int(hashlib.sha256(cid.encode()).hexdigest()[:16], 16))
        for _ in range(PERTURBATIONS):
            try:
                with working_precision(SENSITIVITY_DIGITS):
                    moved = compute(family, _perturbed(inputs, rnd))
            except EOError:
                continue
            for k in numeric:
                if k in moved and isinstance(moved[k], mpmath.mpf):
                    a, b = fraction_of(moved[k]), fraction_of(numeric[k].value)
                    sens[k] = max(sens[k], distance(units[k], a, b))
        line["expected"] = {k: (v.text if isinstance(v, Certified) else v) for k, v in expected.items()}
        line["expected_binary64"] = {k: binary64.hex_of(binary64.nearest(parse_decimal(v.text))) for k, v in numeric.items()}
        line["expected_error"] = None
        line["tolerance"] = {}
        scales = _scales(inputs)
        for k, v in numeric.items():
            q = parse_decimal(v.text)
            scale = scales[units[k]]
            tol = (SENSITIVITY_FACTOR * sens[k] + 8 * binary64.ulp(binary64.nearest(q))
                   + (16 * binary64.ulp(binary64.nearest(scale)) if scale else 0))
            line["tolerance"][k] = {"abs": _round_up(tol), "unit": units[k],
                                    "norm": "circular" if units[k] == "angle" else "absolute"}
        line["certified_digits"] = {k: v.digits for k, v in numeric.items()}
        line["certificates"] = certificates(family, inputs, line["expected"])
    line["tags"] = tags
    line["provenance"] = {"generator": "drawn" if strategy.startswith("strategies.") else "named", "strategy": strategy,
                          "reference": __version__}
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


def plan(family: str, tier: str) -> list[tuple]:
    """The ordered tasks of a family up to ``tier``.

    smoke: half its quota from the named cases, the rest drawn; ci: the other named cases and
    drawn ones up to the ci count; full: drawn ones up to the full count.
    """
    from .strategies import named as named_cases

    quota = dict(zip(TIERS, COUNTS[family]))
    seen: set[str] = set()

    def fresh(items):
        for inputs, tags in items:
            cid = case_id(family, inputs)
            if cid not in seen:
                seen.add(cid)
                yield inputs, tags

    named = list(fresh((i, t) for i, t, _ in named_cases(family)))
    n_named_smoke = min(len(named), quota["smoke"] // 2)
    # at least half of every tier beyond smoke is drawn at random, however many named cases there are
    need = max(quota[tier] - len(named), quota[tier] // 2) if tier != "smoke" else quota["smoke"] - n_named_smoke
    drawn = list(fresh(draw(family, max(need, 0) + 20)))[: max(need, 0)]
    tasks = [(family, i, t, "smoke", f"named.{family}") for i, t in named[:n_named_smoke]]
    n_drawn_smoke = quota["smoke"] - n_named_smoke
    tasks += [(family, i, t, "smoke", f"strategies.{family}") for i, t in drawn[:n_drawn_smoke]]
    if tier == "smoke":
        return tasks
    tasks += [(family, i, t, "ci", f"named.{family}") for i, t in named[n_named_smoke:]]
    rest = drawn[n_drawn_smoke:]
    n_ci = max(quota["ci"] - len(named), quota["ci"] // 2) - n_drawn_smoke
    tasks += [(family, i, t, "ci", f"strategies.{family}") for i, t in rest[:n_ci]]
    if tier == "ci":
        return tasks
    tasks += [(family, i, t, "full", f"strategies.{family}") for i, t in rest[n_ci:]]
    return tasks


def write_family(family: str, lines: list[dict], folder: Path) -> dict:
    order = {t: i for i, t in enumerate(TIERS)}
    lines = sorted(lines, key=lambda l: order[l["tier"]])          # stable: generation order within a tier
    text = "".join(canonical(l) + "\n" for l in lines)
    path = folder / f"{family}.jsonl"
    path.write_text(text, encoding="utf-8")
    counts = {t: sum(1 for l in lines if order[l["tier"]] <= order[t]) for t in TIERS}
    return {"path": path.name, "sha256": hashlib.sha256(text.encode("utf-8")).hexdigest(), "cases": counts,
            "bytes": len(text.encode("utf-8"))}


def versions() -> dict:
    import flint
    import sympy

    return {"eo-reference": __version__, "mpmath": mpmath.__version__, "python-flint": flint.__version__,
            "sympy": sympy.__version__, "python": platform.python_version()}


def generate(families: list[str] | None = None, tier: str = "full", jobs: int = 1, folder: Path | None = None,
             progress: bool = True) -> dict:
    from .schema import write_schemas

    folder = folder or golden_dir()
    folder.mkdir(parents=True, exist_ok=True)
    families = families or list(FAMILIES)
    manifest_path = folder / "MANIFEST.json"
    manifest = json.loads(manifest_path.read_text(encoding="utf-8")) if manifest_path.exists() else {"files": {}}
    write_schemas(folder / "schema")
    for family in families:
        tasks = plan(family, tier)
        if jobs > 1:
            with ProcessPoolExecutor(max_workers=jobs) as pool:
                results = pool.map(build, tasks, chunksize=4)
                lines = list(_bar(results, len(tasks), family, progress))
        else:
            lines = list(_bar(map(build, tasks), len(tasks), family, progress))
        manifest["files"][family] = write_family(family, lines, folder)
        manifest["files"][family]["distribution"] = distribution.summary(lines)
    manifest.update({"schema_version": SCHEMA_VERSION, "data_version": DATA_VERSION, "generator": versions(),
                     "tier_generated": tier})
    manifest["files"] = dict(sorted(manifest["files"].items()))
    manifest_path.write_text(json.dumps(manifest, indent=2, ensure_ascii=False) + "\n", encoding="utf-8")
    from .readme import write_readme
    write_readme(folder, manifest)
    return manifest


def _bar(iterable, total: int, family: str, progress: bool):
    if not progress:
        return iterable
    from tqdm import tqdm
    return tqdm(iterable, total=total, desc=family, unit="case", leave=False)
