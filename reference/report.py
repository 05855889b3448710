"""REPORT.md, the verification report, written from live computation.

``eo-reference report`` rewrites it; tests/test_report.py fails when the checked-in file
differs from what this module writes, so the report can never drift from the code.
"""

from __future__ import annotations

import re
from fractions import Fraction
from pathlib import Path

from mpmath import mp

from . import __version__, examples, paper, plane, rotation
from .output import brief, render, short_dms, write_atomic

from .angles import parse_dms
from .figures import report_section as figures_report_section
from .errors import EOError
from .resources import checkout_root
from .precision import ABSOLUTE_FLOOR_EXPONENT, DEFAULT_DIGITS, GUARD_DIGITS, MIN_CERTIFIED_DIGITS, decimal_text, to_mpf, working_precision


def _words(n: int) -> str:
    from .golden.summary import _words as words
    return words(n)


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
    rg = result["rigid"]
    model_rows = []
    with working_precision(40):
        nu_text = decimal_text(ex["nu"]["deg"].value, -1)
        d_alpha = to_mpf(parse_dms(paper.T5["d_alpha"])) * 3600          # Table 5's Δα, arc seconds
        nu_rad = ex["nu"]["deg"].value * mp.pi / 180
        kappa_approx = decimal_text(-d_alpha * mp.sin(nu_rad), -1) + '"'
        alpha_approx = decimal_text(d_alpha * (1 / mp.cos(nu_rad) - 1), -1) + '"'
        for k in ("alpha", "omega", "kappa"):
            diff = (rg[k]["deg"].value - ex[k]["deg"].value) * 3600
            model_rows.append([k, short_dms(ex[k]["deg"].text, 3), short_dms(rg[k]["deg"].text, 3), f'{decimal_text(diff, -3)}"'])
    out = [
        "## 1. The paper's image No. 357, reproduced",
        "",
        "The paper (Mikheeva, Yaltykhov, Volkov) works one image of a Leica Nova MS50 overview camera "
        "through Tables 1–7; SOURCES.md describes it and the lecture on single-image photogrammetry, the two "
        "sources of this project, with every number and formula label. We computed it twice:",
        "",
        "- **exact** — the whole chain from the paper's inputs only (Table 1's control points, Table 3's "
        "offsets, Table 5's calibration, Table 6's circle readings), every digit certified;",
        "- **replayed** — each printed figure recomputed the way the paper evidently did, from the *printed* "
        "(rounded) figures of the steps before it, with the paper's own formulas taken literally. "
        "Nothing is tuned to hit a number.",
        "",
        f"A figure is *reproduced* when the replayed value, rounded to the digits the paper printed, equals "
        f"the printed figure. **{n_ok} of {len(rows)} printed figures are reproduced.** "
        f"The {len(differs)} that are not are findings about the paper, explained below. Reproduced means the "
        "paper's arithmetic is consistent with its own earlier rounded figures, not that the figure is exact: "
        "compare the exact column for that (α, for one, is reproduced and still inherits the slip in γ_(Y−V); "
        "ν, ω and κ follow from the inputs by one subtraction). The exact column shows a few digits more than "
        "were printed; `--json` gives every certified digit.",
        "",
        "Notation (the paper's): I — the instrument station, origin of the local (the paper's \"conditional\") "
        "system X_Y, Y_Y, Z_Y, Z up; S — the camera's projection centre; N — the foot of the perpendicular from S "
        "on the façade plane (1) (the paper's \"nadir\"); γ — a horizontal circle reading; ν — the vertical angle, "
        "90° − the zenith distance; r_(S−N) — the reduced (quadrant) bearing of the line S → N (Russian румб, "
        "kept here as \"rhumb\") with its quarter I–IV; ΔX^(S−N), ΔY^(S−N) — the increments along that line, "
        "X_N − X_S and Y_N − Y_S; γ_Y — the grid bearing (дирекционный угол) of the object Y axis; γ_(Y−V) — "
        "the horizontal angle from that axis to the line of sight V; α, ω, κ — the image's angles: the azimuth "
        "of the optical axis from Y, its elevation, and the swing of the image. Numbers in brackets, such as "
        "(1) or (5), are the paper's equations.",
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
        "The paper says only that the plane (1) was solved \"by least squares\". "
        f"Fitting Table 1's {_words(len(paper.TABLE_1))} points "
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
        "circle only, or not at all). Exactly one reproduces Table 7's X_S, Y_S, Z_S to all "
        f"{_words(min(paper._places(paper.T7[k]) for k in ('X_S', 'Y_S', 'Z_S')))} printed "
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
        "### Two models of the camera on the telescope",
        "",
        "The paper adds the calibration angles to the circle readings (α = γ_(Y−V) + Δα, ω = ν − Δω, κ = Δκ). "
        "If the camera is instead a rigid body on the telescope — its axes T(γ, ν)·R_Z(Δα)·R_Y(Δω)·R_X(Δκ), "
        "with α, ω, κ read off the composed frame (`\"model\": \"rigid\"`) — the two agree for a horizontal "
        f"line of sight and differ for an inclined one. For image 357 (ν ≈ {nu_text}°):",
        "",
        _table(["angle", "additive (the paper's)", "rigid", "rigid − additive"], model_rows),
        "",
        f"With Table 5's Δα = {paper.T5['d_alpha']}: the difference in κ is the roll an azimuth offset acquires "
        f"when the telescope is tilted, to first order −Δα·sin ν = {kappa_approx} (the exact difference above "
        f"includes the higher-order terms); in α it is about Δα·(1/cos ν − 1) = {alpha_approx}. Which model the "
        "instrument follows is a question for its calibration, which the paper does not describe; a user should "
        "know the two differ by this much.",
        "",
        "The paper also states that the four coefficients of (1) need four points. They are fixed only up to a "
        "common factor, so three points in general position determine the plane; the paper's "
        f"{_words(len(paper.TABLE_1))} points give {_words(len(paper.TABLE_1) - 3)} redundant observations.",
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
        "## 2. Every formula of the two sources, audited",
        "",
        "Each formula the two sources print was transcribed exactly as printed (derivations/seed_formulas.py, "
        "transcription damage noted, never repaired) and held against the derivation: rotation matrices built "
        "from elementary rotations by Rodrigues' formula, identities proved exactly (sines and cosines reduced "
        f"modulo sin² + cos² = 1), rotation orders found by searching all {len(rotation.REGISTRY)} registry conventions and every "
        "assignment of the angles, small-angle forms by series with a proved truncation bound "
        f"(majorant series, stated for |α|, |ω|, |κ| ≤ {SMALL_ANGLE_RANGE_DEG}°), the paper's arithmetic in exact "
        "rationals. `eo-reference audit` prints this table; `--json` adds what was printed, what was derived and why.",
        "",
        "A formula is named source.place.name: `lecture.Q5.inverse` is the inverse form in Question 5 of the "
        "lecture (the lecture numbers its formulas afresh in each question), `paper.(4)` the paper's equation (4) "
        "(SOURCES.md lists them all). R_X(θ), R_Y(θ), R_Z(θ) are the active right-handed elementary rotations, "
        "e.g. R_Z(θ) = [cos θ, −sin θ, 0; sin θ, cos θ, 0; 0, 0, 1]; the passive matrices of many photogrammetry "
        "texts are their transposes. Registry names such as sxyz/rxyz are Euler sequences about static "
        "(extrinsic) or rotating (intrinsic) axes; `eo-reference conventions list` describes every one. "
        "ℵ is the transcription's rendering of the lecture's κ.",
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


def resection_section(digits: int) -> str:

    from . import casefile
    from .resection import resect_certified

    data = examples.aerial_case()
    case = casefile.resection_case(data)
    gn = resect_certified(case, "gauss-newton", digits)
    sep = resect_certified(case, "separate", digits)
    three = casefile.resection_case({**data, "points": data["points"][:3]})
    amb = resect_certified(three, "gauss-newton", 40)
    rows = [[f"{k}_S (m)", brief(gn["position"][k], 16), brief(sep["position"][k], 16)] for k in "XYZ"]
    rows += [[k, short_dms(gn["angles"][k]["deg"], 7), short_dms(sep["angles"][k]["deg"], 7)] for k in gn["angles"]]
    d = sep["difference_from_gauss_newton"]
    return "\n".join([
        "## 4. Space resection",
        "",
        "`eo-reference resect` solves the single-image resection by the linearised least squares of lecture "
        "Q7–Q8 on the collinearity equations (Jacobians generated by SymPy; iterated by Gauss–Newton as in the "
        "lecture and, once the quadratic model is trusted, by Newton's step with the derived second-order residual "
        "term: the same optimum in fewer iterations, section 7) and by the lecture's "
        "separate determination Q9 (centre from the equal-angle equations (9.1) over all pairs, rotation as the "
        "orthogonal best fit (9.3), angles by the derived formulas). No initial guess is needed: the start is "
        "Grunert's P3P (quartic derived by resultant) on the best-spread triples.",
        "",
        f"The example `examples/resection-aerial.json` ({len(examples.POINTS)} points, image coordinates rounded to "
        f"{examples.IMAGE_DIGITS} significant digits, made by reference/examples.py from "
        + ", ".join(f"{k}_S = {v}" for k, v in zip("XYZ", examples.CENTRE)) + " m, "
        + ", ".join(f"{n} = {degrees_text(a)}°" for n, a in zip(("α", "ω", "κ"), examples.ANGLES_DEG))
        + f"; convention {examples.CONVENTION}, f = {examples.FOCAL_TEXT} mm, x0 = y0 = 0):",
        "",
        _table(["unknown", "Gauss–Newton", "separate (Q9)"], rows),
        "",
        f"The a-posteriori standard deviation of unit weight, σ0 = √(vᵀPv / r) (unit weights, so in image "
        f"millimetres), is {brief(gn['sigma0'], 3)} mm with redundancy r = {gn['redundancy']}: what the rounding of "
        f"the image coordinates leaves. The two methods differ by {brief(d['position'], 3)} m in the position of S and "
        f"{brief(d['angles'], 3)} rad in the largest angle difference (2·|sin(Δ/2)| of α, ω, κ): they are different "
        "estimators on the same rounded data, so they need not agree exactly. " + recovery_text(),
        "",
        f"With only three of the points the problem is ambiguous: {len(amb['solutions'])} poses fit them exactly "
        "and all are returned, flagged `ambiguous`. Near the danger cylinder the normal matrix becomes singular; "
        "the solver then warns `ill-conditioned` with the condition number and publishes only the certified digits.",
        "",
    ])


def recovery_text() -> str:
    """What ``python -m benchmarks.recovery`` measured (benchmarks/recovery.json, ``make recovery``)."""
    import json

    path = _checkout() / "benchmarks" / "recovery.json"
    if not path.is_file():
        raise EOError("report-needs-checkout", f"{path} is missing; run `make recovery` first")
    r = json.loads(path.read_text(encoding="utf-8"))
    a, t = r["aerial"], r["terrestrial"]
    return (f"On error-free data (`make recovery`, benchmarks/recovery.json: {r['poses']} known poses with "
            f"{r['points']} points each — {a['poses']} aerial in {' and '.join(a['conventions'])} with headings from "
            f"{a['headings_deg'][0]}° to {a['headings_deg'][1]}°, {t['poses']} terrestrial views tilted up to "
            f"{t['max_abs_tilt_deg']}°), solved at {r['digits']} digits from no initial guess, Gauss–Newton recovers "
            f"every pose to {r['worst_gauss_newton_digits']} of the {r['digits']} working digits (the worst pose), the "
            f"separate determination to {r['worst_separate_digits']}, and the two methods agree to "
            f"{r['worst_methods_agree_digits']} digits "
            "(position relative to its size, rotation matrix entries absolutely).")


def degrees_text(a) -> str:
    """An exact rational number of degrees as short decimal text (2, −1.5, 100)."""
    from .precision import fraction_text
    text = fraction_text(a, -6)
    return text.rstrip("0").rstrip(".").replace("-", "−")


def golden_section() -> str:
    """Generated from MANIFEST.json (families, generic share, error cases, certificates by method)."""
    from .golden.summary import golden_section as from_manifest

    return from_manifest()


def _checkout() -> Path:
    """REPORT.md is a maintainer's file: it is written in the checkout, from its benchmark results."""
    root = checkout_root()
    if root is None:
        raise EOError("report-needs-checkout", "`eo-reference report` rewrites REPORT.md of a source checkout; "
                      "this eo_reference is installed without one")
    return root


def conformance_section() -> str:
    """Rendered from benchmarks/conformance.json (``make conformance``): pass/fail, ulp scores, planted candidates."""
    from .conformance_report import section

    return section(_checkout())


def performance_section() -> str:
    """REPORT.md's performance section, rendered from benchmarks/results.json (written by `make bench`)."""
    import json

    path = _checkout() / "benchmarks" / "results.json"
    if not path.is_file():
        raise EOError("report-needs-checkout", f"{path} is missing; run `make bench` first")
    return "\n".join(["## 7. Performance", "", performance_markdown(json.loads(path.read_text(encoding="utf-8"))), ""])


def _spread(v: dict, scale=1, unit: str = "s") -> str:
    f = lambda x: f"{x * scale:.4g}"  # noqa: E731
    return f"{f(v['median_s'])} {unit} ({f(v['min_s'])}–{f(v['max_s'])})"


def performance_markdown(r: dict) -> str:
    """The benchmark results as Markdown (also benchmarks/RESULTS.md): medians over paired rounds, with
    the spread (min–max over the rounds), the machine and its load."""
    m = r.get("machine", {})
    lines = [f"Machine: {m.get('cpu')}, {m.get('cores')} cores, Python {m.get('python')}, {m.get('platform')}; "
             f"shared with other work: load averages (1, 5, 15 min) "
             + "; ".join(f"{k}: {v}" for k, v in r.get("load_average_1_5_15_min", {}).items()) + "."
             + ("" if not m.get("versions") else " Versions: "
                + ", ".join(f"{k} {v}" for k, v in m["versions"].items() if v) + "."),
             "",
             f"Every figure is the median over {r.get('rounds')} paired rounds (each round runs every job of its table "
             "once, in an order rotated from round to round), with the spread (fastest–slowest round) in "
             "brackets; ratios are medians of the per-round ratios. Written by `make bench` (benchmarks/), "
             "rendered from benchmarks/results.json.", ""]
    if "oracle" in r:
        backends = list(r["oracle"])
        jobs = list(r["oracle"][backends[0]])
        lines += ["Oracle jobs (mpmath; " + ", ".join(f"{k}: backend {v}" for k, v in r.get("backends", {}).items()) + "):", "",
                  _table(["job"] + backends, [[j] + [_spread(r["oracle"][b][j], 1000, "ms") for b in backends] for j in jobs]), ""]
    if "iterations" in r:
        it = r["iterations"]
        heads = list(dict.fromkeys(h for v in it.values() for h in v))
        lines += ["Iterations of the certification's two runs (Newton's step with the derived second-order term "
                  "wherever the quadratic model is trusted; the 120-digit run starts from the 60-digit pose, 'cold' "
                  "from the closed-form start):", "",
                  _table(["case"] + heads, [[k] + [str(v.get(h, "–")) for h in heads] for k, v in it.items()]), ""]
    if "precision_curve" in r:
        rows = [[str(c["digits"])] + [_spread(c[k]) for k in c if k != "digits"] for c in r["precision_curve"]]
        heads = [k for k in r["precision_curve"][0] if k != "digits"]
        lines += ["Cost of precision (certified at the digits asked: runs at digits + 10 and twice that):", "",
                  _table(["digits"] + [f"{h} (s)" for h in heads], rows), ""]
    if "float64_resection" in r:
        fr = r["float64_resection"]
        kinds = list(next(iter(fr["solvers"].values()))["answers"])
        rows = []
        for k, v in fr["solvers"].items():
            ratio = v.get("speed ratio vs OpenCV SQPnP, same rounds (≥ 1: batch faster)")
            pp = v.get("per_problem_us_min_max")
            rows.append([k, _spread(v), f"{v['per_problem_us']} µs" + (f" ({pp[0]}–{pp[1]})" if pp else ""),
                         f"{ratio['median']} ({ratio['min']}–{ratio['max']})" if ratio else "—"]
                        + [str(v["answers"][q]) for q in kinds])
        lines += [f"Float64 resection, {fr['problems']}. Reference: {fr['reference']}.", "",
                  _table(["solver", "time for all", "per problem", "SQPnP time / this"] + kinds, rows), ""]
    if "golden_verify" in r:
        lines += ["Golden verify:", "", _table(["job", "time"], [[k, _spread(v)] for k, v in r["golden_verify"].items()]), ""]
    if "conform" in r:
        c = r["conform"]
        o = c["overhead per 10,000 cases (end to end − candidate alone), s"]
        lines += [f"Conformance runner, {c['cases']} cases:", "",
                  _table(["job", "time"], [[k, _spread(v)] for k, v in c.items() if isinstance(v, dict) and "median_s" in v]),
                  "", f"Overhead per 10,000 cases (end to end − candidate alone, per round): {o['median']} s "
                      f"({o['min']}–{o['max']}).", ""]
    if "targets" in r:
        rows = target_rows(r)
        lines += ["Targets set for this release, each against the figure above that decides it:", "",
                  _table(["target", "measured", "met"], rows), ""]
        why = [text for row in rows if row[2].endswith("no") for start, text in UNMET_TARGETS.items()
               if row[0].startswith(start)]
        if why:
            lines += ["Why a target stands unmet (docs/performance.md gives the measurements): " + " ".join(why), ""]
    return "\n".join(lines).rstrip()


#: why a target of the table may stand unmet, by the start of its text (docs/performance.md, "Where the full verify
#: stands" and "Where the 6-point certification stands", has the measurements)
UNMET_TARGETS = {
    "golden verify": (
        "each line of the golden verify costs four oracle evaluations — the 60-digit recomputation and the tolerance "
        "rule's three perturbed evaluations at 30 digits, about 1 ms each —, and without the tolerance step the verify "
        "already takes about the 14 s of its target; the rule is kept, because it is what catches an edited tolerance."),
    "resection 6 points": (
        "the 6-point certification's remaining time is arithmetic on mpmath's raw values (seven Newton steps, the start "
        "search, statistics at two precisions); the faster routes that remain would move published golden bits or add "
        "a second number layer."),
}


def _limit(want: str) -> Fraction | None:
    """The number of a target's text ("≤ 20 ms" → 1/50 s, "≤ 6" → 6), or None for a target without one."""
    m = re.fullmatch(r"≤ ([0-9.]+) ?(ms|s)?", want)
    return None if m is None else Fraction(m.group(1)) / (1000 if m.group(2) == "ms" else 1)


#: how the benchmark's golden verify job without the tolerance step begins (benchmarks.golden_verify names it so)
VERIFY_WITHOUT_TOLERANCES = "the same without re-deriving the tolerances"


def target_rows(r: dict) -> list[list[str]]:
    """[target, the measured figure, yes/no/—] for each of ``r['targets']``, judged against the limit its own text
    states (— where this run did not measure it)."""
    def median(section: str, start: str):
        return next((v["median_s"] for k, v in (r.get(section) or {}).get("gmpy2", {}).items() if k.startswith(start)), None)
    solvers = (r.get("float64_resection") or {}).get("solvers", {})
    batch = next((v for k, v in solvers.items() if k.startswith("batch")), None)
    sqpnp = next((v for k, v in solvers.items() if "SQPnP" in k), None)
    verify = next(iter((r.get("golden_verify") or {}).values()), None)
    values_only = next((v for k, v in (r.get("golden_verify") or {}).items() if k.startswith(VERIFY_WITHOUT_TOLERANCES)), None)
    overhead = (r.get("conform") or {}).get("overhead per 10,000 cases (end to end − candidate alone), s")
    noisy = [(v["60-digit run (closed-form start)"], v["120-digit run, warm (from the 60-digit pose)"])
             for k, v in (r.get("iterations") or {}).items() if "noisy" in k]

    def seconds(value, limit):
        return None if value is None else (f"{value:.3g} s", value <= limit)

    def judged(target: str, limit):
        if target == "batch resection per problem":
            if not (batch and sqpnp):
                return None
            wrong = batch["answers"]["wrong pose (off by more than 1e-3 of the scene or 1e-3 rad)"]
            return (f"{batch['per_problem_us']} µs against {sqpnp['per_problem_us']} µs, {wrong} wrong poses",
                    batch["per_problem_us"] < sqpnp["per_problem_us"] and wrong == 0)
        if target == "resection 1,000 noisy points certified at 50 digits":
            return seconds(median("oracle", "resection, 1000 noisy points: certified"), limit)
        if target == "resection 6 points certified at 50 digits":
            a, b = (median("oracle", f"resection, 6 {kind} points: certified") for kind in ("error-free", "noisy"))
            if a is None or b is None:
                return None
            return (f"{a * 1000:.3g} ms error-free, {b * 1000:.3g} ms noisy",
                    "yes" if b <= limit else "error-free yes, noisy no" if a <= limit else "no")
        if target == "conform --cmd overhead per 10,000 cases":
            return None if overhead is None else (f"{overhead['median']} s", overhead["median"] <= limit)
        if target == "golden verify, tier full":
            if verify is None:
                return None
            if values_only is None:
                return f"{verify['median_s']} s", verify["median_s"] <= limit
            return (f"{verify['median_s']} s; {values_only['median_s']} s without re-deriving the tolerances",
                    "yes" if verify["median_s"] <= limit else
                    "without the tolerances yes, full no" if values_only["median_s"] <= limit else "no")
        if target == "iterations of each run on noisy data" and noisy:
            worst = max(noisy, key=max)
            return f"{worst[0]} (60 digits), {worst[1]} (120 digits, warm) at most", max(worst) <= limit
        return None
    rows = []
    for target, want in r["targets"].items():
        got = judged(target, _limit(want))
        verdict = "—" if got is None else got[1] if isinstance(got[1], str) else ("yes" if got[1] else "no")
        rows.append([f"{target} {want}", "—" if got is None else got[0], verdict])
    return rows


def certification_section(digits: int) -> str:
    return "\n".join([
        "## 3. How the digits are certified",
        "",
        f"Every number eo-reference publishes is computed from the exact decimal inputs at p + {GUARD_DIGITS} "
        f"significant digits, p being the digits asked for (default {DEFAULT_DIGITS}), and again at twice that, "
        f"2·(p + {GUARD_DIGITS}) ({DEFAULT_DIGITS + GUARD_DIGITS} and {2 * (DEFAULT_DIGITS + GUARD_DIGITS)} working "
        "digits by default). Only the digits on which both "
        "agree are published: the value of the second run is rounded, exactly and half-even, to the last decimal place "
        "whose unit is at least ten times the disagreement. A value must keep at least "
        f"{MIN_CERTIFIED_DIGITS} significant digits, or — near zero — a last place of at most "
        f"1e{ABSOLUTE_FLOOR_EXPONENT} in its own unit; otherwise the computation is refused "
        "(`uncertified`) rather than published. Binary floating point never touches a value: inputs go from "
        "decimal text to exact rationals to mpmath numbers, and a test fails if any float is converted on the "
        "way.",
        "",
        "Closed forms are enclosed a second way, by interval arithmetic (mpmath's `iv` context, on interval twins "
        f"of the generated code): the rotation matrices of all {len(rotation.REGISTRY)} conventions, the collinearity equations and the "
        "camera-centre offset. Evaluated on intervals containing the exact inputs they contain the exact results, "
        "and the tests require every published value to lie within one unit of its last place of the enclosure "
        "(reference/enclosure.py).",
        "",
        certificates_paragraph(),
        "",
        "The tests confirm values by independent routes: the direction angle of the Y axis from the plane "
        "normal alone, the nadir's lying on the plane with S − N parallel to the normal, the rhumb and quarter "
        "against a two-argument arctangent, and agreement of the digits shared by runs at 30, 50 and 100 digits.",
        "",
    ])


def certificates_paragraph() -> str:
    """The golden data's second engine, with the fields it proves counted from MANIFEST.json."""
    from .golden.summary import METHOD_TEXT, certificate_totals

    totals = certificate_totals()
    counted = "; ".join(f"{METHOD_TEXT.get(k, k)}: {v} fields" for k, v in totals.items()) or "no golden data generated"
    return ("The golden data (section 5) is certified once more by an independent engine, Arb ball arithmetic "
            "(python-flint, `eo-reference golden verify --engine arb`): closed forms re-evaluated in balls, the "
            "least-squares optima (plane, resection, separate, the nearest rotation, the tacheometer's façade plane) "
            "enclosed by a Krawczyk test on their normal equations; a digit string is accepted only where the ball "
            "or enclosure lies inside its last-place interval. Each field records the method that certified it; "
            f"over the full tier: {counted}.")


#: the outcome counts of a slow fuzz entry (docs/fuzz-results*.json) shown as columns; an entry without
#: "inputs" (an older run) counts its successes and refusals; "—": not judged by that fuzz
FUZZ_COLUMNS = (("inputs", "inputs"), ("refusal", "clean refusals"), ("success", "successes"), ("internal", "internal"),
                ("hang", "hangs"), ("silent acceptance", "silent acceptances"), ("reached solver", "reached the solver"))
_FUZZ_NOT_JUDGED = ("silent acceptance", "reached solver")


def fuzz_row(entry: str, v: dict) -> list[str]:
    """One entry point's row of the hostile-input table (see :data:`FUZZ_COLUMNS`)."""
    shown = {k for k, _ in FUZZ_COLUMNS} | {"seconds"}
    cells = [entry]
    for key, _ in FUZZ_COLUMNS:
        if key == "inputs":
            cells.append(str(v.get("inputs", v.get("success", 0) + v.get("refusal", 0))))
        elif key in _FUZZ_NOT_JUDGED and key not in v:
            cells.append("—")
        else:
            cells.append(str(v.get(key, 0)))
    codes = sorted(((n, k[5:]) for k, n in v.items() if k.startswith("code:")), reverse=True)
    other = [f"{k} {n}" for k, n in v.items() if k not in shown and not k.startswith("code:") and isinstance(n, int) and n]
    return cells + [", ".join(other) or "—", ", ".join(f"{c} {n}" for n, c in codes[:4]) or "—"]


def hardening_section() -> str:
    """The slow fuzz tiers' figures (tests/test_fuzz_*.py -m slow write docs/fuzz-results*.json)."""
    import json

    rows = []
    for name in ("fuzz-results.json", "fuzz-results-conform.json"):
        path = _checkout() / "docs" / name
        if not path.is_file():
            continue
        for entry, v in json.loads(path.read_text(encoding="utf-8")).items():
            rows.append(fuzz_row(entry, v))
    if not rows:
        raise EOError("report-needs-checkout", "docs/fuzz-results.json is missing: run the slow fuzz tier first")
    return "\n".join([
        "## 4a. Hostile and careless input",
        "",
        "Every entry point reads its input through one reading layer (UTF-8, JSON without duplicate keys and "
        "with a nesting limit, ASCII decimals with length and exponent limits; docs/limits.md). The slow fuzz "
        "tier (`pytest -m slow tests/test_fuzz_inputs.py tests/test_fuzz_solver.py tests/test_fuzz_conform.py`) "
        "feeds each entry point Hypothesis-drawn malformed inputs and counts the outcomes: a clean refusal (exit 2 "
        "with a known code), a success (exit 0, or for the runner a verdict equal to an independent judge's), "
        "`internal` (exit 3), hangs, and silent acceptances (exit 0 where the input deserved a refusal or a failure, "
        "or — for the solver rows, valid cases with a known pose — a pose other than the drawn one without a "
        "warning); \"reached the solver\": inputs for which the resection's iteration ran; \"—\": not judged by that "
        "fuzz. Figures of the last run (docs/fuzz-results*.json, docs/fuzz-results.md):",
        "",
        _table(["entry point", *(label for _, label in FUZZ_COLUMNS), "other outcomes", "most frequent codes"], rows),
        "",
        "For the runner and golden-verify rows a success is a verdict equal to the independent judge's, so it "
        "may be exit 1 (the candidate rightly failed). The solver rows draw valid cases with a known pose, many "
        "deliberately extreme (weights of 10^±300, starts far away or behind the points, near-degenerate "
        "configurations: \"hard\"); \"drawn pose\": exit 0 with the drawn pose; \"start replaced\": the given "
        "start was discarded for the closed-form one; \"warned …\": published with an `ill-conditioned` warning; "
        "\"uncertified: X\": refused because the two precisions agreed on too few digits of X, with the advice "
        "to raise `--digits` — an honest refusal, not an error.",
        "",
        "Beyond what the fuzz draws: a symbolic matrix given to `audit --matrix-expr` is read by its own grammar "
        "(numbers, the angle names, sines and cosines of sums of their multiples, pi, arithmetic, small integer powers, "
        "and division, sqrt and tan of constants only) and never "
        "evaluated as Python; no command writes over a file it reads (a link or another name included) or over a "
        "file that is not a regular file (a device, a FIFO); tests/test_hostile_inputs.py and "
        "tests/test_output_paths.py hold the cases a user's review found.",
        "",
    ])


def build_report(digits: int = DEFAULT_DIGITS) -> str:
    parts = [
        "# eo-reference — verification report",
        "",
        f"Written by `eo-reference report` (eo-reference {__version__}) from live computation, certified to "
        f"{digits} significant digits (evaluated at {digits + GUARD_DIGITS} and {2 * (digits + GUARD_DIGITS)} working "
        "digits, section 3); a test fails when this file is stale. Do not edit by hand.",
        "",
        paper_section(digits),
        figures_report_section() + "\n",
        audit_section(),
        certification_section(digits),
        resection_section(digits),
        hardening_section(),
        golden_section(),
        conformance_section(),
        performance_section(),
    ]
    return "\n".join(parts).rstrip() + "\n"


def write_report(path: Path, digits: int = DEFAULT_DIGITS) -> str:
    text = build_report(digits)
    write_atomic(path, text, inputs=built_from())
    return text


def built_from() -> list[Path]:
    """What the report is built from, never written over by ``--output``: the checkout's benchmarks/ and docs/
    (results, fuzz figures, the committed figures) and the golden data."""
    from .golden import golden_dir

    folders = (_checkout() / "benchmarks", _checkout() / "docs", golden_dir())
    return [f for folder in folders if folder.is_dir() for f in folder.rglob("*") if f.is_file()]
