"""MANIFEST.json: what a golden folder must hold, read so that no malformed shape gets past it.

Conventions
-----------
* ``families`` lists every family a golden set must have: always :data:`REQUIRED` (fixed here,
  in code), so that a family deleted together with its entry is still missed.  ``files`` holds
  the families present, each ``{path, sha256, cases: {smoke, ci, full}, bytes, tier}`` (``tier``
  the tier it was generated to); a set is *complete* when ``files`` covers ``families``.
* ``digest`` is the sha256 of the canonical JSON of ``files``: any entry edited, added or
  removed without recomputing it is caught.
* Every problem is an :class:`~eo_reference.errors.EOError`: ``golden-missing`` when the
  manifest or a listed file is not there, ``golden-altered`` for everything else (not JSON, a
  list, ``{}``, an entry without ``path``/``sha256``/``cases``, an unknown family, a file that is
  a folder, a sha256 that differs, a line that is not a JSON object) — never ``internal``.
"""

from __future__ import annotations

import hashlib
import re
from pathlib import Path

from .. import reading
from ..errors import EOError
from . import TIERS, canonical, golden_dir
from .names import FAMILY_NAMES

#: the families every complete golden set holds (compared with the manifest's ``families``)
REQUIRED = tuple(sorted(FAMILY_NAMES))
MANIFEST = "MANIFEST.json"
#: largest golden file read (bytes); the committed files are a few MB each
MAX_FILE_BYTES = 256 << 20
_SHA = re.compile(r"[0-9a-f]{64}")


class GoldenAltered(EOError):
    """``golden-altered``: a golden file, case or field that differs from the manifest, the schema,
    the generator's rules or the oracle (``verify.VerifyError`` is this class)."""

    def __init__(self, message: str):
        super().__init__("golden-altered", message)


def _altered(message: str) -> EOError:
    return GoldenAltered(message)


def set_digest(files: dict) -> str:
    """The digest of a golden set: sha256 of the canonical JSON of the manifest's ``files``."""
    return hashlib.sha256(canonical(files).encode("utf-8")).hexdigest()


def _read_bytes(path: Path, what: str) -> bytes:
    if not path.exists():
        raise EOError("golden-missing", f"{path} does not exist: {what}")
    if not path.is_file():
        raise _altered(f"{path} is not a regular file (a folder?): {what}")
    try:
        return reading.read_bytes(path, MAX_FILE_BYTES)
    except EOError as exc:
        raise EOError("golden-missing" if exc.code == "unreadable" else "golden-altered", exc.message) from None


def _plain(obj):
    """Reading-layer values as plain JSON types: objects, arrays, strings; a number an int when it is
    one of at most 30 digits (the manifest's counts, a line's certified digits), else its text."""
    if isinstance(obj, dict):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_plain(v) for v in obj]
    if isinstance(obj, reading.JsonNumber):
        return int(obj) if re.fullmatch(r"-?[0-9]{1,30}", obj) else str(obj)
    if isinstance(obj, str):
        return str(obj)
    return obj


def _big_int(text: str):
    if len(text) > 30:
        raise EOError("too-large", f"an integer of {len(text)} digits")
    return int(text)


def read_line(raw: str, where: str):
    """One golden line (already covered by the manifest's sha256): the reading layer's contract —
    duplicate keys refused, nesting at most reading.MAX_NESTING, no NaN/Infinity, integers of at
    most 30 digits — on the C JSON scanner (reading.loads_line), as reading.loads costs 7× more on
    17 MB of golden data."""
    if reading.needs_exact_reader(raw):
        return _plain(reading.loads(raw, where))      # the exact nesting count (and its refusal)
    return reading.scan_line(raw, where, parse_int=_big_int)     # needs_exact_reader was just tested


def _check_entry(family: str, info) -> None:
    if not isinstance(info, dict):
        raise _altered(f"{MANIFEST}: the entry of {family} is not an object")
    for key in ("path", "sha256", "cases", "bytes", "tier"):
        if key not in info:
            raise _altered(f"{MANIFEST}: the entry of {family} has no {key!r}")
    if info["path"] != f"{family}.jsonl":
        raise _altered(f"{MANIFEST}: the path of {family} must be {family}.jsonl, not {info['path']!r}")
    if not isinstance(info["sha256"], str) or not _SHA.fullmatch(info["sha256"]):
        raise _altered(f"{MANIFEST}: the sha256 of {family} is not 64 lowercase hex digits")
    counts = info["cases"]
    if not isinstance(counts, dict) or set(counts) != set(TIERS) or not all(
            type(counts[t]) is int and counts[t] >= 0 for t in TIERS):
        raise _altered(f"{MANIFEST}: the cases of {family} must be {{smoke, ci, full}} counts")
    if not counts["smoke"] <= counts["ci"] <= counts["full"]:
        raise _altered(f"{MANIFEST}: the tier counts of {family} do not nest (smoke ≤ ci ≤ full)")
    if type(info["bytes"]) is not int or info["tier"] not in TIERS:
        raise _altered(f"{MANIFEST}: the bytes or tier of {family} is malformed")
    extra = set(info) - {"path", "sha256", "cases", "bytes", "tier", "distribution"}
    if extra:
        raise _altered(f"{MANIFEST}: the entry of {family} has unknown keys {sorted(extra)}")


def read_manifest(folder: Path | None = None) -> dict:
    """The folder's manifest, every shape checked; ``manifest["_folder"]`` is the folder."""
    folder = Path(folder) if folder is not None else golden_dir()
    path = folder / MANIFEST
    data = _read_bytes(path, "no golden data there")
    try:
        manifest = _plain(reading.loads(reading.decode(data, path), path))
    except EOError as exc:
        raise _altered(f"{path} is not readable JSON: {exc.message}") from None
    if not isinstance(manifest, dict):
        raise _altered(f"{path} is not a JSON object")
    for key in ("files", "families", "digest"):
        if key not in manifest:
            raise _altered(f"{path} has no {key!r} (altered, or written by an older generator: regenerate)")
    files, families = manifest["files"], manifest["families"]
    if not isinstance(files, dict):
        raise _altered(f"{path}: 'files' is not an object")
    if families != list(REQUIRED):
        raise _altered(f"{path}: 'families' must list every required family {list(REQUIRED)}, "
                       f"it lists {families if isinstance(families, list) else type(families).__name__}")
    unknown = sorted(set(files) - set(REQUIRED))
    if unknown:
        raise _altered(f"{path}: unknown families {unknown}")
    for family, info in files.items():
        _check_entry(family, info)
    if manifest["digest"] != set_digest(files):
        raise _altered(f"{path}: the digest of the set differs from its files (an entry was added, edited or removed)")
    return {**manifest, "_folder": folder}


def require_complete(manifest: dict) -> None:
    """``golden-missing`` unless every required family is present."""
    missing = [f for f in REQUIRED if f not in manifest["files"]]
    if missing:
        raise EOError("golden-missing", f"{manifest['_folder'] / MANIFEST}: the set lacks the families {missing}")


def family_entry(manifest: dict, family: str) -> dict:
    if family not in REQUIRED:
        raise EOError("usage", f"unknown family {family!r}; families: {', '.join(REQUIRED)}")
    if family not in manifest["files"]:
        raise EOError("golden-missing", f"{family} is not in {manifest['_folder'] / MANIFEST}: not generated there")
    return manifest["files"][family]


def family_bytes(manifest: dict, family: str) -> bytes:
    """The family file's bytes, after its sha256 is compared with the manifest."""
    info = family_entry(manifest, family)
    path = manifest["_folder"] / info["path"]
    data = _read_bytes(path, f"it is listed in {MANIFEST}")
    if hashlib.sha256(data).hexdigest() != info["sha256"]:
        raise _altered(f"{path.name}: sha256 differs from {MANIFEST} (the file was altered)")
    return data


def parse_lines(family: str, data: bytes) -> list[tuple[int, dict]]:
    """(line number, case object) for every line; ``golden-altered`` for a line that is no JSON object."""
    out = []
    try:
        text = reading.decode(data, f"{family}.jsonl")
    except EOError as exc:
        raise _altered(exc.message) from None
    for n, raw in enumerate(text.split("\n"), 1):
        if raw == "" and n == text.count("\n") + 1:
            break
        try:
            case = read_line(raw, f"{family}.jsonl line {n}")
        except EOError as exc:
            raise _altered(f"{family}.jsonl:{n}: not JSON: {exc.message}") from None
        if not isinstance(case, dict):
            raise _altered(f"{family}.jsonl:{n}: not a JSON object")
        if case.get("tier") not in TIERS:
            raise _altered(f"{family}.jsonl:{n}: tier {case.get('tier')!r} is not one of {', '.join(TIERS)}")
        out.append((n, case))
    return out


def family_lines(manifest: dict, family: str) -> list[tuple[int, dict]]:
    """The checked lines of one family (sha256 against the manifest, each line a JSON object)."""
    return parse_lines(family, family_bytes(manifest, family))
