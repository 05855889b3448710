"""The conformance runner: judge an implementation against the golden data (DESIGN.md protocol).

The runner writes ``{"id", "family", "inputs"}`` lines to the candidate's stdin and reads
``{"id", "outputs": {…}}`` or ``{"id", "error": "<code>"}`` lines from its stdout (or from a
file given with ``--outputs``).  Each numeric output is compared with the expected decimal
value under the case's own tolerance (absolute, in the field's unit; angles on the circle);
text outputs and error codes must be equal.  Outputs are read from their JSON text: a JSON
number or a decimal string is taken as written, a ``0x…p…`` string as binary64 hex.

It fails — never passes — on: zero cases, a golden file that is unreadable or differs from
its manifest, a missing, duplicated or unknown id, a malformed line, a candidate crash or
timeout, an error where a value was expected, a value where an error was expected, and a
missing output field.  Exit status 0 all pass, 1 any failure, 2 misuse.
"""

from __future__ import annotations

import hashlib
import json
import shlex
import subprocess
from fractions import Fraction
from pathlib import Path

from .errors import EOError
from .golden import golden_dir, in_tier
from .golden import binary64
from .golden.families import UNITS, distance
from .numbers import loads_exact, parse_decimal


class ConformError(Exception):
    """The run itself failed (not a per-case failure): it is reported and the run fails."""


def load_cases(family: str, tier: str, folder: Path | None = None) -> list[dict]:
    folder = folder or golden_dir()
    if family not in UNITS:
        raise EOError("usage", f"unknown family {family!r}; families: {', '.join(UNITS)}")
    if not (folder / "MANIFEST.json").is_file():
        raise EOError("golden-missing", f"{folder / 'MANIFEST.json'} does not exist: no golden data there")
    try:
        manifest = json.loads((folder / "MANIFEST.json").read_text(encoding="utf-8"))
        info = manifest["files"][family]
        data = (folder / info["path"]).read_bytes()
    except (OSError, ValueError, KeyError) as exc:
        raise ConformError(f"golden data for {family} unreadable: {exc}") from None
    if hashlib.sha256(data).hexdigest() != info["sha256"]:
        raise ConformError(f"{info['path']} differs from MANIFEST.json: the golden file was altered")
    out = []
    for line in data.decode("utf-8").splitlines():
        case = json.loads(line)
        if in_tier(case["tier"], tier):
            out.append(case)
    return out


def _value(x) -> Fraction:
    if isinstance(x, bool) or x is None:
        raise ValueError("not a number")
    if isinstance(x, str) and x.lower().lstrip("-").startswith("0x"):
        return _from_hex(x)
    return parse_decimal(str(x))


def _from_hex(text: str) -> Fraction:
    t = text.strip().lower()
    sign = -1 if t.startswith("-") else 1
    t = t.lstrip("-+")[2:]
    mant, _, exp = t.partition("p")
    whole, _, frac = mant.partition(".")
    value = Fraction(int(whole or "0", 16)) + (Fraction(int(frac, 16), 16 ** len(frac)) if frac else 0)
    return sign * value * Fraction(2) ** int(exp or "0")


def run_candidate(cmd: str, cases: list[dict], timeout: float, cwd: Path | None = None) -> str:
    payload = "".join(json.dumps({"id": c["id"], "family": c["family"], "inputs": c["inputs"]}, ensure_ascii=False) + "\n"
                      for c in cases)
    try:
        proc = subprocess.run(shlex.split(cmd), input=payload, capture_output=True, text=True, timeout=timeout, cwd=cwd)
    except subprocess.TimeoutExpired:
        raise ConformError(f"the candidate did not finish within {timeout} s") from None
    except OSError as exc:
        raise ConformError(f"cannot start the candidate: {exc}") from None
    if proc.returncode != 0:
        tail = proc.stderr.strip().splitlines()[-1:] if proc.stderr.strip() else []
        raise ConformError(f"the candidate exited with status {proc.returncode}" + (f": {tail[0]}" if tail else ""))
    return proc.stdout


def judge(family: str, cases: list[dict], output_text: str) -> dict:
    """Compare candidate output lines with the golden cases; the summary (see module doc)."""
    if not cases:
        raise ConformError("zero cases selected: nothing was judged")
    by_id = {c["id"]: c for c in cases}
    answers: dict[str, dict] = {}
    for n, line in enumerate(output_text.splitlines(), 1):
        if not line.strip():
            continue
        try:
            obj = loads_exact(line)
        except (ValueError, EOError):
            raise ConformError(f"output line {n} is not JSON") from None
        if not isinstance(obj, dict) or "id" not in obj or ("outputs" in obj) == ("error" in obj):
            raise ConformError(f"output line {n} is malformed: it needs an id and exactly one of outputs, error")
        cid = obj["id"]
        if cid not in by_id:
            raise ConformError(f"output line {n}: unknown id {cid!r}")
        if cid in answers:
            raise ConformError(f"output line {n}: duplicated id {cid}")
        answers[cid] = obj
    missing = [cid for cid in by_id if cid not in answers]
    if missing:
        raise ConformError(f"{len(missing)} case(s) unanswered, e.g. {missing[0]}")
    fields: dict[str, dict] = {}
    failures = []
    passed = 0
    for cid, case in by_id.items():
        problems = case_problems(case, answers[cid], fields)
        if problems:
            failures.append({"id": cid, "problems": [{"field": f, "message": m} for f, m in problems]})
        else:
            passed += 1
    return {
        "family": family, "cases": len(by_id), "passed": passed, "failed": len(failures),
        "fields": {k: {**v, "worst_error": _sci(v["worst_error"]), "worst_ulps": _sci(v["worst_ulps"])}
                   for k, v in fields.items()},
        "failures": failures,
    }


def case_problems(case: dict, ans: dict, fields: dict | None = None) -> list[tuple[str, str]]:
    """What is wrong with one answer (``{"outputs": …}`` or ``{"error": …}``) to one golden case.

    Each problem is (field, message); a numeric message names the expected value, the value
    got, the error in the field's unit and the tolerance.  ``fields``, when given, collects the
    per-field statistics of :func:`judge` (cases, failures, the worst error and its case).
    """
    units = UNITS[case["family"]]
    problems = []
    if case["expected_error"] is not None:
        if "error" not in ans:
            problems.append(("(error)", f"expected error {case['expected_error']}, got a value"))
        elif ans["error"] != case["expected_error"]:
            problems.append(("(error)", f"expected error {case['expected_error']}, got {ans['error']}"))
        return problems
    if "error" in ans:
        return [("(error)", f"expected a value, got error {ans['error']}")]
    outputs = ans["outputs"]
    for field, expected in case["expected"].items():
        if field not in outputs:
            problems.append((field, "missing"))
            continue
        got = outputs[field]
        if units[field] == "text":
            if got != expected:
                problems.append((field, f"got {got!r}, expected {expected!r}"))
            continue
        try:
            g = _value(got)
        except (ValueError, EOError, ZeroDivisionError):
            problems.append((field, f"not a number: {got!r}"))
            continue
        e = parse_decimal(expected)
        err = distance(units[field], g, e)
        tol = parse_decimal(case["tolerance"][field]["abs"])
        if fields is not None:
            stat = fields.setdefault(field, {"unit": units[field], "cases": 0, "failed": 0, "worst_error": Fraction(0),
                                             "worst_ulps": Fraction(0), "worst_case": None})
            stat["cases"] += 1
            if err > stat["worst_error"] or stat["worst_case"] is None:   # the worst case, and its error in ulps
                stat["worst_error"], stat["worst_case"] = err, case["id"]
                stat["worst_ulps"] = err / binary64.ulp(binary64.nearest(e))
            stat["failed"] += err > tol
        if err > tol:
            problems.append((field, f"got {got}, expected {expected}: error {_sci(err)} {units[field]} "
                                    f"> tolerance {case['tolerance'][field]['abs']}"))
    return problems


def _sci(q: Fraction) -> str:
    if q == 0:
        return "0"
    from .precision import to_mpf, working_precision
    import mpmath
    with working_precision(20):
        return mpmath.nstr(to_mpf(q), 3)


def summary_text(s: dict) -> str:
    lines = [f"conformance, family {s['family']}: {s['cases']} cases, {s['passed']} passed, {s['failed']} failed", "",
             f"{'field':22s} {'unit':6s} {'cases':>6s} {'failed':>6s} {'worst error':>12s} {'worst ulps':>11s}  worst case"]
    for k, v in s["fields"].items():
        lines.append(f"{k:22s} {v['unit']:6s} {v['cases']:6d} {v['failed']:6d} {v['worst_error']:>12s} {v['worst_ulps']:>11s}  {v['worst_case']}")
    for f in s["failures"][:20]:
        lines.append(f"FAIL {f['id']}: " + "; ".join(f"{p['field']}: {p['message']}" for p in f["problems"]))
    if len(s["failures"]) > 20:
        lines.append(f"… and {len(s['failures']) - 20} more failures")
    lines.append(f"{s['passed']} passed, {s['failed']} failed")
    return "\n".join(lines)


def conform(family: str, tier: str = "ci", cmd: str | None = None, outputs: Path | None = None,
            timeout: float = 600, folder: Path | None = None, cwd: Path | None = None, score: bool = False) -> dict:
    cases = load_cases(family, tier, folder)
    if not cases:
        raise ConformError("zero cases selected: nothing was judged")
    if (cmd is None) == (outputs is None):
        raise EOError("usage", "give exactly one of --cmd and --outputs")
    text = run_candidate(cmd, cases, timeout, cwd) if cmd else Path(outputs).read_text(encoding="utf-8")
    summary = judge(family, cases, text)
    if score:
        from .score import score as accuracy
        summary["score"] = accuracy(family, cases, text)
    return summary
