"""``eo-reference golden verify``: any altered byte, case or digit fails, naming the case.

Checks, in order: the manifest's sha256 and counts of every file; each line against the strict
schema of its family; each id against the hash of its inputs; then the values themselves,
recomputed by the oracle at 60 digits (one run: the published digits were certified against a
120-digit run when generated; agreeing with a fresh 60-digit evaluation within one unit of the
last published place — or 1e-52 of the field's scale where the published place lies deeper than
a 60-digit run resolves — re-certifies them).  Resection cases are re-certified more
cheaply: one Gauss–Newton solve at 60 digits started from the published pose must stay within
one unit of its last places (no closed-form start is needed).
"""

from __future__ import annotations

import hashlib
import json
from concurrent.futures import ProcessPoolExecutor
from fractions import Fraction
from pathlib import Path

import jsonschema

from ..errors import EOError
from ..numbers import last_place, parse_decimal
from ..precision import fraction_of, working_precision
from . import case_id, golden_dir, in_tier
from .families import UNITS, compute, distance
from .schema import line_schema

VERIFY_DIGITS = 60
#: what a 60-digit recomputation resolves: one unit of the last published place, or 1e-52 of the
#: field's scale (8 guard digits below the working precision) where the place lies deeper
RESOLUTION = Fraction(1, 10**52)


class VerifyError(Exception):
    pass


def _recompute(family: str, case: dict) -> dict:
    if family in ("resection", "separate") and case["expected"] is not None:
        inputs = dict(case["inputs"])
        from .. import rotation
        names = rotation.convention(inputs["convention"])["angles"]      # the file's keys are sorted
        if family == "resection":
            inputs["initial"] = {"position": [case["expected"][f"{k}_S"] for k in "XYZ"],
                                 "angles": [case["expected"][a] for a in names]}
            inputs["angle_unit"] = "deg"
        return compute(family, inputs)
    return compute(family, case["inputs"])


def check_case(item: tuple[str, dict]) -> str | None:
    """None if the case re-verifies, else the reason (runs in a worker)."""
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
    for field, text in case["expected"].items():
        if units[field] == "text":
            if got.get(field) != text:
                return f"{case['id']}: {field} is {text!r} in the file, {got.get(field)!r} now"
            continue
        value = fraction_of(got[field])
        published = parse_decimal(text)
        diff = distance(units[field], value, published)
        allowance = max(last_place(text), RESOLUTION * (1 + abs(published)))
        if diff > allowance:
            return (f"{case['id']}: {field} = {text} differs from the recomputed value by more than one unit of its "
                    "last place")
        digits = case["certified_digits"][field]
        if digits < 30 and last_place(text) > Fraction(1, 10**30):
            return f"{case['id']}: {field} keeps only {digits} certified digits"
    return None


def verify(families: list[str] | None = None, tier: str = "full", jobs: int = 1, folder: Path | None = None,
           progress: bool = True, engine: str = "mpmath") -> dict:
    """Raise VerifyError with the first failure; return counts per family."""
    folder = folder or golden_dir()
    manifest_path = folder / "MANIFEST.json"
    if not manifest_path.is_file():
        raise EOError("golden-missing", f"{manifest_path} does not exist: no golden data there")
    try:
        manifest = json.loads(manifest_path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise VerifyError(f"cannot read {manifest_path}: {exc}") from None
    families = families or list(manifest["files"])
    counts = {}
    for family in families:
        if family not in manifest["files"]:
            raise VerifyError(f"{family}: not in the manifest")
        info = manifest["files"][family]
        path = folder / info["path"]
        if not path.is_file():
            raise EOError("golden-missing", f"{path} is listed in MANIFEST.json but does not exist")
        data = path.read_bytes()
        if hashlib.sha256(data).hexdigest() != info["sha256"]:
            raise VerifyError(f"{path.name}: sha256 differs from MANIFEST.json (the file was altered)")
        validator = jsonschema.Draft202012Validator(line_schema(family))
        selected, seen = [], set()
        for n, raw in enumerate(data.decode("utf-8").splitlines(), 1):
            try:
                case = json.loads(raw)
            except ValueError:
                raise VerifyError(f"{path.name}:{n}: not JSON") from None
            errors = list(validator.iter_errors(case))
            if errors:
                raise VerifyError(f"{path.name}:{n} ({case.get('id')}): schema: {jsonschema.exceptions.best_match(errors).message}")
            if case["id"] != case_id(family, case["inputs"]) or case["id"] in seen:
                raise VerifyError(f"{path.name}:{n}: id {case['id']} does not match its inputs, or repeats")
            seen.add(case["id"])
            if in_tier(case["tier"], tier):
                selected.append((family, case))
        want = info["cases"][tier] if tier in info["cases"] else None
        if want is not None and want != len(selected):
            raise VerifyError(f"{path.name}: {len(selected)} cases of tier {tier}, the manifest says {want}")
        checker = check_case
        if engine == "arb":                     # the second, independent certifier (eo_reference.golden.arb)
            from .arb import check_item as checker
        if jobs > 1:
            with ProcessPoolExecutor(max_workers=jobs) as pool:
                results = list(_bar(pool.map(checker, selected, chunksize=8), len(selected), family, progress))
        else:
            results = list(_bar(map(checker, selected), len(selected), family, progress))
        bad = [r for r in results if r]
        if bad:
            raise VerifyError(bad[0] + (f" (and {len(bad) - 1} more)" if len(bad) > 1 else ""))
        counts[family] = len(selected)
    return counts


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
                installed = "not installed"
        if installed != version:
            notes.append(f"{tool}: the golden data was made with {version}, {installed} is installed")
    return notes


def _bar(iterable, total, family, progress):
    if not progress:
        return iterable
    from tqdm import tqdm
    return tqdm(iterable, total=total, desc=f"verify {family}", unit="case", leave=False)
