"""``python -m benchmarks.conformance [--tier full]``: judge every candidate; write benchmarks/conformance.json.

Candidates: the numpy float64 implementation (every family) and, where installed, the peers —
scipy Rotation and transforms3d (rotation), OpenCV solvePnP iterative and SQPnP (resection).
REPORT.md renders the file this writes.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import sys
import time
from pathlib import Path

from eo_reference import conform
from eo_reference.output import write_atomic
from eo_reference.golden.families import UNITS

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
PY = sys.executable

CANDIDATES = [
    ("numpy_f64", f"{PY} -m eo_reference.candidates.numpy_f64", list(UNITS), None),
    ("scipy Rotation", f"{PY} -m eo_reference.candidates.peers.scipy_rotation", ["rotation"], "scipy"),
    ("transforms3d", f"{PY} -m eo_reference.candidates.peers.transforms3d_rotation", ["rotation"], "transforms3d"),
    ("OpenCV solvePnP (iterative)", f"{PY} -m eo_reference.candidates.peers.opencv_pnp iterative", ["resection"], "cv2"),
    ("OpenCV solvePnP (SQPnP)", f"{PY} -m eo_reference.candidates.peers.opencv_pnp sqpnp", ["resection"], "cv2"),
]


def classify_resection(failures: list[dict], golden: dict, cmd: str, cwd: Path = ROOT) -> dict:
    """Sort a resection candidate's failures by kind, from its own σ0 against the least-squares σ0."""
    ids = [f["id"] for f in failures if not any(p["field"] == "(error)" for p in f["problems"])]
    kinds = {"refused or wrong error": len(failures) - len(ids), "wrong pose (σ0 ≥ 10× the least-squares σ0)": 0,
             "noise-free, precision only": 0, "noisy, short of the least-squares optimum (larger σ0)": 0}
    if not ids:
        return kinds
    answers = conform.run_candidate(cmd, [golden[i] for i in ids], 600, cwd)
    for line in answers.splitlines():
        a = json.loads(line)
        case = golden[a["id"]]
        if "outputs" not in a:
            kinds["refused or wrong error"] += 1
            continue
        got = float.fromhex(a["outputs"]["sigma0"]) if a["outputs"]["sigma0"].startswith(("0x", "-0x")) else float(a["outputs"]["sigma0"])
        want = float(case["expected"]["sigma0"])
        if got >= 10 * want + 1e-6:
            kinds["wrong pose (σ0 ≥ 10× the least-squares σ0)"] += 1
        elif "noise-free" in case["tags"]:
            kinds["noise-free, precision only"] += 1
        else:
            kinds["noisy, short of the least-squares optimum (larger σ0)"] += 1
    return kinds


def _version(module: str | None) -> str:
    if module is None:
        import numpy
        return f"numpy {numpy.__version__}"
    mod = __import__(module)
    return f"{module} {getattr(mod, '__version__', '?')}"


def _golden_sha256() -> dict:
    """Each family's sha256 in MANIFEST.json: REPORT.md refuses results run on other golden data."""
    from eo_reference.golden.manifest import read_manifest
    return {k: v["sha256"] for k, v in read_manifest()["files"].items()}


def judge_candidate(label: str, cmd: str, family: str, tier: str, version: str, cwd: Path = ROOT,
                    score: bool = True) -> dict:
    """One candidate on one family: pass/fail, the ulp score (``score``) and where the failures fall."""
    t = time.perf_counter()
    try:
        s = conform.conform(family, tier, cmd, cwd=cwd, score=score)
    except conform.ConformError as exc:
        s = {"family": family, "cases": 0, "passed": 0, "failed": 1, "fields": {}, "failures": [], "run_error": str(exc)}
    s["seconds"] = round(time.perf_counter() - t, 2)
    kinds: dict[str, int] = {}
    for f in s["failures"]:
        for p in f["problems"]:
            key = "error codes" if p["field"] == "(error)" else p["field"]
            kinds[key] = kinds.get(key, 0) + 1
    s["failures_by_field"] = kinds
    golden = {c["id"]: c for c in conform.load_cases(family, tier)}
    by_tag: dict[str, int] = {}
    refused_by_points: dict[str, int] = {}
    by_convention: dict[str, int] = {}
    for f in s["failures"]:
        case = golden[f["id"]]
        if "convention" in case["inputs"]:
            name = case["inputs"]["convention"]
            by_convention[name] = by_convention.get(name, 0) + 1
        for tag in case["tags"]:
            by_tag[tag] = by_tag.get(tag, 0) + 1
        if any("got error" in p["message"] for p in f["problems"]) and "points" in case["inputs"]:
            n = str(len(case["inputs"]["points"]))
            refused_by_points[n] = refused_by_points.get(n, 0) + 1
    s["failures_by_tag"] = dict(sorted(by_tag.items(), key=lambda kv: -kv[1]))
    generic = {i for i, c in golden.items() if "generic" in c["tags"]}
    s["generic"] = {"cases": len(generic), "failed": len({f["id"] for f in s["failures"]} & generic)}
    if family in ("resection", "separate") and "run_error" not in s:
        s["resection_failures"] = classify_resection(s["failures"], golden, cmd, cwd)
    s["failures_by_convention"] = dict(sorted(by_convention.items(), key=lambda kv: -kv[1]))
    if refused_by_points:
        s["refused_by_points"] = refused_by_points
    s["examples"] = s.pop("failures")[:3]
    return {"candidate": label, "version": version, "tier": tier, **s}


def planted_runs(tier: str, families: list[str]) -> dict:
    """Run every planted candidate (eo_reference.candidates.planted): what the runner caught, per bug and family."""
    import tempfile

    from eo_reference.candidates import planted

    out: dict = {"bugs": [], "precision": []}
    with tempfile.TemporaryDirectory() as tmp:
        for label, (family, _, field) in planted.BUGS.items():
            pkg = planted.plant(label, Path(tmp) / f"bug{len(out['bugs'])}")
            s = conform.conform(family, tier, planted.command(), cwd=pkg)
            failed_fields = sorted({p["field"] for f in s["failures"] for p in f["problems"]})
            out["bugs"].append({"label": label, "family": family, "field": field, "cases": s["cases"], "failed": s["failed"],
                                "failing_fields": failed_fields, "caught": s["failed"] > 0 and field in failed_fields})
            print(f"planted {label:30s} {family:13s} failed {s['failed']}/{s['cases']}", flush=True)
        for label in planted.PRECISION:
            pkg = planted.plant(label, Path(tmp) / label)
            for family in families:
                r = judge_candidate(label, planted.command(), family, tier, "planted", pkg, score=False)
                g = r["generic"]
                out["precision"].append({"label": label, "family": family, "generic_cases": g["cases"],
                                         "generic_failed": g["failed"], "required_share": planted.GENERIC_FAIL_SHARE,
                                         "caught": g["cases"] > 0 and g["failed"] >= planted.GENERIC_FAIL_SHARE * g["cases"]})
                print(f"planted {label:30s} {family:13s} generic failed {g['failed']}/{g['cases']}", flush=True)
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.conformance")
    parser.add_argument("--tier", default="full")
    args = parser.parse_args(argv)
    results = []
    for label, cmd, families, module in CANDIDATES:
        if module and importlib.util.find_spec(module) is None:
            results.append({"candidate": label, "skipped": f"{module} not installed"})
            continue
        for family in families:
            r = judge_candidate(label, cmd, family, args.tier, _version(module))
            results.append(r)
            print(f"{label:30s} {family:13s} {r['passed']}/{r['cases']}", flush=True)
    out = {"tier": args.tier, "golden_sha256": _golden_sha256(), "candidates": results,
           "planted": planted_runs(args.tier, list(UNITS))}
    write_atomic(HERE / "conformance.json", json.dumps(out, indent=1, ensure_ascii=False) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
