"""The golden families' names and field units, without the oracle.

:mod:`eo_reference.golden.families` (the oracle of every family: rotation, resection, plane …)
costs ~0.1–0.2 s to import; the conformance runner and the manifest need only the names below,
so they import this module.  ``families`` takes its ``UNITS`` from here and checks at import that
the two names lists taken from elsewhere — the Jacobian's parameters (derivations, via
``_generated.collinearity``) and the convert family's fields (``convert_family.UNITS``) — are the
ones spelled here (tests/test_golden_names.py checks the same).

Units: ``deg`` degrees; ``angle`` degrees compared on the circle (mod 360); ``m`` object length
unit; ``image`` image length unit; ``1`` dimensionless; ``mixed`` a Jacobian entry; ``text``.
"""

from __future__ import annotations

#: every family, in the order the runner and the generator walk them
FAMILY_NAMES = ("dms", "direction", "plane", "nadir", "tacheometer", "rotation", "collinearity", "jacobian",
                "resection", "separate", "convert")

#: the Jacobian's parameters, in the derivation's order (= ``_generated.collinearity.PARAMETERS``)
JACOBIAN_PARAMETERS = ("X_S", "Y_S", "Z_S", "angle1", "angle2", "angle3", "f", "x0", "y0", "X", "Y", "Z")

#: the convert family's fields (= ``convert_family.UNITS``)
CONVERT_UNITS = {**{f"m{i}{j}": "1" for i in (1, 2, 3) for j in (1, 2, 3)}, "p1": "m", "p2": "m", "p3": "m",
                 "angle1": "angle", "angle2": "angle", "angle3": "angle", "gimbal": "text",
                 "r1": "1", "r2": "1", "r3": "1", "q1": "1", "q2": "1", "q3": "1", "q4": "1"}

_ANGLES = ("alpha", "omega", "phi", "kappa")   # a tuple: the schema files must not depend on hash order
UNITS: dict[str, dict[str, str]] = {
    "dms": {"deg": "deg", "dms": "text"},
    "direction": {"rhumb": "deg", "direction": "angle", "quarter": "text", "axis": "text"},
    "plane": {"A": "1", "B": "1", "C": "1", "D": "m", "max_abs_residual": "m"},
    "nadir": {"distance": "m", "X": "m", "Y": "m", "Z": "m"},
    "tacheometer": {**{f"{k}_S": "m" for k in "XYZ"}, **{f"{k}_N": "m" for k in "XYZ"}, "distance": "m",
                    "rhumb": "deg", "gamma_Y": "angle", "gamma_YV": "angle", "alpha": "angle", "nu": "deg",
                    "omega": "deg", "kappa": "deg", "quarter": "text"},
    "rotation": {**{f"m{i}{j}": "1" for i in (1, 2, 3) for j in (1, 2, 3)},
                 "angle1": "angle", "angle2": "angle", "angle3": "angle", "gimbal": "text"},
    "collinearity": {"x": "image", "y": "image", "X": "m", "Y": "m", "Z": "m"},
    "jacobian": {f"d{c}_d{p}": "mixed" for c in "xy" for p in JACOBIAN_PARAMETERS},
    "resection": {"X_S": "m", "Y_S": "m", "Z_S": "m", **{a: "angle" for a in _ANGLES}, "sigma0": "image"},
    "separate": {"X_S": "m", "Y_S": "m", "Z_S": "m", **{a: "angle" for a in _ANGLES}, "sigma0": "image"},
    "convert": CONVERT_UNITS,
}
