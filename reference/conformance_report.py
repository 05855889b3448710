"""REPORT.md's conformance section, rendered only from benchmarks/conformance.json (written by ``make conformance``).

Every figure is read from that run: which candidates passed how many cases, their accuracy in ulps
(``conform --score``: median, 99th percentile, maximum and the worst case ids per family and
field), and what the runner caught of the planted candidates (eo_reference.candidates.planted).
Results run on other golden data than the checked-in MANIFEST.json are refused, not rendered.
"""

from __future__ import annotations

import json
from pathlib import Path

from .errors import EOError


def _table(head: list[str], rows: list[list[str]]) -> str:
    from .report import _table as table
    return table(head, rows)


def _words(n: int) -> str:
    from .report import _words as words
    return words(n)


def load(root: Path) -> dict:
    """benchmarks/conformance.json, checked against the golden data it claims to have been run on."""
    from .golden.manifest import read_manifest

    path = root / "benchmarks" / "conformance.json"
    if not path.is_file():
        raise EOError("report-needs-checkout", f"{path} is missing; run `make conformance` first")
    data = json.loads(path.read_text(encoding="utf-8"))
    if not isinstance(data, dict) or "candidates" not in data:
        raise EOError("report-needs-checkout", f"{path} is in an old format; run `make conformance` again")
    current = {k: v["sha256"] for k, v in read_manifest()["files"].items()}
    stale = sorted(k for k in set(current) | set(data["golden_sha256"]) if current.get(k) != data["golden_sha256"].get(k))
    if stale:
        raise EOError("report-needs-checkout", f"{path} was run on other golden data ({', '.join(stale)} differ from "
                      "MANIFEST.json); run `make conformance` again")
    return data


def section(root: Path) -> str:
    data = load(root)
    results = data["candidates"]
    rows = []
    for r in results:
        if "skipped" in r:
            rows.append([r["candidate"], "—", "—", "—", r["skipped"]])
            continue
        by = ", ".join(f"{k} {v}" for k, v in r.get("failures_by_field", {}).items()) or "—"
        rows.append([f"{r['candidate']} ({r['version']})", r["family"], f"{r['passed']}/{r['cases']}", str(r["seconds"]), by])
    judged = [r for r in results if "skipped" not in r]
    out = [
        "## 6. Conformance of candidates",
        "",
        "Each candidate reads the golden inputs and is judged per field against the golden tolerance "
        f"(`eo-reference conform`; tier {data['tier']}; written by `make conformance` into "
        "benchmarks/conformance.json, on the golden data whose sha256 MANIFEST.json records, rendered here). "
        "A failure is counted per case; the last column counts failing fields. The tolerance is float64-level: "
        "128 × the field's change under ±1-ulp perturbations of the inputs + 16 ulp of the largest input of its "
        "kind + 8 ulp of the value (golden/README.md) — far tighter than any photogrammetric accuracy, so a peer "
        "that \"fails\" may stop short of the exact least-squares optimum by a fraction of a millimetre; the worst "
        "errors below say by how much. Units: m — object units; angle — degrees, compared on the circle; image — "
        "image units (mm); 1 — dimensionless.",
        "",
        _table(["candidate", "family", "passed", "seconds", "failing fields"], rows),
        "",
    ]
    failing = [r for r in judged if r.get("failed")]
    if failing:
        out += ["Where the failures fall (tags of the failing golden cases, measured worst errors):", ""]
        out += [_note(r) for r in failing] + [""]
    out += [_own_candidate(judged), "", *score_part(judged), *planted_part(data["planted"], data["tier"])]
    return "\n".join(out)


def _own_candidate(judged: list[dict]) -> str:
    own = [r for r in judged if r["candidate"] == "numpy_f64"]
    passed, cases = sum(r["passed"] for r in own), sum(r["cases"] for r in own)
    return (f"numpy_f64 is our own float64 implementation from the numpy twin of the generated code; it passes "
            f"{passed} of {cases} cases in {_words(len(own))} families"
            f"{'' if passed == cases else ' (the failures are listed above)'}. The peers' adapters (candidates/peers/) "
            "only convert frames, spelled out in their docstrings; they add no checks of their own, so a peer that "
            "accepts a non-rotation or a collinear point set is reported as such.")


def score_part(judged: list[dict]) -> list[str]:
    """The ulp table of every judged candidate (``conform --score``), per family and field."""
    rows = []
    for r in judged:
        for field, v in (r.get("score") or {}).get("fields", {}).items():
            zero = f"; {v['zero_cases']} zero-valued (max abs error {v['zero_max_abs_error']})" if v["zero_cases"] else ""
            rows.append([r["candidate"], r["family"], field, f"{v['scored']}{zero}", v["median_ulps"] or "—",
                         v["p99_ulps"] or "—", v["max_ulps"] or "—",
                         ", ".join(v["worst"]) if v["max_ulps"] not in (None, "0") else "—"])   # no worst where all are exact
    if not rows:
        return []
    return ["### Accuracy in ulps", "",
            "`eo-reference conform --score`: per family and field, the candidate's error in ulps of the correctly "
            "rounded binary64 value of the expected result (0: the correctly rounded float64; 1: a neighbour; angles "
            "on the circle). Median and 99th percentile by nearest rank over the cases scored; the worst case ids "
            "are the largest errors, largest first. A case whose expected value is exactly 0 has no ulp of its own: "
            "it is counted apart with its largest absolute error. Cases answered by an error are not scored. "
            "Ulps are relative to the expected value itself: where it is nearly 0 (matrix entries near a half turn or "
            "gimbal lock, σ0 and residuals of noise-free data) an absolute error of 1e-16 is millions of ulps and "
            "still inside the absolute tolerance, so a large count here is not a failure. 'scored' counts the cases "
            "with a non-zero expected value; '; n zero-valued (max abs error e)' adds those whose expected value is "
            "exactly 0 and their largest absolute error, in the field's unit.", "",
            _table(["candidate", "family", "field", "scored", "median", "p99", "max", "worst cases"], rows), ""]


def planted_part(planted: dict, tier: str) -> list[str]:
    """What the runner caught of the planted candidates, from the run (not from typed text)."""
    bugs = planted["bugs"]
    caught = [b for b in bugs if b["caught"]]
    lines = ["### Planted candidates", "",
             f"{_words(len(bugs)).capitalize()} planted bug{'s' if len(bugs) != 1 else ''}, each in a copy of numpy_f64 "
             "(eo_reference.candidates.planted), were run on the same tier: "
             f"{len(caught)} of {len(bugs)} are caught with the field named.", "",
             _table(["planted bug", "family", "failing cases", "field it must name", "caught"],
                    [[b["label"], b["family"], f"{b['failed']}/{b['cases']}", b["field"], "yes" if b["caught"] else "NO"]
                     for b in bugs]), ""]
    prec = planted["precision"]
    if prec:
        labels = list(dict.fromkeys(p["label"] for p in prec))
        families = list(dict.fromkeys(p["family"] for p in prec))
        cell = {(p["label"], p["family"]): p for p in prec}
        share = prec[0]["required_share"]
        ok = sum(p["caught"] for p in prec)
        lines += [f"Candidates that are only approximately float64 ({', '.join(labels)}) must fail at least "
                  f"{share:.0%} of every family's generic cases: {ok} of {len(prec)} (candidate, family) pairs do. "
                  "Failed generic cases of the tier:", "",
                  _table(["family"] + labels,
                         [[f] + [_share(cell[(lab, f)]) for lab in labels] for f in families]), ""]
    return lines


def _share(p: dict) -> str:
    n, k = p["generic_cases"], p["generic_failed"]
    return f"{k}/{n} ({100 * k / n:.1f} %)" if n else "no generic cases"


def _note(r: dict) -> str:
    tags = ", ".join(f"{k} {v}" for k, v in list(r.get("failures_by_tag", {}).items())[:6])
    worst = ", ".join(f"{k} {v['worst_error']} {v['unit']}" for k, v in r["fields"].items() if v["failed"])
    refused = r.get("refused_by_points")
    conv = ", ".join(f"{k} {v}" for k, v in list(r.get("failures_by_convention", {}).items())[:8])
    text = f"- **{r['candidate']}**, {r['family']}: {r['failed']} failing cases; by tag: {tags}; by convention: {conv}."
    if r.get("run_error"):
        text += f" The run failed: {r['run_error']}."
    if worst:
        text += f" Worst errors of failing fields: {worst}."
    if refused:
        text += " Refused (error where a value was expected) by number of points: " + ", ".join(
            f"{n} points {c}" for n, c in sorted(refused.items())) + "."
    kinds = r.get("resection_failures")
    if kinds:
        text += " Kinds: " + ", ".join(f"{k} {v}" for k, v in kinds.items() if v) + "."
    return text
