"""REPORT.md's golden-data section, stated only from MANIFEST.json (every figure read from the data's own record).

``golden_section(folder)`` returns the Markdown section; reference/report.py renders it.  Each
"certified" is named by its method (golden/README.md): ``two-precision`` (60 and 120 digits agree),
``ball`` (an Arb ball inside the last-place interval as well).
"""

from __future__ import annotations

import json
from pathlib import Path

from . import TIERS, golden_dir

METHOD_TEXT = {"two-precision": "two-precision (the 60- and 120-digit evaluations agree on every published digit)",
               "ball": "ball (also an Arb ball evaluation lies inside the last-place interval)",
               "krawczyk": "krawczyk (also an interval-Newton enclosure of the optimum lies inside it)"}


def _table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    return "\n".join(lines + ["| " + " | ".join(r) + " |" for r in rows])


def _words(n: int) -> str:
    return {1: "one", 2: "two", 3: "three", 4: "four", 5: "five", 6: "six", 7: "seven", 8: "eight", 9: "nine",
            10: "ten", 11: "eleven", 12: "twelve"}.get(n, str(n))


def certificate_totals(folder: Path | None = None) -> dict:
    """Fields per certificate method over all cases of the full tier, from MANIFEST.json ({} without golden data)."""
    try:
        manifest = json.loads(((folder or golden_dir()) / "MANIFEST.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    totals: dict = {}
    for info in manifest["files"].values():
        for k, v in info.get("distribution", {}).get("full", {}).get("certificates", {}).items():
            totals[k] = totals.get(k, 0) + v
    return dict(sorted(totals.items()))


def golden_section(folder: Path | None = None, heading: str = "## 5. Golden data") -> str:
    folder = folder or golden_dir()
    try:
        manifest = json.loads((folder / "MANIFEST.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return f"{heading}\n\nNo golden data has been generated (`eo-reference golden generate`).\n"
    files = manifest["files"]
    rows, boundary = [], {}
    for family, info in files.items():
        full = info.get("distribution", {}).get("full", {})
        errors = full.get("expected_errors", {})
        certs = full.get("certificates", {})
        for tag, n in full.get("tags", {}).items():
            if tag not in ("random", "generic", "inverse", "noisy") and not tag.startswith(("style-", "error:")):
                boundary[tag] = boundary.get(tag, 0) + n
        rows.append([family] + [str(info["cases"][t]) for t in TIERS]
                    + [full.get("generic_share", "—"), f"{sum(errors.values())} ({len(errors)} codes)",
                       ", ".join(f"{k} {v}" for k, v in sorted(certs.items())) or "—", f"{info['bytes'] / 2**20:.1f}"])
    total = sum(v["cases"]["full"] for v in files.values())
    size = sum(v["bytes"] for v in files.values()) / 2**20
    g = manifest.get("generator", {})
    return "\n".join([
        heading, "",
        f"`golden/` holds {total} cases in {_words(len(files))} families ({size:.1f} MB), for implementations in any "
        "language. Every case has a stable id (a hash of its inputs), inputs as decimal strings and as binary64 hex, "
        "expected values with only certified digits and their correctly rounded binary64, a tolerance per field from "
        "the case's own conditioning, the certificate of each field, tags and provenance; every choice that decides "
        "a published digit is listed per family in `golden/README.md`. Case k of a family is a pure function of "
        "(family, k); the generic cases are drawn from continuous ranges, boundaries are named cases under their own "
        "tags, and each expected error is a case of its own with its stated reason.",
        "",
        _table(["family"] + list(TIERS) + ["generic share", "expected errors", "field certificates", "MB"], rows),
        "",
        "Certificates, per field over all cases: " + "; ".join(f"{METHOD_TEXT.get(k, k)}: {v}"
                                                                 for k, v in certificate_totals(folder).items()) + ".",
        "",
        "Named categories over all cases: " + ", ".join(f"{k} {v}" for k, v in sorted(boundary.items(), key=lambda kv: -kv[1]))
        + ".",
        "",
        f"Made by {', '.join(f'{k} {v}' for k, v in g.items())}. `eo-reference golden verify` checks the manifest's "
        "sha256, the strict schemas, each id against its inputs, and recomputes every expected value; "
        "`eo-reference golden verify --engine arb` proves again, with Arb, every field recorded as ball- or "
        "krawczyk-certified (and that every field an Arb ball evaluates lies inside its last-place interval).",
        "",
    ])
