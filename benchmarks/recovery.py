"""``python -m benchmarks.recovery``: recover known poses from error-free images, from no guess; write recovery.json.

REPORT.md's resection section states what this run measured (not typed figures): a sweep of poses —
aerial (any heading, small tilts) in the aerial conventions and terrestrial views tilted up to
``MAX_TILT_DEG`` in the photo-theodolite convention — each imaged exactly (the generated
collinearity equations at the working precision), solved by Gauss–Newton from the closed-form
start (no initial guess) and by the separate determination (Q9) at ``DIGITS`` digits; the digits
to which the solution agrees with the true pose (position relative to its size, rotation matrix
entries absolutely) and to which the two methods agree.
"""

from __future__ import annotations

import json
import time
from fractions import Fraction
from pathlib import Path

import mpmath

from eo_reference import resection, rotation
from eo_reference._generated import collinearity as C
from eo_reference.output import write_atomic
from eo_reference.precision import fraction_of, working_precision

HERE = Path(__file__).resolve().parent
DIGITS = 60
MAX_TILT_DEG = 85
#: (convention, angles in degrees, S in metres, f in mm, depth of the points in metres)
AERIAL = [(name, (dw, dp, kappa), (1000, -2000, 1800), Fraction("153.24"), 1500)
          for name in ("lecture-first-system", "wolf-opk")
          for kappa, dw, dp in ((-180, 2, -3), (-135, -4, 1), (-90, 5, 5), (-45, -1, -6), (0, 3, 2), (45, -7, 4),
                                (90, 6, -2), (135, -3, -5), (180, 1, 7))]
TERRESTRIAL = [("photo-theodolite", (azimuth, tilt, roll), (200, -300, 50), Fraction(21), 30)
               for azimuth, tilt, roll in ((10, -MAX_TILT_DEG, 3), (100, -60, -5), (190, -30, 8), (280, 0, -2),
                                           (350, 30, 4), (45, 60, -7), (135, MAX_TILT_DEG, 6))]
SPOTS = [(-35, -35), (35, -30), (0, 38), (-20, 15), (25, 20), (5, -10)]   # image positions of the points (mm · f/150)


def scene(name: str, angles_deg, S, f: Fraction, depth):
    """(true angles in radians, S, the error-free resection case) at the working precision."""
    rad = [mpmath.mpf(a) * mpmath.pi / 180 for a in angles_deg]
    S = [mpmath.mpf(v) for v in S]
    R = rotation.matrix_from_angles(name, rad)
    conv = rotation.REGISTRY[name]
    R = [[R[j][i] for j in range(3)] for i in range(3)] if conv["transpose"] else R   # object ← camera
    cam, fm = conv["camera"], mpmath.mpf(f.numerator) / f.denominator
    project = getattr(C, f"image_from_object_{name.replace('-', '_')}")
    points = []
    for k, (a, b) in enumerate(SPOTS):
        ray = [mpmath.mpf(0)] * 3
        ray[cam["xi"]], ray[cam["eta"]], ray[cam["depth"]] = a * fm / 150, b * fm / 150, cam["depth_sign"] * fm
        d = [mpmath.fsum(R[i][j] * ray[j] for j in range(3)) for i in range(3)]
        L = mpmath.sqrt(mpmath.fsum(v * v for v in d))
        P = [S[i] + (depth + 3 * k) * d[i] / L for i in range(3)]
        x, y = project(*S, *rad, fm, 0, 0, *P)
        points.append(resection.ControlPoint(str(k + 1), (fraction_of(x), fraction_of(y)), tuple(fraction_of(v) for v in P)))
    return rad, S, resection.ResectionCase(name, f, Fraction(0), Fraction(0), points)


def _digits(err) -> int:
    return DIGITS if err == 0 else min(DIGITS, int(mpmath.floor(-mpmath.log10(err))))


def recover(name, angles_deg, S, f, depth) -> dict:
    with working_precision(DIGITS):
        rad, S, case = scene(name, angles_deg, S, f, depth)
        names = rotation.REGISTRY[name]["angles"]
        want = rotation.matrix_from_angles(name, rad)
        out = {"convention": name, "angles_deg": list(angles_deg)}
        poses = {}
        for method in ("gauss-newton", "separate"):
            r = resection.solve(case, method, full=False)
            pos = [r["position"][k] for k in "XYZ"]
            got = rotation.matrix_from_angles(name, [r["angles"][a]["rad"] for a in names])
            poses[method] = (pos, got)
            pos_err = max(abs(p - s) / max(1, abs(s)) for p, s in zip(pos, S))
            rot_err = max(abs(got[i][j] - want[i][j]) for i in range(3) for j in range(3))
            out[method] = {"position_digits": _digits(pos_err), "rotation_digits": _digits(rot_err)}
        (pa, ra), (pb, rb) = poses["gauss-newton"], poses["separate"]
        diff = max([abs(a - b) / max(1, abs(b)) for a, b in zip(pa, pb)]
                   + [abs(ra[i][j] - rb[i][j]) for i in range(3) for j in range(3)])
        out["methods_agree_digits"] = _digits(diff)
    return out


def main() -> int:
    t = time.perf_counter()
    runs = []
    for spec in AERIAL + TERRESTRIAL:
        runs.append(recover(*spec))
        r = runs[-1]
        print(f"{r['convention']:22s} {str(r['angles_deg']):16s} GN {r['gauss-newton']} separate {r['separate']} "
              f"agree {r['methods_agree_digits']}", flush=True)
    aerial = [r for r in runs if r["convention"] != "photo-theodolite"]
    terrestrial = [r for r in runs if r["convention"] == "photo-theodolite"]
    summary = {
        "digits": DIGITS, "points": len(SPOTS), "poses": len(runs),
        "aerial": {"poses": len(aerial), "conventions": sorted({r["convention"] for r in aerial}),
                   "headings_deg": [min(r["angles_deg"][2] for r in aerial), max(r["angles_deg"][2] for r in aerial)]},
        "terrestrial": {"poses": len(terrestrial), "max_abs_tilt_deg": max(abs(r["angles_deg"][1]) for r in terrestrial)},
        "worst_gauss_newton_digits": min(min(r["gauss-newton"].values()) for r in runs),
        "worst_separate_digits": min(min(r["separate"].values()) for r in runs),
        "worst_methods_agree_digits": min(r["methods_agree_digits"] for r in runs),
        "seconds": round(time.perf_counter() - t, 1),
        "runs": runs,
    }
    write_atomic(HERE / "recovery.json", json.dumps(summary, indent=1, ensure_ascii=False) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
