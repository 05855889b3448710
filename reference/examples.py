"""The worked resection example: the pose it was made from, and how its image coordinates are made.

``examples/resection-aerial.json`` is ``aerial_case()`` written out (a test checks it); REPORT.md
and the benchmarks take the pose from here, so it is stated once.
"""

from __future__ import annotations

from fractions import Fraction

import mpmath
from mpmath import mp

from ._generated import collinearity as gen
from .precision import working_precision

#: the pose of the example: lecture-first-system, metres and degrees, f in mm
CONVENTION = "lecture-first-system"
CENTRE = (Fraction(1000), Fraction(2000), Fraction(1500))
ANGLES_DEG = (Fraction(2), Fraction(-3, 2), Fraction(100))
FOCAL_TEXT = "153.24"
FOCAL = Fraction(FOCAL_TEXT)
POINTS = (("1", (1500, 2300, 100)), ("2", (600, 2500, 60)), ("3", (1100, 1400, 90)), ("4", (1400, 1700, 20)),
          ("5", (700, 1600, 120)), ("6", (1050, 2650, 40)))
IMAGE_DIGITS = 12     # significant digits the image coordinates are rounded to


def image(point, digits: int = 60):
    """Error-free image coordinates (x, y) of an object point under the example's pose."""
    with working_precision(digits):
        ang = [mpmath.mpf(a.numerator) / a.denominator * mp.pi / 180 for a in ANGLES_DEG]
        S = [mpmath.mpf(c.numerator) / c.denominator for c in CENTRE]
        return gen.image_from_object_lecture_first_system(*S, *ang, mpmath.mpf(FOCAL.numerator) / FOCAL.denominator,
                                                          0, 0, *(mpmath.mpf(v) for v in point))


def aerial_case() -> dict:
    """The case file of examples/resection-aerial.json."""
    points = []
    for pid, obj in POINTS:
        x, y = image(obj)
        points.append({"id": pid, "image": [mpmath.nstr(v, IMAGE_DIGITS, min_fixed=-1, max_fixed=5) for v in (x, y)],
                       "object": [str(v) for v in obj]})
    return {"kind": "resection", "convention": CONVENTION,
            "camera": {"f": FOCAL_TEXT, "x0": "0", "y0": "0"}, "points": points, "initial": None}
