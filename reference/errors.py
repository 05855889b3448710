"""Stable error codes of eo-reference.

Every refusal of the oracle is an :class:`EOError` carrying a code from :data:`CODES`.
The command line prints ``error: <code>: <message>`` on stderr (or a JSON object with
``--json``) and exits with status 2; the codes are part of the public contract and are
never renamed.
"""

from __future__ import annotations

#: code -> one-line meaning; the contract users match on.
CODES = {
    "dms-syntax": "angle text does not parse, or minutes/seconds are 60 or more",
    "number-syntax": "a number is not a decimal string (ASCII digits only)",
    "too-large": "an input exceeds a stated limit (file bytes, number length, exponent, nesting, points): docs/limits.md",
    "unreadable": "an input file cannot be read: missing, a folder, or not permitted",
    "bad-encoding": "an input file is not UTF-8 (or UTF-16 with its byte-order mark)",
    "bad-json": "an input is not JSON (RFC 8259: no NaN, comments or trailing commas)",
    "duplicate-key": "a JSON object names the same key twice",
    "too-few-points": "fewer points than the unknowns need",
    "degenerate-plane": "control points coincide or are collinear: no unique plane",
    "camera-on-plane": "the camera centre lies on the facade plane: no nadir direction",
    "undefined-direction": "a direction with no horizontal component has no rhumb",
    "out-of-range": "a value lies outside its domain",
    "bad-case": "a case file is malformed",
    "unknown-convention": "the convention is not in the registry",
    "not-rotation": "a matrix is not a rotation within the tolerance (or is improper)",
    "degenerate-geometry": "control points that determine no pose: coincident, collinear, or behind the camera",
    "not-converged": "an iteration did not converge within its cap",
    "golden-altered": "a golden file, case or digit differs from its manifest, schema or the oracle",
    "golden-missing": "a golden file or the manifest is not where it should be (not installed, deleted, moved)",
    "example-missing": "a shipped worked example is not installed",
    "report-needs-checkout": "REPORT.md is rewritten only in a source checkout, from its benchmark results",
    "uncertified": "fewer digits than required survive the two-precision comparison",
    "usage": "the command line is misused",
    "output-path": "an output path cannot be written: missing folder, a folder, or one of the command's inputs",
    "internal": "a defect of eo-reference itself (exit status 3, not 2): please report the case",
}


class EOError(Exception):
    """A refusal with a stable code (see :data:`CODES`) and a human message."""

    def __init__(self, code: str, message: str):
        if code not in CODES:
            raise ValueError(f"unknown error code {code!r}")
        super().__init__(f"{code}: {message}")
        self.code = code
        self.message = message
