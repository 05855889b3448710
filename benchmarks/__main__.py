"""``python -m benchmarks [--quick]``: time the oracle's main jobs; write benchmarks/results.json and RESULTS.md.

Each figure is the median of several runs (``--repeat``), in milliseconds, on the machine named
in the output.  mpmath's backend (gmpy2 or pure Python) is switched by running the same
measurement in a child process with ``MPMATH_NOGMPY=1``.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from fractions import Fraction
from pathlib import Path

HERE = Path(__file__).resolve().parent


def machine() -> dict:
    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import mpmath.libmp
    try:
        import gmpy2
        gmpy = gmpy2.version()
    except ImportError:
        gmpy = None
    return {"cpu": cpu, "cores": os.cpu_count(), "python": platform.python_version(), "platform": platform.platform(),
            "mpmath_backend": mpmath.libmp.BACKEND, "gmpy2": gmpy}


def median_ms(fn, repeat: int) -> float:
    fn()   # warm up
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t) * 1000)
    return round(statistics.median(times), 2)


def synthetic_resection(n: int):
    """n points around the worked example's pose (reference.examples), error-free images at 60 digits."""
    import mpmath
    from mpmath import mp

    from eo_reference import examples, resection
    from eo_reference.precision import fraction_of, working_precision

    pts = []
    with working_precision(60):
        for k in range(n):
            X = 1000 + 600 * mpmath.cos(2 * mp.pi * k / n) * (1 + (k % 3) / mpmath.mpf(5))
            Y = 2000 + 600 * mpmath.sin(2 * mp.pi * k / n) * (1 + (k % 2) / mpmath.mpf(4))
            Z = mpmath.mpf(20 * (k % 7))
            x, y = examples.image((X, Y, Z))
            pts.append(resection.ControlPoint(str(k + 1), (fraction_of(x), fraction_of(y)),
                                              (fraction_of(X), fraction_of(Y), fraction_of(Z))))
    return resection.ResectionCase(examples.CONVENTION, examples.FOCAL, Fraction(0), Fraction(0), pts)


def measure(repeat: int) -> dict:
    from eo_reference import paper, resection
    from eo_reference.precision import certify, working_precision

    out = {"machine": machine(), "repeat": repeat, "ms": {}}
    ms = out["ms"]
    ms["paper 357, exact chain + replay, certified (60 and 120 digits)"] = median_ms(lambda: paper.compute(50), repeat)
    for n in (6, 20):
        case = synthetic_resection(n)
        for d in (30, 50, 100):
            def run(case=case, d=d):
                with working_precision(d):
                    resection.solve(case)
            ms[f"resection {n} points, one solve at {d} digits"] = median_ms(run, repeat)
        ms[f"resection {n} points, certified at 50 digits (60 and 120)"] = median_ms(
            lambda case=case: certify(lambda: resection.solve(case), 50, minimum=1), repeat)
    return out


def golden_timings(full: bool) -> dict:
    """Seconds to generate and to verify each tier (2 worker processes), and the runner's overhead."""
    import tempfile

    from eo_reference import conform
    from eo_reference.golden import generate, golden_dir, verify

    out = {}
    tiers = ("smoke", "ci", "full") if full else ("smoke", "ci")
    with tempfile.TemporaryDirectory() as tmp:
        for tier in tiers:
            t = time.perf_counter()
            generate.generate(None, tier, 2, Path(tmp) / tier, progress=False)
            out[f"golden generate, tier {tier}, 2 jobs (s)"] = round(time.perf_counter() - t, 1)
    for tier in ("smoke", "ci", "full"):
        t = time.perf_counter()
        verify.verify(None, tier, 2, golden_dir(), progress=False)
        out[f"golden verify, tier {tier}, 2 jobs (s)"] = round(time.perf_counter() - t, 1)
    # runner overhead: judging recorded answers (no candidate process), per 10,000 cases
    total_cases, seconds = 0, 0.0
    for family in ("rotation", "direction", "dms", "nadir", "collinearity"):
        cases = conform.load_cases(family, "full")
        answers = conform.run_candidate(f"{sys.executable} -m eo_reference.candidates.numpy_f64", cases, 600, HERE.parent)
        t = time.perf_counter()
        conform.judge(family, conform.load_cases(family, "full"), answers)
        seconds += time.perf_counter() - t
        total_cases += len(cases)
    out["conformance runner overhead per 10,000 cases (s)"] = round(seconds / total_cases * 10_000, 2)
    return out


def throughput() -> dict:
    """numpy_f64 against the peers, side by side in one run."""
    import numpy as np

    out = {}
    rng = np.random.default_rng(1)
    angles = rng.uniform(-np.pi, np.pi, size=(1_000_000, 3))
    from eo_reference.candidates._generated import rotation as ROT
    t = time.perf_counter()
    M = np.array(ROT.matrix_rzyx(angles[:, 0], angles[:, 1], angles[:, 2]))
    ours = time.perf_counter() - t
    out["numpy_f64 rotation, 10^6 angle triples (s)"] = round(ours, 3)
    try:
        from scipy.spatial.transform import Rotation
        t = time.perf_counter()
        S = Rotation.from_euler("ZYX", angles).as_matrix()
        theirs = time.perf_counter() - t
        out["scipy Rotation.from_euler().as_matrix(), 10^6 triples (s)"] = round(theirs, 3)
        out["numpy_f64 / scipy speed ratio (≥ 1 means numpy_f64 faster)"] = round(theirs / ours, 2)
        assert np.allclose(np.moveaxis(M, 2, 0), S, atol=1e-14)
    except ImportError:
        out["scipy"] = "not installed"
    # resection: numpy_f64 Gauss–Newton with P3P start against OpenCV solvePnP, on the golden cases
    from eo_reference.candidates.numpy_f64.families import resection
    from eo_reference.candidates.peers import opencv_pnp
    from eo_reference.golden import cases
    items = [c["inputs"] for c in cases("resection", "full") if c["expected_error"] is None]
    reps = (10_000 + len(items) - 1) // len(items)
    work = (items * reps)[:10_000]
    t = time.perf_counter()
    for inp in work:
        resection(inp)
    out["numpy_f64 resection, 10,000 cases (s)"] = round(time.perf_counter() - t, 2)
    if importlib.util.find_spec("cv2") is not None:
        for method in ("iterative", "sqpnp"):
            t = time.perf_counter()
            for inp in work:
                try:
                    opencv_pnp.solve(inp, method)
                except Exception:
                    pass
            out[f"OpenCV solvePnP {method}, 10,000 cases (s)"] = round(time.perf_counter() - t, 2)
    else:
        out["opencv"] = "not installed"
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks")
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--quick", action="store_true", help="skip the full-tier generation")
    args = parser.parse_args(argv)
    if args.child:
        print(json.dumps(measure(args.repeat)))
        return 0
    runs = {}
    for label, env in (("gmpy2", {}), ("pure Python", {"MPMATH_NOGMPY": "1"})):
        e = {k: v for k, v in os.environ.items() if k != "MPMATH_NOGMPY"}
        e.update(env)
        r = subprocess.run([sys.executable, "-m", "benchmarks", "--child", "--repeat", str(args.repeat)],
                           capture_output=True, text=True, env=e, cwd=HERE.parent, check=True)
        runs[label] = json.loads(r.stdout)
    result = {"machine": runs["gmpy2"]["machine"], "backends": {k: v["machine"]["mpmath_backend"] for k, v in runs.items()},
              "repeat": args.repeat, "ms": {k: v["ms"] for k, v in runs.items()},
              "golden": golden_timings(not args.quick), "throughput": throughput(),
              "targets": {"resection 6 points, one solve at 50 digits": "≤ 50 ms", "golden verify, tier full": "≤ 60 s",
                          "conformance runner overhead per 10,000 cases": "≤ 2 s",
                          "numpy_f64 rotation against scipy": "≥ 1.0×"}}
    (HERE / "results.json").write_text(json.dumps(result, indent=2, ensure_ascii=False) + "\n", encoding="utf-8")
    lines = ["# Benchmark results", "", f"Machine: {result['machine']['cpu']}, {result['machine']['cores']} cores, "
             f"Python {result['machine']['python']}, {result['machine']['platform']}.", "",
             f"Median of {args.repeat} runs, milliseconds. Backends: " + ", ".join(f"{k} = {v}" for k, v in result["backends"].items()) + ".",
             "", "| job | " + " | ".join(runs) + " |", "|---|" + "---|" * len(runs)]
    for job in runs["gmpy2"]["ms"]:
        lines.append(f"| {job} | " + " | ".join(str(runs[k]["ms"][job]) for k in runs) + " |")
    lines += ["", "Golden data and the runner (seconds, one run each):", ""]
    lines += [f"- {k}: {v}" for k, v in result["golden"].items()]
    lines += ["", "Throughput, side by side in one run:", ""]
    lines += [f"- {k}: {v}" for k, v in result["throughput"].items()]
    lines += ["", "Targets: " + "; ".join(f"{k} {v}" for k, v in result["targets"].items()) + ".", ""]
    (HERE / "RESULTS.md").write_text("\n".join(lines), encoding="utf-8")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
