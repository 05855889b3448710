"""The conformance protocol: case lines on stdin, one answer line each on stdout."""

from __future__ import annotations

import json
import sys

import numpy as np

from .families import FAMILIES, Refusal


def _out(v):
    if isinstance(v, str):
        return v
    return float(v).hex()


def answer(case: dict) -> dict:
    try:
        with np.errstate(all="raise"):
            outputs = FAMILIES[case["family"]](case["inputs"])
    except Refusal as r:
        return {"id": case["id"], "error": r.code}
    except (FloatingPointError, ZeroDivisionError, np.linalg.LinAlgError):
        return {"id": case["id"], "error": "degenerate-geometry"}
    return {"id": case["id"], "outputs": {k: _out(v) for k, v in outputs.items()}}


def main() -> int:
    for line in sys.stdin:
        if line.strip():
            sys.stdout.write(json.dumps(answer(json.loads(line)), ensure_ascii=False) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
