"""``python -m benchmarks [--quick]``: time the oracle's main jobs; write benchmarks/results.json and RESULTS.md.

Each figure is the median of several runs (``--repeat``), in milliseconds, on the machine named
in the output.  mpmath's backend (gmpy2 or pure Python) is switched by running the same
measurement in a child process with ``MPMATH_NOGMPY=1``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import time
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
    """A deterministic aerial case with n points (noise-free images at 60 digits)."""
    from fractions import Fraction

    import mpmath
    from mpmath import mp

    from reference import resection
    from reference._generated import collinearity as C
    from reference.precision import fraction_of, working_precision

    with working_precision(60):
        ang = [mpmath.mpf(2) * mp.pi / 180, -mpmath.mpf(3) / 2 * mp.pi / 180, 100 * mp.pi / 180]
        S = [1000, 2000, 1500]
        pts = []
        for k in range(n):
            X = 1000 + 600 * mpmath.cos(2 * mp.pi * k / n) * (1 + (k % 3) / mpmath.mpf(5))
            Y = 2000 + 600 * mpmath.sin(2 * mp.pi * k / n) * (1 + (k % 2) / mpmath.mpf(4))
            Z = mpmath.mpf(20 * (k % 7))
            x, y = C.image_from_object_lecture_first_system(*S, *ang, mpmath.mpf("153.24"), 0, 0, X, Y, Z)
            pts.append(resection.ControlPoint(str(k + 1), (fraction_of(x), fraction_of(y)),
                                              (fraction_of(X), fraction_of(Y), fraction_of(Z))))
    return resection.ResectionCase("lecture-first-system", Fraction("153.24"), Fraction(0), Fraction(0), pts)


def measure(repeat: int) -> dict:
    from reference import paper, resection
    from reference.precision import certify, working_precision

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


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks")
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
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
              "targets": {"resection 6 points, one solve at 50 digits": "≤ 50 ms"}}
    (HERE / "results.json").write_text(json.dumps(result, indent=2, ensure_ascii=False) + "\n", encoding="utf-8")
    lines = ["# Benchmark results", "", f"Machine: {result['machine']['cpu']}, {result['machine']['cores']} cores, "
             f"Python {result['machine']['python']}, {result['machine']['platform']}.", "",
             f"Median of {args.repeat} runs, milliseconds. Backends: " + ", ".join(f"{k} = {v}" for k, v in result["backends"].items()) + ".",
             "", "| job | " + " | ".join(runs) + " |", "|---|" + "---|" * len(runs)]
    for job in runs["gmpy2"]["ms"]:
        lines.append(f"| {job} | " + " | ".join(str(runs[k]["ms"][job]) for k in runs) + " |")
    lines += ["", "Targets: " + "; ".join(f"{k} {v}" for k, v in result["targets"].items()) + ".", ""]
    (HERE / "RESULTS.md").write_text("\n".join(lines), encoding="utf-8")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
