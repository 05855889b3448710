"""The golden families: what each case's inputs are, what the oracle computes, in which units.

Conventions
-----------
* Inputs are JSON with every number a decimal string (angles in decimal degrees unless the
  family says otherwise); :func:`compute` evaluates the oracle at the working precision and
  returns the expected fields as mpf (numbers) or str (text fields, compared exactly).
* Units (:data:`UNITS`): ``deg`` degrees; ``angle`` degrees compared on the circle (mod 360);
  ``m`` object length unit (metres for the paper); ``image`` image length unit (mm); ``1``
  dimensionless; ``mixed`` a Jacobian entry (image unit per unit of the parameter); ``text``.
* A refusal of the oracle (an :class:`~eo_reference.errors.EOError`) is the case's expected error.
"""

from __future__ import annotations

import contextlib
import contextvars

from fractions import Fraction
from typing import Callable

import mpmath
from mpmath import libmp, mp

from .. import casefile, plane, rotation, tacheometer
from .._generated import collinearity as gen
from ..angles import direction_from_increments, format_dms, parse_dms
from ..errors import EOError
from ..numbers import parse_decimal
from ..reading import decimal_parts
from ..precision import to_mpf
from .. import resection as res
from . import names as _names


def _v(text: str, field: str = "value") -> mpmath.mpf:
    """``to_mpf(parse_decimal(text, field))`` — the same mpf, the same refusals — without the Fraction: the
    decimal's integers ``n·10**k`` (reading.decimal_parts) rounded once by mpmath's correctly rounded
    division (what to_mpf does with the reduced fraction; the quotient does not depend on the reduction).
    Every input of every evaluation passes here, three perturbed evaluations a golden line included."""
    if not isinstance(text, str):
        return to_mpf(parse_decimal(text, field))      # an exact number passes through, as there
    n, k = decimal_parts(text, field)
    if k >= 0:
        return mp.make_mpf(libmp.from_int(n * 10**k, mp.prec, "n"))
    return mp.make_mpf(libmp.from_rational(n, 10**-k, mp.prec, "n"))


def _deg(rad: mpmath.mpf) -> mpmath.mpf:
    return rad * 180 / mp.pi


def _rad(text: str) -> mpmath.mpf:
    return _v(text) * mp.pi / 180


def dms(inp: dict) -> dict:
    deg = parse_dms(inp["text"], "text")
    places = int(inp["places"])
    return {"deg": to_mpf(deg), "dms": format_dms(deg, places, normalise=bool(inp["normalise"]))}


def direction(inp: dict) -> dict:
    d = direction_from_increments(_v(inp["dX"]), _v(inp["dY"]))
    return {"rhumb": _deg(d.rhumb), "direction": _deg(d.direction), "quarter": d.quarter, "axis": d.axis or ""}


def plane_fit(inp: dict) -> dict:
    pts = [[_v(c) for c in p] for p in inp["points"]]
    towards = [_v(c) for c in inp["towards"]]
    p = plane.fit_plane(pts, "orthogonal", towards=towards)
    r = plane.residuals(p.coefficients, pts)
    return {"A": p.A, "B": p.B, "C": p.C, "D": p.D, "max_abs_residual": max(abs(x) for x in r)}


def nadir(inp: dict) -> dict:
    A, B, C, D = (_v(c) for c in inp["plane"])
    if A == 0 and B == 0 and C == 0:
        raise EOError("degenerate-plane", "the plane's normal (A, B, C) is zero")
    n = mpmath.sqrt(A * A + B * B + C * C)
    unit = [A / n, B / n, C / n, D / n]
    P = [_v(c) for c in inp["point"]]
    l = plane.signed_distance(unit, P)
    N = plane.foot_paper(unit, P)
    return {"distance": l, "X": N[0], "Y": N[1], "Z": N[2]}


def tacheometer_chain(inp: dict) -> dict:
    case = casefile.tacheometer_case(inp)
    r = tacheometer.solve(case)
    out = {f"{k}_S": r["camera_centre"][k] for k in "XYZ"}
    out.update({f"{k}_N": r["nadir"][k] for k in "XYZ"})
    out["distance"] = r["distance"]
    for k in ("rhumb", "gamma_Y", "gamma_YV", "alpha", "nu", "omega", "kappa"):
        out[k] = r[k]["deg"]
    out["quarter"] = r["quarter"]
    return out


_POLAR: contextvars.ContextVar = contextvars.ContextVar("polar_newton", default=False)


@contextlib.contextmanager
def polar_newton():
    """Within the block, the rotation family's nearest rotation is found by :func:`_polar_rotation` (golden
    verify's perturbed evaluations: the same function, by a cheaper route than mpmath's SVD)."""
    token = _POLAR.set(True)
    try:
        yield
    finally:
        _POLAR.reset(token)


def _polar_rotation(M, tolerance):
    """rotation.nearest_rotation's answer — the polar factor U·V of M = U·Σ·V, the nearest rotation —
    by Newton's iteration X ← (X + X⁻ᵀ)/2 (X⁻ᵀ = cofactors / det), quadratic from a matrix within
    ``tolerance`` ≤ 10⁻⁹ of orthogonal: two or three steps at 30 digits instead of an SVD.  Its checks
    (defect, determinant) are rotation.nearest_rotation's own, which also answers where the iteration
    does not settle."""
    A = mpmath.matrix([[mpmath.mpf(v) for v in row] for row in M])
    defect = max(abs(x) for x in (A.T * A - mpmath.eye(3)))
    if defect > tolerance or mpmath.det(A) <= 0:
        return rotation.nearest_rotation(M, tolerance)      # its refusal, with its message
    X = [[A[i, j] for j in range(3)] for i in range(3)]
    small = mpmath.mpf(10) ** (2 - mp.dps)
    for _ in range(20):
        C = [[X[(i + 1) % 3][(j + 1) % 3] * X[(i + 2) % 3][(j + 2) % 3] - X[(i + 1) % 3][(j + 2) % 3] * X[(i + 2) % 3][(j + 1) % 3]
              for j in range(3)] for i in range(3)]
        det = X[0][0] * C[0][0] + X[0][1] * C[0][1] + X[0][2] * C[0][2]
        Y = [[(X[i][j] + C[i][j] / det) / 2 for j in range(3)] for i in range(3)]
        change = max(abs(Y[i][j] - X[i][j]) for i in range(3) for j in range(3))
        X = Y
        if change <= small:         # the error after it is of the order of change² (quadratic convergence)
            return tuple(tuple(row) for row in X), defect
    return rotation.nearest_rotation(M, tolerance)


def rotation_family(inp: dict) -> dict:
    name = inp["convention"]
    if inp["mode"] == "angles-to-matrix":
        M = rotation.matrix_from_angles(name, [_rad(a) for a in inp["angles"]])
        return {f"m{i + 1}{j + 1}": M[i][j] for i in range(3) for j in range(3)}
    M = [[_v(c) for c in row] for row in inp["matrix"]]
    R, _ = (_polar_rotation if _POLAR.get() else rotation.nearest_rotation)(M, mpmath.mpf(10) ** -9)
    sol = rotation.angles_from_matrix(name, R)
    a = sol.solutions[0]
    return {"angle1": _deg(a[0]), "angle2": _deg(a[1]), "angle3": _deg(a[2]), "gimbal": sol.gimbal_lock or ""}


def _pose(inp: dict):
    conv = rotation.convention(inp["convention"])
    if conv["camera"] is None:
        raise EOError("bad-case", f"convention {inp['convention']!r} has no camera model")
    cam = inp["camera"]
    return ([_v(c) for c in inp["position"]], [_rad(a) for a in inp["angles"]],
            _v(cam["f"]), _v(cam["x0"]), _v(cam["y0"]), inp["convention"].replace("-", "_"))


def collinearity(inp: dict) -> dict:
    S, ang, f, x0, y0, n = _pose(inp)
    if inp["mode"] == "object-to-image":
        x, y = getattr(gen, f"image_from_object_{n}")(*S, *ang, f, x0, y0, *(_v(c) for c in inp["object"]))
        return {"x": x, "y": y}
    X, Y, Z = getattr(gen, f"object_from_image_{n}")(*S, *ang, f, x0, y0, *(_v(c) for c in inp["image"]), _v(inp["plane"]))
    return {"X": mpmath.mpf(X), "Y": mpmath.mpf(Y), "Z": mpmath.mpf(Z)}


JACOBIAN_PARAMETERS = gen.PARAMETERS


def jacobian(inp: dict) -> dict:
    S, ang, f, x0, y0, n = _pose(inp)
    J = getattr(gen, f"image_D_params_{n}")(*S, *ang, f, x0, y0, *(_v(c) for c in inp["object"]))
    return {f"d{'xy'[r]}_d{p}": mpmath.mpf(J[r][k]) for r in range(2) for k, p in enumerate(JACOBIAN_PARAMETERS)}


_WARM: contextvars.ContextVar = contextvars.ContextVar("warm_start", default=None)


@contextlib.contextmanager
def warm_start(pose):
    """Within the block, the resection families solve from ``pose`` (exact: X_S, Y_S, Z_S, then the
    convention's angles in radians), not from the closed form (golden verify: the published pose)."""
    token = _WARM.set(pose)
    try:
        yield
    finally:
        _WARM.reset(token)


def _warm_solve(case, method: str, warm: list) -> dict | None:
    """The solve from a warm pose (golden verify: the published one), doing only what the published fields
    need: for ``separate`` the equal-angle iteration (9.1) starts from the pose directly — the Gauss–Newton
    solve that res.solve runs first only serves its ``difference_from_gauss_newton``, which is not published —;
    for ``gauss-newton`` Newton's iteration from the pose, as res.solve's warm route.  None where that route
    would not end there (3 points, a failed iteration, a point behind the camera): res.solve decides then."""
    if len(case.points) == 3 and not case.interior and case.initial_position is None:
        return None                     # res.solve follows every P3P pose there, warm or not
    res.validate_case(case, method)
    prob = res._Problem(case, checked=True)
    start = [to_mpf(v) for v in warm]
    try:
        if method == "separate":
            if not all(prob.in_front(start)):
                return None
            return res.separate(prob, start, start, full=False)
        p, it, hist, ok = _newton_from(prob, start)
    except EOError:
        return None
    if not ok or not all(prob.in_front(p)):
        return None
    return res._assemble(prob, p, it, hist, method, full=False)


def _newton_from(prob, p: list) -> tuple:
    """res.gauss_newton from a pose already close to the solution (the published one, or it moved by 1 ulp):
    Newton's steps, stopped by res.gauss_newton's rule (a step ≤ 10^(8 − dps)·(1 + max|p|)) or sooner, after a
    step so short that the next one, quadratically smaller, would meet that rule even with a margin of 10⁴
    (a step ≤ 10^(2 − dps/2)·(1 + max|p|): from the published 50-digit pose at 60 digits the first step is
    ~10⁻⁵⁰ of the scale, from a ±1-ulp move at 30 digits ~10⁻¹⁶; the step that confirms is not taken)."""
    history = []
    for it in range(1, res.MAX_ITERATIONS + 1):
        _, _, _, delta, p = res.linearised_step(prob, p, True)
        step = max(abs(delta[i]) for i in range(prob.u))
        history.append(step)
        size = 1 + max(abs(a) for a in p)
        if step <= mpmath.mpf(10) ** (8 - mp.dps) * size or step * step <= mpmath.mpf(10) ** (4 - mp.dps) * size * size:
            return p, it, history, True
    return p, res.MAX_ITERATIONS, history, False


def _resection(inp: dict, method: str) -> dict:
    case = casefile.resection_case(inp)
    warm = _WARM.get()
    r = _warm_solve(case, method, warm) if warm is not None else None
    if r is None:
        r = res.solve(case, method, warm, full=False)
    out = {f"{k}_S": r["position"][k] for k in "XYZ"}
    for k, a in r["angles"].items():
        out[k] = a["deg"]
    out["sigma0"] = r["sigma0"] if r["sigma0"] is not None else mpmath.mpf(0)
    return out


def resection_gn(inp: dict) -> dict:
    return _resection(inp, "gauss-newton")


def separate(inp: dict) -> dict:
    return _resection(inp, "separate")


FAMILIES: dict[str, Callable[[dict], dict]] = {
    "dms": dms, "direction": direction, "plane": plane_fit, "nadir": nadir, "tacheometer": tacheometer_chain,
    "rotation": rotation_family, "collinearity": collinearity, "jacobian": jacobian,
    "resection": resection_gn, "separate": separate,
}
from . import convert_family as _convert_family  # noqa: E402  (the convert family: reference/golden/convert_family.py)
FAMILIES["convert"] = _convert_family.compute

if (JACOBIAN_PARAMETERS, _convert_family.UNITS) != (_names.JACOBIAN_PARAMETERS, _names.CONVERT_UNITS):
    raise ImportError("golden/names.py spells the Jacobian parameters or the convert fields differently from "
                      "_generated.collinearity / convert_family: update names.py")
if tuple(FAMILIES) != _names.FAMILY_NAMES:
    raise ImportError("golden/names.py's FAMILY_NAMES differ from the families computed here")
UNITS = _names.UNITS


def compute(family: str, inputs: dict) -> dict:
    return FAMILIES[family](inputs)


def unit(family: str, field: str) -> str:
    return UNITS[family][field]


def distance(unit_name: str, a: Fraction, b: Fraction) -> Fraction:
    """|a − b| in the field's unit; for ``angle`` fields the distance on the circle (mod 360°)."""
    d = abs(a - b)
    if unit_name == "angle":
        d %= 360
        d = min(d, 360 - d)
    return d
