"""The candidate side of the conformance protocol: case lines on stdin, one answer line each on stdout.

``serve(families)`` answers each ``{"id", "family", "inputs"}`` line with ``{"id", "outputs"}``
(floats in ``float.hex`` spelling, text as is) or ``{"id", "error": code}``.
"""

from __future__ import annotations

import json
import sys
from typing import Callable

import numpy as np


class Refusal(Exception):
    """A candidate's refusal with a stable error code."""

    def __init__(self, code: str):
        super().__init__(code)
        self.code = code


def _out(v):
    return v if isinstance(v, str) else float(v).hex()


def answer(families: dict[str, Callable[[dict], dict]], case: dict) -> dict:
    fn = families.get(case["family"])
    if fn is None:
        return {"id": case["id"], "error": "unsupported-family"}
    try:
        with np.errstate(all="raise"):
            outputs = fn(case["inputs"])
    except Refusal as r:
        return {"id": case["id"], "error": r.code}
    except (FloatingPointError, ZeroDivisionError, np.linalg.LinAlgError):
        return {"id": case["id"], "error": "degenerate-geometry"}
    except Exception as exc:  # a peer library raising: answer this case, keep serving the others
        return {"id": case["id"], "error": f"exception:{type(exc).__name__}"}
    return _reply(case, outputs)


def _reply(case: dict, result) -> dict:
    if isinstance(result, Refusal):
        return {"id": case["id"], "error": result.code}
    return {"id": case["id"], "outputs": {k: _out(v) for k, v in result.items()}}


def serve(families: dict[str, Callable[[dict], dict]],
          batch: dict[str, Callable[[list[dict]], list]] | None = None) -> int:
    """Answer every case line of stdin.  Without ``batch`` each line is answered as it comes; with it,
    stdin is read whole, the cases of a family in ``batch`` are answered by one call on all their inputs
    (a list of output dicts or :class:`Refusal`, in order), the others one by one, in input order."""
    if not batch:
        for line in sys.stdin:
            if line.strip():
                sys.stdout.write(json.dumps(answer(families, json.loads(line)), ensure_ascii=False) + "\n")
        return 0
    cases = [json.loads(line) for line in sys.stdin if line.strip()]
    replies: list = [None] * len(cases)
    for family, fn in batch.items():
        ks = [k for k, c in enumerate(cases) if c["family"] == family]
        if ks:
            with np.errstate(all="ignore"):
                results = fn([cases[k]["inputs"] for k in ks])
            for k, r in zip(ks, results):
                replies[k] = _reply(cases[k], r)
    for k, c in enumerate(cases):
        if replies[k] is None:
            replies[k] = answer(families, c)
    sys.stdout.write("".join(json.dumps(r, ensure_ascii=False) + "\n" for r in replies))
    return 0
