"""Command-line glue of ``eo-reference audit --matrix-expr`` and ``audit --matrix --angle-values``."""

from __future__ import annotations

from .errors import EOError


def run(args):
    if args.matrix_expr is not None:
        if args.matrix is not None or args.angle_values is not None:
            raise EOError("usage", "--matrix-expr goes with --angles; --matrix goes with --angle-values")
        if not args.angles:
            raise EOError("usage", "--matrix-expr needs --angles NAMES (e.g. a,w,k)")
        from .audit_expr import audit_matrix_expr, render_text

        result = audit_matrix_expr(args.matrix_expr, args.angles)
        return result, render_text(result)
    if args.angle_values is None:
        raise EOError("usage", "--matrix needs --angle-values A B C (the angles it was made from)")
    from . import rotation
    from .angles import check_turns
    from .identify import identify
    from .numbers import parse_decimal

    tol = parse_decimal(args.tolerance, "--tolerance")
    rotation.check_tolerance(tol, "--tolerance")   # [0, 1), as rotation --tolerance and identify's tolerance
    for k, text in enumerate(args.angle_values):   # 1,000 turns, as every angle read (docs/limits.md)
        check_turns(parse_decimal(text, f"--angle-values[{k}]"), args.unit or "deg", text, f"--angle-values[{k}]")
    pair = {"angles": list(args.angle_values), "matrix": [args.matrix[0:3], args.matrix[3:6], args.matrix[6:9]]}
    result = identify([pair], tol, args.unit)
    return result, render_identification(result)


def render_identification(r: dict) -> str:
    lines = [f"tolerance {r['tolerance']}; {r['pairs']} pair(s)"]
    if r["explanations"]:
        lines.append(f"{len(r['explanations'])} exact explanation(s), simplest first:")
        lines += [f"  {e['composition']}  (residual {e['residual']})" for e in r["explanations"]]
    else:
        lines.append("no composition explains the pairs within the tolerance; nearest:")
        lines += [f"  {n['composition']}: would match at tolerance {n['tolerance_needed']}" for n in r["nearest"]]
    for i, f in enumerate(r["flags"]):
        if f:
            lines.append(f"pair {i}: {', '.join(f)} (cannot discriminate)")
    if len(r["discriminating_pairs"]) < r["pairs"]:
        lines.append(f"discriminating pairs: {len(r['discriminating_pairs'])} of {r['pairs']} "
                     f"({', '.join(map(str, r['discriminating_pairs'])) or 'none'}); add a pair with angles of several "
                     "degrees, its middle angle away from the poles, to tell the explanations apart")
    return "\n".join(lines)
