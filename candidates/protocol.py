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
    return {"id": case["id"], "outputs": {k: _out(v) for k, v in outputs.items()}}


def serve(families: dict[str, Callable[[dict], dict]]) -> int:
    for line in sys.stdin:
        if line.strip():
            sys.stdout.write(json.dumps(answer(families, json.loads(line)), ensure_ascii=False) + "\n")
    return 0
