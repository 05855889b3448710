"""``python -m benchmarks [--rounds N] [--quick]``: time the oracle's jobs, the float64 batch resection
against OpenCV, the precision cost curve, golden verify and the conformance runner; write
benchmarks/results.json and RESULTS.md (REPORT.md's performance section is rendered from the JSON).

Honesty rules (issue 13):

* every figure is the median over ``--rounds`` (≥ 5) *paired* rounds: in each round every job of a
  group runs once, in an order rotated from round to round, so that a load spike on this shared
  machine hits all of them alike; the spread (min–max over the rounds) is given beside the median;
* a ratio against a peer is the median of the per-round ratios, from the same rounds;
* each label says what is timed, and what is not (set-up, compilation, the adapter's frame conversion);
* a peer's refusals and wrong answers are counted beside its time, on the same problems;
* the machine and its load (os.getloadavg at the start and the end) are recorded.

mpmath's backend (gmpy2 or pure Python) is switched by running the oracle jobs in a child process
with ``MPMATH_NOGMPY=1``.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import platform
import resource
import shlex
import statistics
import subprocess
import sys
import tempfile
import time
from fractions import Fraction
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
PY = sys.executable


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
    from importlib import metadata

    def version(dist: str) -> str | None:
        try:
            return metadata.version(dist)
        except metadata.PackageNotFoundError:
            return None
    return {"cpu": cpu, "cores": os.cpu_count(), "python": platform.python_version(), "platform": platform.platform(),
            "mpmath_backend": mpmath.libmp.BACKEND, "gmpy2": gmpy,
            "versions": {d: version(d) for d in ("mpmath", "numpy", "scipy", "opencv-python-headless")}}


def load() -> list[float]:
    return [round(x, 2) for x in os.getloadavg()]


def paired(jobs: dict, rounds: int, warm: bool = True, children: bool = False) -> dict:
    """Run every job once per round (order rotated each round); per job: median, min, max seconds and
    the per-round times of the wall clock, and under ``cpu`` the same of this process's CPU time (all its
    threads, user + system: on a loaded machine the wall clock also counts the time other processes held the
    cores); with ``children``, of the child processes the job waited for (a command's own process and workers).
    ``warm``: one untimed run of each first (imports, caches, compilation)."""
    names = list(jobs)
    if warm:
        for n in names:
            jobs[n]()
    times = {n: [] for n in names}
    cpu = {n: [] for n in names}

    def cpu_now() -> float:
        if not children:
            return time.process_time()
        use = resource.getrusage(resource.RUSAGE_CHILDREN)
        return use.ru_utime + use.ru_stime
    for r in range(rounds):
        order = names[r % len(names):] + names[:r % len(names)]
        for n in order:
            t, c = time.perf_counter(), cpu_now()
            jobs[n]()
            cpu[n].append(cpu_now() - c)
            times[n].append(time.perf_counter() - t)
    return {n: {**stats(ts), "cpu": stats(cpu[n])} for n, ts in times.items()}


def stats(ts: list[float]) -> dict:
    return {"median_s": _r(statistics.median(ts)), "min_s": _r(min(ts)), "max_s": _r(max(ts)), "rounds": len(ts),
            "per_round_s": [_r(t) for t in ts]}


def ratio(a: dict, b: dict) -> dict:
    """Median and spread of the per-round ratios b/a (≥ 1: a is faster)."""
    rs = [y / x for x, y in zip(a["per_round_s"], b["per_round_s"]) if x > 0]
    return {"median": round(statistics.median(rs), 3), "min": round(min(rs), 3), "max": round(max(rs), 3)}


def _r(x: float) -> float:
    return float(f"{x:.4g}")


# --- the oracle (mpmath), run in a child per backend ------------------------------------------------------
def synthetic_resection(n: int, noise: bool = False):
    """n points around the worked example's pose (reference.examples); images at 60 digits, exact;
    with ``noise``, a fixed pseudo-random image error of σ ≈ 0.003 image units added (exact decimals)."""
    import random

    import mpmath
    from mpmath import mp

    from eo_reference import examples, resection
    from eo_reference.precision import fraction_of, working_precision

    rng = random.Random(5)
    pts = []
    with working_precision(60):
        for k in range(n):
            X = 1000 + 600 * mpmath.cos(2 * mp.pi * k / n) * (1 + (k % 3) / mpmath.mpf(5))
            Y = 2000 + 600 * mpmath.sin(2 * mp.pi * k / n) * (1 + (k % 2) / mpmath.mpf(4))
            Z = mpmath.mpf(20 * (k % 7))
            x, y = examples.image((X, Y, Z))
            img = [fraction_of(x), fraction_of(y)]
            if noise:
                img = [v + Fraction(round(rng.gauss(0, 3000)), 10**6) for v in img]
            pts.append(resection.ControlPoint(str(k + 1), tuple(img), (fraction_of(X), fraction_of(Y), fraction_of(Z))))
    return resection.ResectionCase(examples.CONVENTION, examples.FOCAL, Fraction(0), Fraction(0), pts)


def resection_sizes(big: bool) -> list[tuple[int, bool]]:
    """(points, noisy) of the resection jobs; ``big`` adds 5,000 noisy points (the largest accepted)."""
    return [(6, False), (20, False), (6, True), (20, True), (100, True), (1000, True)] + ([(5000, True)] if big else [])


def _selected(label: str, match: list[str] | None) -> bool:
    return not match or any(m in label for m in match)


def oracle_jobs(big: bool, match: list[str] | None = None) -> dict:
    from eo_reference import paper, resection, tacheometer
    from eo_reference.precision import certify, working_precision

    case357 = paper.case_357()
    jobs = {
        "solve tacheometer (case 357): the chain certified at 50 digits (runs at 60 and 120), as `eo-reference solve`":
            lambda: certify(lambda: tacheometer.solve(case357), 50),
        "example 357: exact chain + rigid model + printed-figure replay, each certified at 50 digits (`eo-reference example`)":
            lambda: paper.compute(50),
    }
    for n, noisy in resection_sizes(big):
        case = synthetic_resection(n, noisy)
        kind = "noisy" if noisy else "error-free"
        if n <= 20:
            def one(case=case):
                with working_precision(60):
                    resection.solve(case)
            jobs[f"resection, {n} {kind} points: one solve at 60 digits (closed-form start + Newton's step)"] = one
        jobs[f"resection, {n} {kind} points: certified at 50 digits (runs at 60 and 120; the 120 run warm-started)"] = (
            lambda case=case: resection.resect_certified(case, "gauss-newton", 50))
    return {k: v for k, v in jobs.items() if _selected(k, match)}


def iterations(big: bool, match: list[str] | None = None) -> dict:
    """Iterations of the two certification runs per resection job (counts, not timings)."""
    from eo_reference import resection
    from eo_reference.precision import working_precision

    out = {}
    for n, noisy in resection_sizes(big):
        label = f"{n} {'noisy' if noisy else 'error-free'} points"
        if not _selected(f"resection, {label}", match):
            continue
        case = synthetic_resection(n, noisy)
        with working_precision(60):
            low = resection.solve(case)
        with working_precision(120):
            high = resection.solve(case, "gauss-newton", low[resection.POSE_KEY].value)
            cold = resection.solve(case)
        out[label] = {
            "60-digit run (closed-form start)": int(low["iterations"].value),
            "120-digit run, warm (from the 60-digit pose)": int(high["iterations"].value),
            "120-digit run, cold (closed-form start)": int(cold["iterations"].value)}
    return out


def child(rounds: int, big: bool, match: list[str] | None = None) -> dict:
    return {"machine": machine(), "oracle": paired(oracle_jobs(big, match), rounds), "iterations": iterations(big, match)}


# --- the precision cost curve ----------------------------------------------------------------------------
def curve(rounds: int, digits: list[int]) -> list[dict]:
    from eo_reference import paper, rotation, tacheometer
    from eo_reference.angles import ExactAngle
    from eo_reference.precision import certify

    case357 = paper.case_357()
    angles = [ExactAngle(Fraction(v), "deg") for v in (10, 20, 30)]
    out = []
    for d in digits:
        jobs = {"solve tacheometer": lambda d=d: certify(lambda: tacheometer.solve(case357), d),
                "rotation angles→matrix": lambda d=d: certify(
                    lambda: rotation.matrix_from_angles("wolf-opk", [a.radians() for a in angles]), d)}
        r = paired(jobs, rounds, warm=d <= 1000)
        out.append({"digits": d, **{k: v for k, v in r.items()}})
    return out


# --- float64 resection: batch against OpenCV -------------------------------------------------------------
def _reference_optimum(problems):
    """Per problem the least-squares optimum by scipy's Levenberg–Marquardt from the true pose, with its
    own projection and rotation parametrisation (an independent route: no generated code)."""
    import numpy as np
    from scipy.optimize import least_squares
    from scipy.spatial.transform import Rotation

    from eo_reference.candidates.numpy_f64.batch import _Group

    out = []
    for pr in problems:
        name = pr["convention"]
        g = _Group(name, np.array([pr["f"]]), np.zeros(1), np.zeros(1), pr["obs"][None], pr["P"][None],
                   np.ones((1, len(pr["P"])), bool))
        R0 = g.object_from_camera(pr["truth"][None])[0]
        c = g.reg["camera"]

        def project(z, R0=R0, pr=pr, c=c):
            R = R0 @ Rotation.from_rotvec(z[3:]).as_matrix()
            u = (pr["P"] - z[:3]) @ R
            s = c["depth_sign"] * pr["f"] / u[:, c["depth"]]
            return np.concatenate([u[:, c["xi"]] * s - pr["obs"][:, 0], u[:, c["eta"]] * s - pr["obs"][:, 1]])

        z = least_squares(project, np.concatenate([pr["truth"][:3], np.zeros(3)]), method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15).x
        out.append((z[:3], R0 @ Rotation.from_rotvec(z[3:]).as_matrix()))
    return out


def _judge_poses(poses, refs, scale):
    """Counts: at the optimum, short of it (close but not at it), wrong (a different pose), refused."""
    import numpy as np

    counts = {"at the least-squares optimum": 0, "short of the optimum (within 1e-3 of the scene, not 1e-7)": 0,
              "wrong pose (off by more than 1e-3 of the scene or 1e-3 rad)": 0, "refused": 0}
    worst = 0.0
    for pose, (S, R), sc in zip(poses, refs, scale):
        if pose is None:
            counts["refused"] += 1
            continue
        dS = np.abs(pose[0] - S).max() / sc
        dR = np.abs(pose[1] - R).max()
        d = max(dS, dR)
        if d > 1e-3:
            counts["wrong pose (off by more than 1e-3 of the scene or 1e-3 rad)"] += 1
        elif d > 1e-7:
            counts["short of the optimum (within 1e-3 of the scene, not 1e-7)"] += 1
            worst = max(worst, d)
        else:
            counts["at the least-squares optimum"] += 1
            worst = max(worst, d)
    counts["largest deviation from the optimum among non-wrong answers (relative)"] = float(f"{worst:.3g}")
    return counts


def _threads() -> dict:
    """The thread settings both solvers ran with (neither is changed by the benchmark): numpy's BLAS pool
    (OPENBLAS_NUM_THREADS / OMP_NUM_THREADS as set in the environment), OpenCV's cv2.getNumThreads() and
    the process's thread count (/proc/self/status).  solvePnP and the batch's small per-problem matrix
    products run on one thread each either way; the CPU figures count every thread."""
    out = {k: os.environ.get(k) for k in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS")}
    if importlib.util.find_spec("cv2") is not None:
        import cv2
        out["cv2.getNumThreads()"] = cv2.getNumThreads()
    try:
        out["process threads"] = next(int(line.split()[1]) for line in Path("/proc/self/status").read_text().splitlines()
                                      if line.startswith("Threads:"))
    except (OSError, StopIteration, ValueError):
        pass
    return out


LABEL_BATCH = ("batch resection: numpy_f64.batch.resect_batch, one call per camera convention on all the problems "
               "(timed: the calls alone; packing the arrays and reading centres and rotations off the answers not timed)")


def float64_resection(rounds: int, count: int) -> dict:
    """The batch resection against OpenCV solvePnP on the same ``count`` problems, in the same paired rounds.

    Each timed job is the solver's own work only: ours the resect_batch calls on arrays packed before the
    rounds; OpenCV's a loop of cv2.solvePnP on image coordinates converted to OpenCV's camera frame before
    the rounds.  Answers (ok, rvec, tvec / params) are kept and converted to (centre, rotation) after the
    timing; a cv2.error or ok=False is a refusal, counted (never dropped), an exception separately too."""
    import numpy as np

    from eo_reference.candidates.numpy_f64 import batch

    from . import problems as PR

    probs = PR.make(count)
    groups = PR.grouped(probs)
    out = {"problems": f"{count} synthetic problems (benchmarks/problems.py: 6–20 points, three camera conventions, "
                       "half error-free, half with σ = 0.003 image noise), the same for every solver"}
    raw: dict = {}
    raised: dict = {}

    def run_batch():
        raw[LABEL_BATCH] = {name: batch.resect_batch(name, g["f"], g["x0"], g["y0"], g["obs"], g["P"], g["mask"])
                            for name, g in groups.items()}

    def batch_poses():
        res = [None] * count
        for name, g in groups.items():
            r = raw[LABEL_BATCH][name]
            R = batch._Group(name, g["f"], g["x0"], g["y0"], g["obs"], g["P"], g["mask"]).object_from_camera(
                np.nan_to_num(r.params))
            for i, k in enumerate(g["index"]):
                res[k] = None if r.refusal[i] is not None else (r.params[i, :3], R[i])
        return res

    jobs = {LABEL_BATCH: run_batch}
    convert = {LABEL_BATCH: batch_poses}
    if importlib.util.find_spec("cv2") is not None:
        import cv2

        from eo_reference.candidates.peers.opencv_pnp import F

        K = np.array([[PR.FOCAL, 0, 0], [0, PR.FOCAL, 0], [0, 0, 1.0]])
        uvs = []
        for p in probs:   # the adapter's frame conversion, done once, outside the timing
            c = PR.REG[p["convention"]]["camera"]
            rays = np.zeros((len(p["obs"]), 3))
            rays[:, c["xi"]], rays[:, c["eta"]], rays[:, c["depth"]] = p["obs"][:, 0], p["obs"][:, 1], c["depth_sign"] * p["f"]
            cv = rays @ F[p["convention"]].T
            uvs.append(np.ascontiguousarray(cv[:, :2] / cv[:, 2:3] * p["f"]))
        pts = [np.ascontiguousarray(p["P"]) for p in probs]

        def cv_loop(flag, label):
            solve = cv2.solvePnP

            def run():
                res = []
                errors = 0
                for P, uv in zip(pts, uvs):
                    try:
                        res.append(solve(P, uv, K, None, flags=flag))
                    except cv2.error:
                        res.append(None)
                        errors += 1
                raw[label], raised[label] = res, errors
            return run

        def cv_poses(label):
            def poses():
                res = []
                for p, r in zip(probs, raw[label]):
                    if r is None or not r[0]:
                        res.append(None)
                        continue
                    Rcv, _ = cv2.Rodrigues(r[1])
                    res.append(((-Rcv.T @ r[2]).ravel(), Rcv.T @ F[p["convention"]]))
                return res
            return poses
        for flag, nm in ((cv2.SOLVEPNP_SQPNP, "SQPnP"), (cv2.SOLVEPNP_ITERATIVE, "ITERATIVE")):
            label = (f"OpenCV solvePnP {nm}: a Python loop of cv2.solvePnP over the same problems (timed: the calls alone; "
                     "the frame conversion of the inputs, cv2.Rodrigues and the conversion of the answers not timed)")
            jobs[label] = cv_loop(flag, label)
            convert[label] = cv_poses(label)
    timing = paired(jobs, rounds)
    refs = _reference_optimum(probs)
    scale = [1 + np.abs(p["P"]).max() for p in probs]
    out["solvers"] = {}
    for k, v in timing.items():
        answers = _judge_poses(convert[k](), refs, scale)
        answers["of the refused: raised an exception"] = raised.get(k, 0)
        out["solvers"][k] = {**v, "per_problem_us": _r(v["median_s"] / count * 1e6),
                             "per_problem_us_min_max": [_r(v["min_s"] / count * 1e6), _r(v["max_s"] / count * 1e6)],
                             "cpu_per_problem_us": _r(v["cpu"]["median_s"] / count * 1e6),
                             "cpu_per_problem_us_min_max": [_r(v["cpu"]["min_s"] / count * 1e6),
                                                            _r(v["cpu"]["max_s"] / count * 1e6)],
                             "answers": answers}
    sq = next((k for k in timing if "SQPnP" in k), None)
    if sq:
        out["solvers"][LABEL_BATCH]["speed ratio vs OpenCV SQPnP, same rounds (≥ 1: batch faster)"] = ratio(timing[LABEL_BATCH], timing[sq])
        out["solvers"][LABEL_BATCH]["CPU-time ratio vs OpenCV SQPnP, same rounds (≥ 1: batch faster)"] = ratio(
            timing[LABEL_BATCH]["cpu"], timing[sq]["cpu"])
    out["threads"] = _threads()
    out["reference"] = ("the least-squares optimum per problem by scipy.optimize.least_squares (method lm) from the true "
                        "pose, with its own projection and a rotation-vector parametrisation (no generated code)")
    return out


def cpu_markdown(result: dict) -> str:
    """The float64 section's wall-clock and CPU time per problem side by side, with the thread settings
    (RESULTS.md; reference/report.py renders the wall-clock table)."""
    fr = result.get("float64_resection")
    if not fr or not all("cpu_per_problem_us" in v for v in fr["solvers"].values()):
        return ""
    rows = ["| solver | wall per problem, µs | CPU per problem, µs (this process, all threads) |", "|---|---|---|"]
    for k, v in fr["solvers"].items():
        a, b = v["per_problem_us_min_max"], v["cpu_per_problem_us_min_max"]
        rows.append(f"| {k.split(':')[0]} | {v['per_problem_us']} ({a[0]}–{a[1]}) | {v['cpu_per_problem_us']} ({b[0]}–{b[1]}) |")
    ours = next(iter(fr["solvers"].values()))
    lines = ["", "Float64 resection, wall clock and CPU time per problem (the same paired rounds):", "", *rows, ""]
    for key in ("speed ratio vs OpenCV SQPnP, same rounds (≥ 1: batch faster)",
                "CPU-time ratio vs OpenCV SQPnP, same rounds (≥ 1: batch faster)"):
        if key in ours:
            q = ours[key]
            lines.append(f"- batch, {key}: {q['median']} ({q['min']}–{q['max']})")
    lines += [f"- threads: {', '.join(f'{k} = {v}' for k, v in fr.get('threads', {}).items())}", ""]
    return "\n".join(lines)


def conform_stages_markdown(result: dict) -> str:
    """The conformance runner's stages (RESULTS.md): CPU seconds per run, median (min–max) over the rounds."""
    stages = result.get("conform", {}).get("stages (CPU s per run, in-process)")
    if not stages:
        return ""
    rows = ["| stage | CPU s per run |", "|---|---|"]
    rows += [f"| {k} | {v['median_s']} ({v['min_s']}–{v['max_s']}) |" for k, v in stages.items()]
    return "\n".join(["", f"Conformance runner, {result['conform']['cases']} cases, by stage (each timed alone; CPU time):",
                      "", *rows, ""])


# --- golden verify, conform -------------------------------------------------------------------------------
def golden_verify(rounds: int, tiers: list[str]) -> dict:
    """`eo-reference golden verify --tier T --jobs 2` as a user runs it: a fresh process (its start-up, imports and
    pool included), not a call inside this process, whose state (the float64 section's numpy and OpenCV, caches of
    earlier rounds) is not the user's.  CPU time: that of the command and its workers (the children's rusage)."""
    def job(t, tolerances=True):
        argv = ["golden", "verify", "--tier", t, "--jobs", "2", "--no-progress"]
        # without the tolerance step: the command with verify.tolerance_problem replaced before the workers fork
        cmd = ([PY, "-m", "eo_reference", *argv] if tolerances else
               [PY, "-c", "import sys; from eo_reference.golden import verify; verify.tolerance_problem = lambda *a: None; "
                f"from eo_reference.cli import main; sys.exit(main({argv!r}))"])

        def run():
            r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT)
            if r.returncode != 0:
                raise RuntimeError(f"golden verify failed: status {r.returncode}: {r.stdout[-300:]} {r.stderr[-300:]}")
        return run
    from eo_reference.report import VERIFY_WITHOUT_TOLERANCES

    jobs = {}
    for t in tiers:
        jobs[f"eo-reference golden verify --tier {t} --jobs 2 (a fresh process; every family; manifest, schema, fields, "
             f"draws, values recomputed, tolerances re-derived)"] = job(t)
        jobs[f"{VERIFY_WITHOUT_TOLERANCES} (not a user option: the three perturbed evaluations per line "
             f"left out, to show their share)"] = job(t, tolerances=False)
    return paired(jobs, rounds, warm=False, children=True)


def echo_answers(cases: list[dict]) -> str:
    """The right answer line of each case, precomputed for benchmarks/echo_candidate.py: the golden binary64
    twin (hex) of every numeric field, text fields as published, the expected error code."""
    lines = []
    for c in cases:
        if c["expected_error"] is not None:
            lines.append({"id": c["id"], "error": c["expected_error"]})
        else:
            lines.append({"id": c["id"], "outputs": {k: c["expected_binary64"].get(k, v) for k, v in c["expected"].items()}})
    return "".join(json.dumps(a, ensure_ascii=False) + "\n" for a in lines)


def conform_overhead(rounds: int) -> dict:
    """`eo-reference conform --family all --tier full --cmd CANDIDATE` end to end over every family's full tier
    (one runner process, one candidate run), minus the candidate's own run on the same payload: the runner's
    overhead (its process start, reading and checking the golden data, writing the payload, reading the
    candidate's output, judging).  The candidate is benchmarks/echo_candidate.py (precomputed right answers),
    so that what is subtracted is small and the figure does not hide in the noise of a real candidate's time."""
    from eo_reference import conform
    from eo_reference.golden.families import UNITS

    tmp = Path(tempfile.mkdtemp(prefix="eo-bench-"))
    cases = [c for fam in UNITS for c in conform.load_cases(fam, "full")]
    n = len(cases)
    (tmp / "answers.jsonl").write_text(echo_answers(cases), encoding="utf-8")
    payload = tmp / "payload.jsonl"
    payload.write_bytes(conform._payload(cases))         # the bytes the runner writes to the candidate
    cmd = [PY, "-m", "benchmarks.echo_candidate", str(tmp / "answers.jsonl")]

    def candidate_alone():
        with payload.open("rb") as fh:
            subprocess.run(cmd, stdin=fh, stdout=subprocess.DEVNULL, check=True, cwd=ROOT)

    def end_to_end():
        r = subprocess.run([PY, "-m", "eo_reference", "conform", "--family", "all", "--tier", "full", "--cmd", shlex.join(cmd)],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT)
        if r.returncode != 0 or f"{n} cases, {n} passed, 0 failed" not in r.stdout:
            raise RuntimeError(f"conform --cmd did not pass every case: status {r.returncode}: {r.stdout[-300:]} {r.stderr[-300:]}")
    t = paired({"candidate alone (benchmarks/echo_candidate.py on the payload of every family's full tier, one process)": candidate_alone,
                f"eo-reference conform --family all --tier full --cmd (echo candidate), {n} cases, end to end": end_to_end}, rounds)
    a, b = t.values()
    over = [y - x for x, y in zip(a["per_round_s"], b["per_round_s"])]
    return {"cases": n, **t, "overhead per 10,000 cases (end to end − candidate alone), s": {
        "median": _r(statistics.median(over) / n * 10_000), "min": _r(min(over) / n * 10_000), "max": _r(max(over) / n * 10_000)},
        **conform_stages(rounds, tmp / "answers.jsonl")}


def conform_stages(rounds: int, answers: Path) -> dict:
    """Where the runner's time goes: each stage of ``conform --family all --tier full`` timed alone in this process
    (CPU time, the collector paused as the runner pauses it), and the import of the CLI and the runner in a fresh
    interpreter (its own CPU time, interpreter start-up not included).  The candidate's run is not a stage here."""
    from eo_reference import conform
    from eo_reference.golden.families import UNITS

    text = answers.read_text(encoding="utf-8")
    probe = ("import time; t = time.process_time(); import eo_reference.cli, eo_reference.conform; "
             "print(time.process_time() - t)")
    got: dict = {}

    def stage(name, fn):
        c = time.process_time()
        value = fn()
        got.setdefault(name, []).append(time.process_time() - c)
        return value

    for _ in range(rounds):
        imports = subprocess.run([PY, "-c", probe], capture_output=True, text=True, check=True, cwd=ROOT).stdout
        got.setdefault("import eo_reference.cli and eo_reference.conform (fresh interpreter)", []).append(float(imports))
        with conform._gc_paused():
            per = stage("read the golden data (manifest, sha256, every line of every family's full tier)",
                        lambda: (lambda m: {f: conform.load_cases(f, "full", None, m) for f in UNITS})(conform._manifest(None)))
            cases = [c for f in UNITS for c in per[f]]
            stage("write the payload (one line per case)", lambda: conform._payload(cases))
            ans = stage("read the candidate's answer lines (reading.loads_line, ids checked)",
                        lambda: conform.parse_answers(text, {c["id"]: c for c in cases}))
            stage("judge every field (exact integers)", lambda: {f: conform.judge(f, per[f], None, None, ans) for f in UNITS})
    return {"stages (CPU s per run, in-process)": {k: stats(v) for k, v in got.items()}}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks")
    parser.add_argument("--rounds", type=int, default=5, help="paired rounds per figure (≥ 5)")
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--big", action="store_true", help="add the 5,000-noisy-point oracle job (the largest accepted)")
    parser.add_argument("--match", action="append", metavar="TEXT",
                        help="oracle section: only the jobs whose label contains TEXT (repeatable), e.g. '1000 noisy'; "
                             "their figures replace those of results.json, the other jobs' are kept")
    parser.add_argument("--quick", action="store_true", help="curve to 1,000 digits, golden verify of the smoke tier (not full)")
    parser.add_argument("--problems", type=int, default=10_000)
    parser.add_argument("--only", action="append", choices=["oracle", "curve", "float64", "verify", "conform"],
                        help="measure only this section (repeatable), keeping the others of results.json")
    args = parser.parse_args(argv)
    if args.rounds < 5 and not args.child:
        parser.error("--rounds must be at least 5 (figures are medians over paired rounds)")
    if args.child:
        print(json.dumps(child(args.rounds, args.big, args.match)))
        return 0
    started = load()
    path = HERE / "results.json"
    result = json.loads(path.read_text(encoding="utf-8")) if args.only and path.is_file() else {}
    sections = args.only or ["oracle", "curve", "float64", "verify", "conform"]
    if "oracle" in sections:
        runs = {}
        for label, env in (("gmpy2", {}), ("pure Python", {"MPMATH_NOGMPY": "1"})):
            e = {k: v for k, v in os.environ.items() if k != "MPMATH_NOGMPY"}
            e.update(env)
            extra = (["--big"] if args.big else []) + [a for m in (args.match or []) for a in ("--match", m)]
            r = subprocess.run([PY, "-m", "benchmarks", "--child", "--rounds", str(args.rounds)] + extra,
                               capture_output=True, text=True, env=e, cwd=ROOT, check=True)
            runs[label] = json.loads(r.stdout)
        oracle = {k: v["oracle"] for k, v in runs.items()}
        its = runs["gmpy2"]["iterations"]
        if args.match:   # only some jobs measured: merge them into the figures kept
            oracle = {k: {**result.get("oracle", {}).get(k, {}), **v} for k, v in oracle.items()}
            its = {**result.get("iterations", {}), **its}
        result.update({"backends": {k: v["machine"]["mpmath_backend"] for k, v in runs.items()},
                       "oracle": oracle, "iterations": its})
    if "curve" in sections:
        result["precision_curve"] = curve(args.rounds, [50, 100, 300, 1000] + ([] if args.quick else [3000, 10000]))
    if "float64" in sections:
        result["float64_resection"] = float64_resection(args.rounds, args.problems)
    if "verify" in sections:
        result["golden_verify"] = golden_verify(args.rounds, ["smoke"] if args.quick else ["full"])
    if "conform" in sections:
        result["conform"] = conform_overhead(args.rounds)
    result.update({
        "machine": machine(), "rounds": args.rounds,
        "load_average_1_5_15_min": {**result.get("load_average_1_5_15_min", {}), **{f"start ({', '.join(sections)})": started}},
        "targets": {"batch resection per problem": "below OpenCV SQPnP's, 0 wrong poses",
                    "resection 1,000 noisy points certified at 50 digits": "≤ 3 s",
                    "resection 6 points certified at 50 digits": "≤ 20 ms",
                    "conform --cmd overhead per 10,000 cases": "≤ 2 s", "golden verify, tier full": "≤ 14 s",
                    "iterations of each run on noisy data": "≤ 6"},
    })
    result["load_average_1_5_15_min"][f"end ({', '.join(sections)})"] = load()
    path.write_text(json.dumps(result, indent=2, ensure_ascii=False) + "\n", encoding="utf-8")
    from eo_reference.report import performance_markdown
    text = "# Benchmark results\n\n" + performance_markdown(result) + "\n" + cpu_markdown(result) + conform_stages_markdown(result)
    (HERE / "RESULTS.md").write_text(text, encoding="utf-8")
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
