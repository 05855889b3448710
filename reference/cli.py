"""The ``eo-reference`` command line (DESIGN.md "Command line").

Every subcommand accepts ``--json`` (machine output, every number a decimal string); those
that compute accept ``--digits N`` (significant decimal digits sought; certified by a second
run at higher precision), and no command accepts an option it does not use.  A refusal prints
``error: <code>: <message>`` on stderr — or ``{"error": {"code", "message"}}`` on stdout with
``--json`` — and exits with status 2; a defect of eo-reference itself is ``internal``, status 3
(``EO_DEBUG=1`` adds its traceback on stderr).  A closed output pipe (``| head``) ends quietly.
"""

from __future__ import annotations

import argparse
import functools
import os
import sys
import traceback
from pathlib import Path
from typing import Sequence

from . import __version__
from .errors import EOError
from .output import brief as _brief
from .output import dumps, render
from .output import short_dms as _short_dms
from .precision import DEFAULT_DIGITS, MIN_CERTIFIED_DIGITS
from .reading import MAX_DIGITS, parse_count

MIN_DIGITS = MIN_CERTIFIED_DIGITS


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # argparse's exit(2) with usage text becomes our error line
        raise EOError("usage", message)


def _coursework(p: argparse.ArgumentParser, **kw) -> None:
    from .steps import add_options

    add_options(p, **kw)


def _common(p: argparse.ArgumentParser, digits: bool = True) -> None:
    """``--json`` for every command; ``--digits`` only for the commands that compute with it."""
    p.add_argument("--json", action="store_true", help="machine output (JSON, numbers as decimal strings)")
    if digits:
        p.add_argument("--digits", type=_count("--digits", MIN_DIGITS, MAX_DIGITS), default=None,
                       help=f"significant decimal digits sought (default {DEFAULT_DIGITS}); certified by a second, higher precision")


def _count(option: str, low: int, high: int):
    """argparse type for an integer option, read by the reading layer (ASCII digits, a stated range)."""
    return lambda text: parse_count(text, option, low, high)


def _folder(option: str):
    """argparse type for a folder path: an empty text is refused (Path("") would be the current folder)."""
    def parse(text: str) -> Path:
        if not text.strip():
            raise EOError("usage", f"{option}: an empty path (name a folder; '.' for the current one)")
        return Path(text)
    return parse


_SEP = "\x1f"


def _tokens(n: int):
    """argparse type for an option whose n values were gathered by :func:`_gather` (negatives allowed)."""
    def parse(text: str) -> list[str]:
        values = text.split(_SEP)
        if len(values) != n:
            raise EOError("usage", f"expected {n} values, got {len(values)}")
        return values
    return parse


def _gather(argv: list[str], option: str, n: int) -> list[str]:
    """Join the tokens after ``option`` into one, so values such as -0°07'38.6" are not taken for options."""
    out, i = [], 0
    while i < len(argv):
        if argv[i] == option:
            j = i + 1
            while j < len(argv) and j - i - 1 < n and not argv[j].startswith("--"):
                j += 1
            out.append(option + "=" + _SEP.join(argv[i + 1:j]))
            i = j
        else:
            out.append(argv[i])
            i += 1
    return out


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="eo-reference", description="Verified reference for the exterior orientation of single images.")
    parser.add_argument("--version", action="version", version=f"eo-reference {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("example", help="the paper's worked example, every printed figure: printed | replayed | exact")
    p.add_argument("image", choices=["357"], help="image number (the paper works No. 357)")
    _common(p)

    p = sub.add_parser("solve", help="the whole chain for your own case")
    p.add_argument("kind", choices=["tacheometer"])
    p.add_argument("--input", required=True, type=Path, help="case file (format: DESIGN.md, Case files)")
    _coursework(p)
    _common(p)

    p = sub.add_parser("resect", help="single-image space resection (lecture Q7–Q9)")
    p.add_argument("--input", required=True, type=Path, help="resection case file (format: DESIGN.md, Case files)")
    p.add_argument("--method", choices=["gauss-newton", "separate"], default="gauss-newton")
    _coursework(p, paper_rounding=False)
    _common(p)

    p = sub.add_parser("rotation", help="the matrix for angles, or every angle solution for a matrix")
    p.add_argument("--convention", required=True, help="a registry name (see `eo-reference conventions`)")
    what = p.add_mutually_exclusive_group(required=True)
    what.add_argument("--angles", type=_tokens(3), metavar="A B C", help="three angles")
    what.add_argument("--matrix", type=_tokens(9), metavar="M11 … M33", help="nine entries, by rows")
    p.add_argument("--unit", choices=["dms", "deg", "rad", "gon"], default=None, help="unit of --angles (default deg)")
    p.add_argument("--tolerance", default=None, help="largest |MᵀM − I| accepted for --matrix (default 1e-9)")
    _coursework(p, figure=False, paper_rounding=False)
    _common(p)

    p = sub.add_parser("project", help="collinearity: object → image and image → object on a plane (lecture Q5–Q6)")
    p.add_argument("--input", required=True, type=Path, help="projection case file (docs/coursework.md)")
    _coursework(p, figure=False, paper_rounding=False)
    _common(p)

    p = sub.add_parser("exercise", help="problem sheets with answer keys (docs/coursework.md)")
    p.add_argument("--topic", required=True, help="dms, plane, tacheometer, rotation, collinearity, resection or all")
    p.add_argument("--seed", type=int, required=True)
    p.add_argument("--variants", type=int, default=1)
    p.add_argument("--lang", choices=["ru", "en"], default=None, help="language of the Markdown sheets (default en)")
    p.add_argument("--format", choices=["md", "json"], default="md")
    p.add_argument("--out", type=_folder("--out"), required=True, help="folder for the sheets and keys")
    _common(p, digits=False)

    p = sub.add_parser("check", help="check a student's answers step by step against a key")
    p.add_argument("--key", required=True, type=Path)
    p.add_argument("--answers", required=True, type=Path)
    p.add_argument("--tolerance", action="append", default=[], metavar="KIND=VALUE",
                   help="length=0.0005 (m), angle=0.1 (arc seconds), coef=5e-7, image=0.0005, matrix=5e-7 (the defaults; repeatable)")
    p.add_argument("--lang", choices=["ru", "en"], default="en")
    _common(p, digits=False)

    p = sub.add_parser("conventions", help="list the registry, or identify the convention behind angle→matrix pairs")
    p.add_argument("action", nargs="?", choices=["list", "identify", "profiles"], default="list")
    p.add_argument("--input", type=Path, help="for identify: {\"unit\", \"tolerance\", \"pairs\": [{\"angles\", \"matrix\"}]}")
    _common(p)

    p = sub.add_parser("convert", help="a pose from one software/textbook profile to another, certified")
    from .convert_cli import add_arguments as _convert_arguments
    _convert_arguments(p)
    _common(p)

    p = sub.add_parser("audit", help="every formula printed in the seeds, or your own matrix, held against the derivation")
    p.add_argument("--matrix-expr", help="a 3×3 matrix: rows of numbers, the --angles names, sin and cos of angle sums, pi, + - *, integer powers; / sqrt tan of constants only; e.g. \"[[cos(a), 0, sin(a)], [0, 1, 0], [-sin(a), 0, cos(a)]]\" (read as data, never run; needs the audit extra)")
    p.add_argument("--angles", help="with --matrix-expr: the angle names it uses, e.g. a,w,k")
    p.add_argument("--matrix", type=_tokens(9), metavar="M11 … M33", help="a numeric matrix (with --angle-values): which composition made it")
    p.add_argument("--angle-values", type=_tokens(3), metavar="A B C", help="with --matrix: the three angles it was made from")
    p.add_argument("--unit", choices=["deg", "rad", "gon"], default=None,
                   help="with --matrix: unit the --angle-values are given in (default deg; all are searched)")
    p.add_argument("--tolerance", default=None, help="with --matrix: largest entry deviation of a match (default 1e-9)")
    _common(p, digits=False)

    p = sub.add_parser("golden", help="write or re-check the golden files")
    p.add_argument("action", choices=["generate", "verify"])
    p.add_argument("--family", action="append", help="a family (repeatable; default all)")
    p.add_argument("--tier", choices=["smoke", "ci", "full"], default=None,
                   help="generate: up to this tier (default full); verify: check this tier (default full)")
    p.add_argument("--jobs", type=_count("--jobs", 1, 256), default=1, help="worker processes")
    p.add_argument("--engine", choices=["mpmath", "arb"], default=None,
                   help="verify: recompute with mpmath (default) or certify with Arb balls (python-flint)")
    p.add_argument("--dir", type=Path, default=None, help="golden folder (default: $EO_GOLDEN_DIR, else the installed golden data)")
    p.add_argument("--no-progress", action="store_true")
    _common(p, digits=False)

    p = sub.add_parser("conform", help="judge an implementation against the golden data")
    p.add_argument("--family", required=True, help="a family, families joined by commas, or all (one candidate run for them)")
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--cmd", help="the candidate's command line (reads cases on stdin, writes outputs on stdout)")
    src.add_argument("--outputs", type=Path, help="a file of the candidate's output lines")
    p.add_argument("--tier", choices=["smoke", "ci", "full"], default="ci")
    p.add_argument("--timeout", default="600", help="seconds for the candidate run and the judging together (finite, > 0)")
    p.add_argument("--report", type=Path, help="also write the summary as JSON here")
    p.add_argument("--score", action="store_true", help="also score accuracy per field in ulps (median, p99, max, worst cases)")
    p.add_argument("--dir", type=Path, default=None, help="golden folder")
    _common(p, digits=False)

    p = sub.add_parser("report", help="rewrite REPORT.md from live computation")
    p.add_argument("--output", type=Path, default=Path("REPORT.md"))
    _common(p)
    return parser


@functools.lru_cache(maxsize=1)
def _parser() -> argparse.ArgumentParser:
    """The parser, built once per process (building it costs more than most refusals)."""
    return build_parser()


def _example(args) -> tuple[object, str]:
    from . import paper

    result = paper.compute(args.digits)
    data = {
        "exact": render(result["exact"]["chain"]),
        "paper": render(result["replay"]["chain"]),
        "printed": result["printed"],
        "rigid": render(result["rigid"]),
    }
    return data, _figures_table(result["printed"])


def _figures_table(rows: list[dict]) -> str:
    head = ("ref", "printed", "replayed", "exact", "verdict")
    table = [head] + [tuple(r[k] for k in head) for r in rows]
    widths = [max(len(str(row[i])) for row in table) for i in range(len(head))]
    lines = ["Image No. 357 (paper Tables 1–7): every printed figure, replayed from the printed figures"
             " before it and computed exactly", ""]
    for n, row in enumerate(table):
        lines.append("  ".join(str(c).ljust(w) for c, w in zip(row, widths)).rstrip())
        if n == 0:
            lines.append("  ".join("-" * w for w in widths))
    reproduced = sum(r["verdict"] == "reproduced" for r in rows)
    lines += ["", f"{reproduced} of {len(rows)} printed figures reproduced; the others:", ""]
    lines += [f"- {r['ref']}: {r['explanation']}" for r in rows if r["verdict"] != "reproduced"]
    return "\n".join(lines)


def _solve(args) -> tuple[object, str]:
    from . import casefile, tacheometer
    from .precision import certify

    from .coursework import solve_extras

    case = casefile.tacheometer_case(casefile.read_json(args.input), refuse_conflicts=True)
    exact = render(certify(lambda: tacheometer.solve(case), args.digits))
    warnings = tacheometer.warnings(exact)
    text = _chain_text(exact) + "".join(f"\nwarning: {w['code']}: {w['message']}" for w in warnings)
    return solve_extras(args, case, {"exact": exact, "digits": str(args.digits), "warnings": warnings}, text)


def _chain_text(chain: dict) -> str:
    p = chain["plane"]
    lines = [
        f"plane ({p['method']}): A = {p['A']}", f"  B = {p['B']}", f"  C = {p['C']}", f"  D = {p['D']}",
        f"  largest |residual| = {p['max_abs_residual']}",
    ]
    lines += [f"camera centre {k}_S = {v}" for k, v in chain["camera_centre"].items()]
    lines += [f"nadir {k}_N = {v}" for k, v in chain["nadir"].items()]
    lines += [f"distance S to plane = {chain['distance']}",
              f"increments S→N dX = {chain['increments']['dX']}, dY = {chain['increments']['dY']}",
              f"quarter {chain['quarter']}" + (f" (on axis {chain['axis']})" if chain.get("axis") else "")]
    for key in ("rhumb", "gamma_Y", "gamma_YV", "alpha", "nu", "omega", "kappa"):
        a = chain[key]
        lines.append(f"{key:9s} {a['dms']}   ({a['deg']}°)")
    return "\n".join(lines)


def _report(args) -> tuple[object, str]:
    from .report import write_report

    text = write_report(args.output, args.digits)
    return {"output": str(args.output), "bytes": str(len(text.encode("utf-8")))}, f"wrote {args.output}"


def _refuse(code: str, message: str, want_json: bool, status: int) -> int:
    if want_json:
        print(dumps({"error": {"code": code, "message": message}}))
    else:
        print(f"error: {code}: {message}", file=sys.stderr)
    return status


def _resect(args) -> tuple[object, str]:
    from . import casefile
    from .resection import resect_certified

    from .coursework import resect_extras

    case = casefile.resection_case(casefile.read_json(args.input))
    data = resect_certified(case, args.method, args.digits)
    return resect_extras(args, case, data, _resection_text(data))


def _resection_text(d: dict) -> str:
    lines = [f"space resection, {d['convention']}, method {d['method']}: converged in {d['iterations']} iterations"]
    lines += [f"  {k}_S = {v}" for k, v in d["position"].items()]
    lines += [f"  {k} = {_short_dms(a['deg'])}   ({a['deg']}°)" for k, a in d["angles"].items()]
    if d.get("interior"):
        lines += [f"  {k} = {v}" for k, v in d["interior"].items()]
    sigma0 = _brief(d["sigma0"]) if d["sigma0"] is not None else "undefined"
    lines.append(f"sigma0 = {sigma0} (redundancy {d['redundancy']}); scaled condition number {_brief(d['condition_number'])}")
    if d.get("std"):
        lines.append("std: " + ", ".join(
            f"{k} {_brief(v['value'], 3)} {v['unit']}" + (f" ({_brief(v['arcsec'], 3)}″)" if "arcsec" in v else "")
            for k, v in d["std"].items()))
    lines.append("residuals (vx, vy): " + "; ".join(f"{k}: {_brief(v['vx'], 3)}, {_brief(v['vy'], 3)}" for k, v in d["residuals"].items()))
    if d.get("difference_from_gauss_newton"):
        g = d["difference_from_gauss_newton"]
        lines.append(f"difference from Gauss–Newton: position {_brief(g['position'], 3)}, angles {_brief(g['angles'], 3)} rad")
    if d.get("ambiguous"):
        lines.append(f"AMBIGUOUS: {len(d['solutions'])} poses fit three points exactly:")
        lines += [f"  S = ({_brief(s['position']['X'], 12)}, {_brief(s['position']['Y'], 12)}, {_brief(s['position']['Z'], 12)})"
                  for s in d["solutions"]]
    for w in d.get("warnings", []):
        lines.append(f"warning: {w['code']}: {w['message']}")
    return "\n".join(lines)


def _rotation(args) -> tuple[object, str]:
    from . import rotation
    from .angles import angle_value, parse_angle
    from .numbers import parse_decimal
    from .precision import certify, to_mpf

    conv = rotation.convention(args.convention)
    names = conv["angles"]
    if args.angles is not None:
        angles = [parse_angle(t, args.unit, f"--angles[{i}]") for i, t in enumerate(args.angles)]

        def compute():
            rad = [a.radians() for a in angles]
            return {"angles": {n: angle_value(r) for n, r in zip(names, rad)},
                    "matrix": [list(row) for row in rotation.matrix_from_angles(args.convention, rad)]}
    else:
        entries = [parse_decimal(t, f"--matrix[{i}]") for i, t in enumerate(args.matrix)]
        tolerance = parse_decimal(args.tolerance, "--tolerance")
        rotation.check_tolerance(tolerance, "--tolerance")

        def compute():
            M = [[to_mpf(entries[3 * i + j]) for j in range(3)] for i in range(3)]
            R, defect = rotation.nearest_rotation(M, to_mpf(tolerance))
            sol = rotation.angles_from_matrix(args.convention, R)
            solutions = [{n: angle_value(a) for n, a in zip(names, s)} for s in sol.solutions]
            naive = rotation.angles_naive(args.convention, M)
            return {"angles": solutions[0], "solutions": solutions, "gimbal_lock": sol.gimbal_lock,
                    "matrix": [list(row) for row in R], "orthogonality_defect": defect,
                    "method": "nearest rotation (polar factor of the SVD), then atan2",
                    "naive": None if naive is None else {n: angle_value(a) for n, a in zip(names, naive)},
                    "naive_method": "per-element formulas on the matrix as given (asin/acos of one entry, atan2 of raw entries)"}
    from .coursework import rotation_extras

    result = render(certify(compute, args.digits))
    data = {"convention": args.convention, "maps": conv["maps"], **result}
    lines = [f"{args.convention} ({conv['maps']}; {conv['description']})", ""]
    lines += ["matrix (by rows):"] + ["  " + "  ".join(v[:22].ljust(22) for v in row) for row in result["matrix"]]
    for i, sol in enumerate(result.get("solutions", [result["angles"]])):
        label = "angles" if "solutions" not in result else f"solution {i + 1}"
        lines.append(f"{label}: " + ", ".join(f"{n} = {_short_dms(sol[n]['deg'])}" for n in names))
    if result.get("gimbal_lock"):
        lines.append(f"gimbal lock: only {result['gimbal_lock']} is determined (reported with {names[2]} = 0)")
    if "orthogonality_defect" in result:
        lines.append(f"(solutions above: {result['method']}; orthogonality defect max |MᵀM − I| = {result['orthogonality_defect']})")
        lines.append(f"naive, {result['naive_method']}: " + (", ".join(f"{n} = {_short_dms(result['naive'][n]['deg'])}" for n in names)
                                                              if result["naive"] else "none (the entry exceeds 1)"))
    return rotation_extras(args, data, "\n".join(lines))


def _conventions(args) -> tuple[object, str]:
    from . import rotation

    if args.action == "profiles":
        from .convert_cli import list_profiles
        return list_profiles()
    if args.action == "list":
        data = [{"name": n, **{k: v for k, v in c.items() if k not in ("extraction", "matrix_function")}}
                for n, c in rotation.REGISTRY.items()]
        text = "\n".join(f"{d['name']:22s} {', '.join(d['angles']):20s} {d['maps']:16s} {d['description']}" for d in data)
        return data, text
    return _identify(args)


def _identify(args) -> tuple[object, str]:
    from .audit_cli import render_identification
    from .identify import identify_file

    if args.input is None:
        raise EOError("usage", "conventions identify needs --input FILE")
    out = identify_file(args.input, args.digits)
    return out, render_identification(out)


def _convert(args) -> tuple[object, str]:
    from .convert_cli import run
    return run(args)


def _audit(args) -> tuple[object, str]:
    from .audit import counts, entries

    if args.matrix_expr is not None or args.matrix is not None:
        from .audit_cli import run
        return run(args)
    data = entries()
    lines = [f"{e['ref']:34s} {e['verdict'] + ('' if e.get('basis', 'computed') == 'computed' else ' (reader)'):42s} "
             f"{e['correction']}" for e in data]
    lines += ["", ", ".join(f"{v}: {n}" for v, n in counts().items())]
    return data, "\n".join(lines)


#: what each golden action imports beyond the core, and the extra that brings it (pyproject.toml)
_GOLDEN_NEEDS = {"generate": (("sympy", "flint"), "golden")}


def _require(modules: tuple[str, ...], extra: str, what: str) -> None:
    """``missing-extra`` before any work when one of ``modules`` is not installed."""
    import importlib.util

    missing = [m for m in modules if importlib.util.find_spec(m) is None]
    if missing:
        names = " and ".join("python-flint" if m == "flint" else m for m in missing)
        raise EOError("missing-extra", f"{what} needs {names}: pip install 'eo-reference[{extra}]'")


def _golden_families(given: list[str] | None) -> list[str] | None:
    """``--family`` as conform reads it (a name, names joined by commas, or all), repeatable; None: all."""
    from .conform import family_names

    return None if not given or "all" in given else family_names(",".join(given))


def _golden(args) -> tuple[object, str]:
    from .golden import generate, verify

    families = _golden_families(args.family)
    progress = not args.no_progress and sys.stderr.isatty()   # a bar only on a terminal
    if args.action == "generate":
        _require(*_GOLDEN_NEEDS["generate"], "golden generate")
        manifest = generate.generate(families, args.tier or "full", args.jobs, args.dir, progress)
        text = "\n".join(f"{k}: {v['cases']} ({v['bytes']} bytes)" for k, v in manifest["files"].items())
        return manifest, text
    try:
        counts = verify.verify(families, args.tier or "full", args.jobs, args.dir, progress, args.engine)
    except verify.VerifyError as exc:
        raise EOError("golden-altered", exc.message) from None
    total = sum(counts.values())
    notes = verify.toolchain_differences(args.dir)
    text = "\n".join(f"{k}: {n} cases verified" for k, n in counts.items())
    if len(counts) > 1:
        text += f"\n{total} cases verified"
    text += "".join(f"\nnote: {n} (values re-verify; regenerated bytes may differ)" for n in notes)
    return {"verified": counts, "cases": total, "toolchain_differences": notes}, text


class _Exit(Exception):
    def __init__(self, status: int, data, text):
        self.status, self.data, self.text = status, data, text


def _conform(args) -> tuple[object, str]:
    from . import conform
    from .output import check_output_path, write_atomic

    read = conform.report_inputs(args.outputs, args.dir, args.cmd) if args.report else []
    if args.report:   # checked before anything runs: never onto an input, never into a missing folder
        check_output_path(args.report, read)
    try:
        summary = conform.conform(args.family, args.tier, args.cmd, args.outputs, args.timeout, args.dir, score=args.score)
    except conform.ConformError as exc:
        summary = {"family": args.family, "cases": 0, "passed": 0, "failed": 1, "fields": {}, "failures": [],
                   "run_error": str(exc)}
        text = f"conformance, family {args.family}: FAILED: {exc}\n0 passed, 1 failed"
    else:
        text = conform.summary_text(summary)
        if "score" in summary:
            from .score import score_text
            text += "\n\n" + score_text(summary["score"])
    if args.report:
        write_atomic(args.report, dumps(summary) + "\n", inputs=read)
    status = 0 if summary["failed"] == 0 and summary["cases"] > 0 else 1
    raise _Exit(status, summary, text)


def _project(args):
    from .project import command

    return command(args)


def _exercise(args):
    from .exercise import command

    return command(args)


def _check(args):
    from .check import command

    return command(args)


COMMANDS = {"project": _project, "exercise": _exercise, "check": _check, "golden": _golden, "conform": _conform, "example": _example,
            "solve": _solve, "report": _report, "rotation": _rotation, "resect": _resect, "conventions": _conventions, "audit": _audit,
            "convert": _convert}


#: optional dependencies -> the pip extra that brings them (pyproject.toml)
OPTIONAL = {"sympy": "audit", "numpy": "candidate", "matplotlib": "figures",
            "flint": "arb", "scipy": "peers", "cv2": "peers", "transforms3d": "peers"}


#: DESIGN.md "Command line": no command accepts an option it does not use.  Each rule is
#: (command, "the options go unused here" on the parsed arguments, the options' dests, why);
#: the options of a rule default to None so that one given is told from one left out.
_UNUSED = (
    ("rotation", lambda a: a.matrix is None, ("tolerance",), "--tolerance applies to --matrix"),
    ("rotation", lambda a: a.matrix is not None, ("unit",), "--unit is the unit of --angles"),
    ("conventions", lambda a: a.action != "identify", ("digits", "input"), "--digits and --input belong to identify"),
    ("audit", lambda a: a.matrix is None, ("tolerance", "unit", "angle_values"),
     "--tolerance, --unit and --angle-values go with --matrix"),
    ("audit", lambda a: a.matrix_expr is None, ("angles",), "--angles goes with --matrix-expr"),
    ("golden", lambda a: a.action == "generate", ("engine",), "--engine applies to golden verify"),
    ("exercise", lambda a: a.format == "json", ("lang",), "--lang is the language of the Markdown sheets"),
)

#: (command, dest) -> the default of an option that defaults to None for :data:`_UNUSED`
_DEFAULTS = {("rotation", "tolerance"): "1e-9", ("rotation", "unit"): "deg", ("audit", "tolerance"): "1e-9",
             ("audit", "unit"): "deg", ("golden", "engine"): "mpmath", ("exercise", "lang"): "en"}


def _refuse_unused(args) -> None:
    """Refuse (``usage``) an option its command does not use here; then fill the defaults."""
    for command, unused, dests, why in _UNUSED:
        if args.command != command or not unused(args):
            continue
        given = ["--" + d.replace("_", "-") for d in dests if getattr(args, d, None) is not None]
        if given:
            what = f"{command} {args.action}" if hasattr(args, "action") else command
            raise EOError("usage", f"{what} does not use {', '.join(given)} ({why})")
    for (command, dest), value in _DEFAULTS.items():
        if args.command == command and getattr(args, dest) is None:
            setattr(args, dest, value)
    if getattr(args, "digits", 0) is None:
        args.digits = DEFAULT_DIGITS


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    want_json = "--json" in argv
    try:
        return _run(argv, want_json)
    except BrokenPipeError:   # the reader went away (`| head`): end quietly, as Unix tools do
        try:
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        except OSError:
            pass
        return 141


def _run(argv: list[str], want_json: bool) -> int:
    try:
        args = _parser().parse_args(_gather(_gather(_gather(argv, "--angles", 3), "--matrix", 9), "--angle-values", 3))
        _refuse_unused(args)
        if getattr(args, "figure", None) is not None:   # before the computation, not after it
            _require(("matplotlib",), "figures", "--figure")
            from .output import check_output_path
            check_output_path(args.figure, [getattr(args, "input", None)])   # never over the case file it reads
        data, text = COMMANDS[args.command](args)
    except _Exit as done:
        _emit(dumps(done.data) if args.json else done.text)
        return done.status
    except EOError as exc:
        return _refuse(exc.code, exc.message, want_json, 2)
    except BrokenPipeError:
        raise
    except ModuleNotFoundError as exc:
        extra = OPTIONAL.get((exc.name or "").split(".")[0])
        if extra is None:
            raise
        return _refuse("missing-extra", f"this command needs {exc.name}: pip install 'eo-reference[{extra}]'", want_json, 2)
    except Exception as exc:  # a bug, not bad input: still one line, and a distinct status
        if os.environ.get("EO_DEBUG") == "1":
            traceback.print_exc()
        what = f"{type(exc).__name__}: {exc}" if str(exc) else f"{type(exc).__name__} (an exception without a message)"
        return _refuse("internal", f"{what} (please report this case; EO_DEBUG=1 shows where)", want_json, 3)
    _emit(dumps(data) if args.json else text)
    return 0


def _emit(text: str) -> None:
    sys.stdout.write(text + "\n")
    sys.stdout.flush()   # a closed pipe shows here, inside main's BrokenPipeError handler
