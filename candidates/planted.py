"""Planted candidates: copies of the numpy float64 candidate with one known bug each (the runner must catch them).

One registry, read by the tests (tests/test_golden.py, tests/test_golden_mix.py), by
``python -m benchmarks.conformance`` (which runs them and records what the runner caught) and
so by REPORT.md, which states their number and labels from that run, never from typed text.

* :data:`BUGS` — ``label → (family, edits, field)``: a semantic bug, caught when the runner fails
  cases of ``family`` and names ``field`` among the failing fields.
* :data:`PRECISION` — ``label → edits``: a candidate whose arithmetic is only approximately
  float64 (float32 inputs and outputs, a 1e-12 relative error); it must fail ≥ 95 % of the
  generic cases of every family (issue 10's proof that the distribution catches them).

An edit is ``(path under candidates/, old text, new text)``; ``old`` must occur exactly once.
"""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

_FAMILIES = "numpy_f64/families.py"
_PROTOCOL = "protocol.py"

BUGS: dict[str, tuple[str, list[tuple[str, str, str]], str]] = {
    "transposed matrix": ("rotation", [(_FAMILIES, 'return {f"m{i + 1}{j + 1}": M[i, j] for i in range(3) for j in range(3)}',
                                        'return {f"m{i + 1}{j + 1}": M[j, i] for i in range(3) for j in range(3)}')], "m12"),
    "flipped sign of one angle": ("rotation", [(_FAMILIES, 'M = matrix_of(name, [_rad(a) for a in inp["angles"]])',
                                                'M = matrix_of(name, [(-1 if k == 1 else 1) * _rad(a) for k, a in enumerate(inp["angles"])])')],
                                  "m11"),
    "intrinsic/extrinsic swap": ("rotation", [(_FAMILIES, 'fn = getattr(ROT, REG[name]["matrix_function"])',
                                               'fn = getattr(ROT, REG[({"s": "r", "r": "s"}[name[0]] + name[1:]) if len(name) == 4 '
                                               'else name]["matrix_function"])')], "m12"),
    "degrees read as radians": ("collinearity", [(_FAMILIES, "return np.radians(_f(deg))", "return _f(deg)")], "x"),
    "atan for atan2": ("rotation", [(_FAMILIES, 'return (np.arctan2(s1, c1), t2, np.arctan2(s3, c3)), ""',
                                     'return (np.arctan(s1 / c1), t2, np.arctan(s3 / c3)), ""')], "angle1"),
    "wrong quarter": ("direction", [(_FAMILIES, 'return r, "III", 180.0 + r, None', 'return r, "III", 180.0 - r, None')],
                      "direction"),
    "−f for +f": ("collinearity", [(_FAMILIES, 'x, y = getattr(COL, f"image_from_object_{n}")(*S, *ang, f, x0, y0,',
                                    'x, y = getattr(COL, f"image_from_object_{n}")(*S, *ang, -f, x0, y0,')], "x"),
}

PRECISION: dict[str, list[tuple[str, str, str]]] = {
    "float32": [(_FAMILIES, "def _f(text) -> float:\n    return float(text)",
                 "def _f(text) -> float:\n    return float(np.float32(float(text)))"),
                (_PROTOCOL, "return v if isinstance(v, str) else float(v).hex()",
                 "return v if isinstance(v, str) else float(np.float32(v)).hex()")],
    "relative-1e-12": [(_PROTOCOL, "return v if isinstance(v, str) else float(v).hex()",
                        "return v if isinstance(v, str) else (float(v) * (1 + 1e-12)).hex()")],
}

#: the share of generic cases a precision candidate must fail in every family
GENERIC_FAIL_SHARE = 0.95


def edits_of(label: str) -> list[tuple[str, str, str]]:
    return BUGS[label][1] if label in BUGS else PRECISION[label]


def plant(label: str, dest: Path) -> Path:
    """Copy candidates/ into ``dest``/candidates with the edits of ``label``; the folder to run it from
    (``command()`` there runs the planted copy: ``python -m candidates.numpy_f64``)."""
    src = Path(__file__).resolve().parent
    shutil.copytree(src, dest / "candidates", ignore=shutil.ignore_patterns("__pycache__"))
    for rel, old, new in edits_of(label):
        path = dest / "candidates" / rel
        text = path.read_text(encoding="utf-8")
        if text.count(old) != 1:
            raise ValueError(f"planted candidate {label!r}: the text to replace occurs {text.count(old)} times in {rel}")
        path.write_text(text.replace(old, new), encoding="utf-8")
    return dest


def command() -> str:
    """The command that runs a planted copy, from the folder :func:`plant` returned (relative imports)."""
    return f"{sys.executable} -m candidates.numpy_f64"
