"""REPORT.md, the verification report, written from live computation.

``eo-reference report`` rewrites it; tests/test_report.py fails when the checked-in file
differs from what this module writes, so the report can never drift from the code.
"""

from __future__ import annotations

from pathlib import Path

from . import __version__, paper, plane
from .output import render
from mpmath import mp

from .angles import parse_dms
from .precision import ABSOLUTE_FLOOR_EXPONENT, DEFAULT_DIGITS, MIN_CERTIFIED_DIGITS, decimal_text, to_mpf, working_precision


def _table(head: list[str], rows: list[list[str]]) -> str:
    def cell(x: str) -> str:
        return str(x).replace("|", "\\|")

    lines = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    lines += ["| " + " | ".join(cell(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def paper_section(digits: int) -> str:
    result = paper.compute(digits)
    rows = result["printed"]
    ex = result["exact"]["chain"]
    rp = result["replay"]
    n_ok = sum(r["verdict"] == "reproduced" for r in rows)
    differs = [r for r in rows if r["verdict"] != "reproduced"]
    fits = rp["fits"]
    fit_rows = [[m, plane.METHODS[m]] + [decimal_text(fits[m][k].value, -7 if k != "D" else -5) for k in "ABCD"]
                for m in plane.METHODS]
    fit_rows.insert(0, ["printed", "paper Table 2"] + [paper.T2[k].replace(",", ".") for k in "ABCD"])
    e = render(ex)
    printed_alpha = parse_dms(rows_by(rows, "paper Table 7 α")["printed"])
    with working_precision(40):
        shift_deg = abs(ex["alpha"]["deg"].value - to_mpf(printed_alpha))
        shift = f'{decimal_text(shift_deg * 3600, -3)}" of arc'
        across = f"{decimal_text(shift_deg * mp.pi / 180 * ex['distance'].value * 10**6, -1)} µm"
    s_rows = [[k, e["camera_centre"][k], rows_by(rows, f"paper Table 7 {k}_S")["printed"]] for k in "XYZ"]
    out = [
        "## 1. The paper's image No. 357, reproduced",
        "",
        "The paper (Mikheeva, Yaltykhov, Volkov) works one image of a Leica Nova MS50 overview camera "
        "through Tables 1–7. We computed it twice:",
        "",
        "- **exact** — the whole chain from the paper's inputs only (Table 1's control points, Table 3's "
        "offsets, Table 5's calibration, Table 6's circle readings), every digit certified;",
        "- **replayed** — each printed figure recomputed the way the paper evidently did, from the *printed* "
        "(rounded) figures of the steps before it, with the paper's own formulas taken literally. "
        "Nothing is tuned to hit a number.",
        "",
        f"A figure is *reproduced* when the replayed value, rounded to the digits the paper printed, equals "
        f"the printed figure. **{n_ok} of {len(rows)} printed figures are reproduced.** "
        f"The {len(differs)} that are not are findings about the paper, explained below.",
        "",
        _table(["figure", "printed", "replayed", "exact", "verdict"],
               [[r["ref"], r["printed"], r["replayed"], r["exact"], r["verdict"]] for r in rows]),
        "",
        "Run `eo-reference example 357` to see this table, or `--json` for every value with all certified digits.",
        "",
        "### What the paper got wrong",
        "",
    ]
    out += [f"- **{r['ref']}** ({r['quantity']}): printed {r['printed']}, replayed {r['replayed']}. {r['explanation']}."
            for r in differs]
    out += [
        "",
        "### Which least squares made Table 2",
        "",
        "The paper says only that the plane (1) was solved \"by least squares\". Fitting Table 1's five points "
        "by each candidate method and rounding to the printed digits:",
        "",
        _table(["method", "minimises", "A", "B", "C", "D"], fit_rows),
        "",
        "Only the orthogonal (total) least-squares plane — the one minimising perpendicular distances — gives "
        "all four printed coefficients. It is also the fit the exact chain uses.",
        "",
        "### The frame of the camera-centre offsets (Table 3)",
        "",
        "The paper says the offsets of the projection centre S from the instrument centre are fixed in the "
        "instrument and \"change with the measured horizontal and vertical angles\", but not how. "
        f"We tried {len(paper._offset_hypotheses()) * 3} hypotheses (every assignment of ±ΔX, ±ΔY, ±ΔZ to the "
        "telescope's up, trunnion-axis and sight directions, turned with both circles, with the horizontal "
        "circle only, or not at all). Exactly one reproduces Table 7's X_S, Y_S, Z_S to all six printed "
        f"decimals: {'; '.join(rp['frames'])}. In formulas:",
        "",
        "S = I + T(γ, ν)·(ΔZ·e_sight + ΔY·e_axis + ΔX·e_up),  T(γ, ν) = R_Z(γ)·R_Y(−ν),",
        "",
        "so ΔZ lies along the line of sight, ΔY along the trunnion axis (towards γ + 90°), ΔX along the "
        "telescope's up direction. As a coordinate triple (ΔX, ΔY, ΔZ) is therefore given in a frame of the "
        "opposite handedness to the instrument's X_Y, Y_Y, Z_Y. The exact S:",
        "",
        _table(["", "exact (m)", "printed Table 7 (m)"], s_rows),
        "",
        "### What the differences mean for a user of the paper's method",
        "",
        f"The paper's angles are α = {rows_by(rows, 'paper Table 7 α')['printed']}, "
        f"ω = {rows_by(rows, 'paper Table 7 ω')['printed']}, κ = {rows_by(rows, 'paper Table 7 κ')['printed']}; "
        f"the exact chain gives α = {e['alpha']['dms'][:20]}…, ω and κ as printed. "
        f"The slip in γ_(Y−V) and the rounding of N move α by {shift} — "
        f"{across} across the {decimal_text(ex['distance'].value, 0)} m to the façade, far below the façade's own roughness "
        f"(the largest control-point residual is {decimal_text(ex['plane']['max_abs_residual'].value, -4)} m) "
        "and the instrument's 1\" angle accuracy. For a façade plan they do not matter. "
        "For anyone *testing an implementation* against the paper they do: an implementation that agrees with "
        "the printed α to 0.01\" has copied the paper's arithmetic slip, and the 5 mm roughness bound in the "
        "text should not be used as an acceptance threshold — the paper's own points exceed it.",
        "",
        "The paper also states that the four coefficients of (1) need four points. They are fixed only up to a "
        "common factor, so three points in general position determine the plane; the paper's five points give "
        "two redundant observations.",
        "",
    ]
    return "\n".join(out)


def rows_by(rows: list[dict], ref: str) -> dict:
    return next(r for r in rows if r["ref"] == ref)


def audit_section() -> str:
    from .audit import AUDIT, SMALL_ANGLE_RANGE_DEG, counts

    c = counts()
    rows = [[e["ref"], e["verdict"], e["correction"] or "—"] for e in AUDIT]
    wrong = [e for e in AUDIT if e["verdict"] not in ("holds",)]
    out = [
        "## 2. Every formula of the seeds, audited",
        "",
        "Each formula the two sources print was transcribed exactly as printed (derivations/seed_formulas.py, "
        "transcription damage noted, never repaired) and held against the derivation: rotation matrices built "
        "from elementary rotations by Rodrigues' formula, identities proved exactly (sines and cosines reduced "
        "modulo sin² + cos² = 1), rotation orders found by searching all 27 registry conventions and every "
        "assignment of the angles, small-angle forms by series with a proved truncation bound "
        f"(majorant series, stated for |α|, |ω|, |κ| ≤ {SMALL_ANGLE_RANGE_DEG}°), the paper's arithmetic in exact "
        "rationals. `eo-reference audit` prints this table; `--json` adds what was printed, what was derived and why.",
        "",
        "Verdicts: " + ", ".join(f"{v} {n}" for v, n in c.items()) + ".",
        "",
        _table(["formula", "verdict", "smallest correction"], rows),
        "",
        "### What a reader of the lecture should know",
        "",
    ]
    out += [f"- **{e['ref']}** — {e['verdict']}: {e['detail']}" for e in wrong if e["ref"].startswith("lecture")]
    out += ["", "### And of the paper", ""]
    out += [f"- **{e['ref']}** — {e['verdict']}: {e['detail']}" for e in wrong if e["ref"].startswith("paper")]
    out.append("")
    return "\n".join(out)


def certification_section(digits: int) -> str:
    return "\n".join([
        "## 3. How the digits are certified",
        "",
        f"Every number eo-reference publishes is computed from the exact decimal inputs at a working precision "
        f"p (default {DEFAULT_DIGITS} significant digits) and again at 2p. Only the digits on which both "
        "agree are published: the value at 2p is rounded, exactly and half-even, to the last decimal place "
        "whose unit is at least ten times the disagreement. A value must keep at least "
        f"{MIN_CERTIFIED_DIGITS} significant digits, or — near zero — a last place of at most "
        f"1e{ABSOLUTE_FLOOR_EXPONENT} in its own unit; otherwise the computation is refused "
        "(`uncertified`) rather than published. Binary floating point never touches a value: inputs go from "
        "decimal text to exact rationals to mpmath numbers, and a test fails if any float is converted on the "
        "way.",
        "",
        "The tests confirm values by independent routes: the direction angle of the Y axis from the plane "
        "normal alone, the nadir's lying on the plane with S − N parallel to the normal, the rhumb and quarter "
        "against a two-argument arctangent, and agreement of the digits shared by runs at 30, 50 and 100 digits.",
        "",
    ])


def build_report(digits: int = DEFAULT_DIGITS) -> str:
    parts = [
        "# eo-reference — verification report",
        "",
        f"Written by `eo-reference report` (eo-reference {__version__}) from live computation at "
        f"{digits} working digits; a test fails when this file is stale. Do not edit by hand.",
        "",
        paper_section(digits),
        audit_section(),
        certification_section(digits),
    ]
    return "\n".join(parts).rstrip() + "\n"


def write_report(path: Path, digits: int = DEFAULT_DIGITS) -> str:
    text = build_report(digits)
    Path(path).write_text(text, encoding="utf-8")
    return text
