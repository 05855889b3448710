"""The ``eo-reference`` command line (DESIGN.md "Command line").

Every subcommand accepts ``--json`` (machine output, every number a decimal string) and
``--digits N`` (working precision in significant decimal digits; results are certified by a
second run at 2N).  A refusal prints ``error: <code>: <message>`` on stderr — or
``{"error": {"code", "message"}}`` on stdout with ``--json`` — and exits with status 2.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Sequence

from . import __version__
from .errors import EOError
from .output import dumps, render
from .precision import DEFAULT_DIGITS


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # argparse's exit(2) with usage text becomes our error line
        raise EOError("usage", message)


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--json", action="store_true", help="machine output (JSON, numbers as decimal strings)")
    p.add_argument("--digits", type=int, default=DEFAULT_DIGITS,
                   help=f"working precision, significant decimal digits (default {DEFAULT_DIGITS}); certified at twice this")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="eo-reference", description="Verified reference for the exterior orientation of single images.")
    parser.add_argument("--version", action="version", version=f"eo-reference {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("example", help="the paper's worked example, every printed figure: printed | replayed | exact")
    p.add_argument("image", choices=["357"], help="image number (the paper works No. 357)")
    _common(p)

    p = sub.add_parser("solve", help="the whole chain for your own case")
    p.add_argument("kind", choices=["tacheometer"])
    p.add_argument("--input", required=True, type=Path, help="case file (DESIGN.md format)")
    _common(p)

    p = sub.add_parser("report", help="rewrite REPORT.md from live computation")
    p.add_argument("--output", type=Path, default=Path("REPORT.md"))
    _common(p)
    return parser


def _example(args) -> tuple[object, str]:
    from . import paper

    result = paper.compute(args.digits)
    data = {
        "exact": render(result["exact"]["chain"]),
        "paper": render(result["replay"]["chain"]),
        "printed": result["printed"],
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

    case = casefile.tacheometer_case(casefile.read_json(args.input))
    exact = render(certify(lambda: tacheometer.solve(case), args.digits))
    return {"exact": exact, "digits": str(args.digits)}, _chain_text(exact)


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


COMMANDS = {"example": _example, "solve": _solve, "report": _report}


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    want_json = "--json" in argv
    try:
        args = build_parser().parse_args(argv)
        data, text = COMMANDS[args.command](args)
    except EOError as exc:
        return _refuse(exc.code, exc.message, want_json, 2)
    except Exception as exc:  # a bug, not bad input: still one line, and a distinct status
        return _refuse("internal", f"{type(exc).__name__}: {exc} (please report this case)", want_json, 3)
    print(dumps(data) if args.json else text)
    return 0
