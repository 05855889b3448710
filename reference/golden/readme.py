"""golden/README.md, written with the data so that it always describes the files beside it."""

from __future__ import annotations

from pathlib import Path

from . import TIERS
from .families import UNITS

UNIT_TEXT = {"deg": "degrees", "angle": "degrees, compared on the circle (mod 360°)", "m": "object length unit (m)",
             "image": "image length unit (mm)", "1": "dimensionless", "mixed": "image unit per unit of the parameter",
             "text": "text, compared exactly"}

INPUT_TEXT = {
    "dms": "`text` DMS text (seed style `241°20'44\",7`, `241°20'44.7\"`, `241 20 44.7`, `241d20m44.7s`), `places` "
           "decimals of the seconds to format, `normalise` reduce to [0°, 360°)",
    "direction": "`dX`, `dY` coordinate increments (m); paper (4) with the geodetic quarter rule",
    "plane": "`points` 3 or more points (m), `towards` the point that must get a positive signed distance; "
             "orthogonal least squares (the fit that reproduces paper Table 2)",
    "nadir": "`plane` A, B, C, D (any scale), `point` (m); paper (2) and (3) with the normal normalised",
    "tacheometer": "a tacheometer case file (README of the repository); angles in `angle_unit` (deg) or DMS",
    "rotation": "`convention` (registry name), `mode` angles-to-matrix (`angles`, degrees) or matrix-to-angles "
                "(`matrix`, by rows). matrix-to-angles expects the principal solution: middle angle in [−90°, 90°] "
                "(Tait–Bryan sequences) or [0°, 180°] (proper Euler sequences), outer angles in (−180°, 180°]; at "
                "gimbal lock the third angle is 0 and `gimbal` names the determined combination (e.g. `ai − ak`)",
    "collinearity": "`convention` (camera convention), `position` (m), `angles` (deg), `camera` f, x0, y0 (mm); "
                    "`mode` object-to-image (`object`) or image-to-object (`image`, `plane` the fixed coordinate)",
    "jacobian": "as collinearity object-to-image; fields `d<x|y>_d<parameter>`",
    "resection": "a resection case file; Gauss–Newton from no guess",
    "separate": "a resection case file; the lecture's separate determination (Q9)",
}
from .convert_family import INPUT_TEXT as _CONVERT_TEXT  # noqa: E402  (the convert family)
INPUT_TEXT["convert"] = _CONVERT_TEXT


def write_readme(folder: Path, manifest: dict) -> None:
    lines = [
        "# Golden data of eo-reference", "",
        "One case a line in `<family>.jsonl`; `schema/<family>.json` is the strict JSON Schema of a line; "
        "`MANIFEST.json` holds each file's sha256, case counts per tier and the versions that wrote it. "
        "Regenerate with `eo-reference golden generate [--family F] [--tier T] [--jobs N]`; re-check with "
        "`eo-reference golden verify`; judge an implementation with `eo-reference conform --family F --cmd \"…\"`.",
        "",
        "## A line",
        "",
        "- `id` — `<family>-<16 hex>`, the start of the sha256 of the canonical inputs: stable, never renumbered.",
        "- `tier` — the smallest tier holding the case: " + " ⊂ ".join(TIERS) + ".",
        "- `inputs` — every number a decimal string (read it as decimal, or take `inputs_binary64`: the same "
        "tree with each number as the correctly rounded binary64 in `float.hex` spelling).",
        "- `expected` — every number a decimal string holding only certified digits (computed at 60 and 120 "
        "digits, published where both agree), or null when an error is expected; `expected_binary64` the "
        "correctly rounded binary64 of each.",
        "- `expected_error` — null, or the stable error code an implementation must answer with.",
        "- `certified_digits` — significant digits certified per field (at least 30, or a last place at most "
        "1e-30 for values near zero).",
        "- `tolerance` — per numeric field `{abs, unit, norm}` for float64 implementations: 128 × the largest "
        "change of the field over three ±1-ulp perturbations of all numeric inputs (the case's own conditioning, "
        "measured by the oracle) + 16 ulp of the largest input of the field's kind (the rounding floor of results "
        "found by cancellation) + 8 ulp of the value; `norm` circular for angles.",
        "- `tags` — categories: random, boundary (axis, quarter-edge, azimuth-wrap, dms-carry, gimbal-lock, "
        "kappa-near-180, omega-near-90, …), near-degenerate, seed-example, expected-error.",
        "- `provenance` — generator (hypothesis or named), strategy, reference version.",
        "",
        "## Families", "",
    ]
    for family, units in UNITS.items():
        info = manifest["files"].get(family)
        counts = ", ".join(f"{t} {info['cases'][t]}" for t in TIERS) if info else "not generated"
        lines += [f"### {family}", "", f"Inputs: {INPUT_TEXT[family]}.", "", f"Cases: {counts}.", "",
                  "| field | unit |", "|---|---|"] + [f"| {k} | {UNIT_TEXT[u]} |" for k, u in units.items()] + [""]
    g = manifest.get("generator", {})
    lines += ["## Made by", "", ", ".join(f"{k} {v}" for k, v in g.items()) + ".", ""]
    (folder / "README.md").write_text("\n".join(lines), encoding="utf-8")
