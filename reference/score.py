"""``eo-reference conform --score``: how close a candidate is, not only whether it is inside the tolerance.

For every numeric field of every case that expects a value, the candidate's error is measured in
ulps of the correctly rounded binary64 value of the expected result:

    ulps = |got − rn(expected)| / ulp(rn(expected))

(angles of unit ``angle`` on the circle), so a float64 answer that is the correctly rounded
value scores 0 and one that is a neighbour scores 1.  Per field the score gives the number of
cases scored, the median, the 99th percentile (nearest rank) and the maximum, and the ids of
the worst cases.  A case whose expected value is exactly 0 has no ulp of its own; it is counted
under ``zero_cases`` with its largest absolute error, not in the ulp statistics.  Cases whose
answer is an error, or is missing or not a number, are counted under ``unscored`` (the pass/fail
judgement reports them).
"""

from __future__ import annotations

from fractions import Fraction

from .errors import EOError
from .golden import binary64
from .golden.families import UNITS, distance
from .numbers import loads_exact, parse_decimal

WORST = 3


def _value(x) -> Fraction:
    from .conform import _value as conform_value     # one reading of outputs (decimal text, JSON number, hex)
    return conform_value(x)


def _rank(values: list[Fraction], q: Fraction) -> Fraction:
    """The nearest-rank q-quantile of sorted values."""
    k = max(1, -(-q * len(values) // 1))       # ceil(q·n)
    return values[int(k) - 1]


def _text(q: Fraction) -> str:
    if q == 0:
        return "0"
    if q >= 1000 or q.denominator == 1:
        return str(round(q)) if q < 10**15 else _sig3(q)
    return _sig3(q)


def _sig3(q: Fraction) -> str:
    """Three significant digits, in exponent form where %.3g would use it (exact: through mpmath)."""
    import mpmath

    from .precision import to_mpf, working_precision
    with working_precision(20):
        return mpmath.nstr(to_mpf(q), 3, min_fixed=-4, max_fixed=3)


def score(family: str, cases: list[dict], output_text: str) -> dict:
    """Per-field ulp statistics of the candidate's answers (see the module doc)."""
    answers = {}
    for line in output_text.splitlines():
        if line.strip():
            obj = loads_exact(line)
            if isinstance(obj, dict) and "id" in obj:
                answers[obj["id"]] = obj
    units = UNITS[family]
    per: dict[str, dict] = {}
    for case in cases:
        if case["expected_error"] is not None:
            continue
        outputs = (answers.get(case["id"]) or {}).get("outputs")
        for field, text in case["expected"].items():
            if units[field] == "text":
                continue
            stat = per.setdefault(field, {"unit": units[field], "errors": [], "zero_cases": 0, "zero_max_abs": Fraction(0),
                                          "unscored": 0})
            try:
                got = _value(outputs[field])
            except (TypeError, KeyError, ValueError, ZeroDivisionError, EOError):     # no answer, or not a number
                stat["unscored"] += 1
                continue
            nearest = binary64.nearest(parse_decimal(text))
            err = distance(units[field], got, nearest)
            if nearest == 0:
                stat["zero_cases"] += 1
                stat["zero_max_abs"] = max(stat["zero_max_abs"], err)
                continue
            stat["errors"].append((err / binary64.ulp(nearest), case["id"]))
    fields = {}
    for field, stat in per.items():
        errs = sorted(stat["errors"], key=lambda e: e[0])
        values = [e[0] for e in errs]
        row = {"unit": stat["unit"], "scored": len(values), "zero_cases": stat["zero_cases"], "unscored": stat["unscored"]}
        if values:
            row.update(median_ulps=_text(_rank(values, Fraction(1, 2))), p99_ulps=_text(_rank(values, Fraction(99, 100))),
                       max_ulps=_text(values[-1]), worst=[cid for _, cid in reversed(errs[-WORST:])])
        else:
            row.update(median_ulps=None, p99_ulps=None, max_ulps=None, worst=[])
        if stat["zero_cases"]:
            row["zero_max_abs_error"] = _text(stat["zero_max_abs"])
        fields[field] = row
    return {"family": family, "metric": "ulps of the correctly rounded binary64 expected value", "fields": fields}


def score_text(s: dict) -> str:
    lines = [f"accuracy, family {s['family']} ({s['metric']}):",
             f"{'field':22s} {'scored':>6s} {'median':>8s} {'p99':>10s} {'max':>12s}  worst cases"]
    for k, v in s["fields"].items():
        med, p99, mx = (v[x] if v[x] is not None else "-" for x in ("median_ulps", "p99_ulps", "max_ulps"))
        extra = f"  (+{v['zero_cases']} zero-valued, max abs error {v['zero_max_abs_error']})" if v["zero_cases"] else ""
        lines.append(f"{k:22s} {v['scored']:6d} {med:>8s} {p99:>10s} {mx:>12s}  {', '.join(v['worst'])}{extra}")
    return "\n".join(lines)


def score_markdown(results: list[tuple[str, dict]]) -> str:
    """A Markdown table of (candidate, score) pairs for REPORT.md: one row per candidate, family and field."""
    rows = ["| candidate | family | field | scored | median ulps | p99 ulps | max ulps | worst case |", "|---|---|---|---|---|---|---|---|"]
    for candidate, s in results:
        for field, v in s["fields"].items():
            rows.append(f"| {candidate} | {s['family']} | {field} | {v['scored']} | {v['median_ulps'] or '—'} | "
                        f"{v['p99_ulps'] or '—'} | {v['max_ulps'] or '—'} | {(v['worst'] or ['—'])[0]} |")
    return "\n".join(rows)
