"""Exterior orientation of a total station's overview-camera image: the paper's chain.

Source: [P] (1)–(8), Tables 3 and 5–7, the paper (SOURCES.md); the two models are described in
DESIGN.md, "The tacheometer chain and its two models".

Conventions
-----------
* Instrument (conditional) system X_Y, Y_Y, Z_Y of the paper, metres, Z_Y up, origin wherever
  the case puts the station.  Horizontal circle readings γ and direction angles are counted
  from +X_Y towards +Y_Y in [0°, 360°) (paper (4), (5)).
* Zenith distance θ in (0°, 180°); the vertical angle is ν = Mz − θ (paper (7)) with the
  zenith place Mz an explicit input; the paper prints no Mz, and its ν^357 follows from
  θ_357 with Mz = 90°, which makes ν the elevation of the line of sight.
* The camera centre S = station + T(γ, ν)·P·(ΔX, ΔY, ΔZ)ᵀ: Table 3's increments are fixed in
  the telescope and turn with it (see derivations/telescope.py for the frame, which is the
  one that reproduces paper Table 7's X_S, Y_S, Z_S).  A case may instead give S directly.
* The façade plane is the orthogonal least-squares plane of the control points with its
  unit normal pointing towards S (eo_reference.plane); N is the foot of the perpendicular
  from S; the photogrammetric Y axis is the horizontal direction S → N.
* Model ``additive`` (the paper's procedure): α = γ_{Y−V} + Δα (6), ω = ν − Δω (8), κ = Δκ.
  Model ``rigid``: the camera is a rigid body on the telescope, its axes
  T(γ, ν)·R_Z(Δα)·R_Y(Δω)·R_X(Δκ); α, ω, κ are read off that frame (:func:`rigid_angles`).
  The two agree when ν = 0 and differ at second order otherwise (about Δα·(1/cos ν − 1) in α).
  Angles α, γ_Y, γ_{Y−V} and the rhumb are in [0°, 360°); ν and ω in (−90°, 90°) when
  Mz = 90°.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Sequence

import mpmath
from mpmath import mp

from . import plane as planes
from ._generated.telescope import camera_frame_rigid, camera_offset
from .angles import ExactAngle, angle_value, check_domain, direction_from_increments, normalise
from .errors import EOError
from .precision import to_mpf

MODELS = ("additive", "rigid")
#: most control points of one case (the plane fit is O(n); docs/limits.md)
MAX_CONTROL_POINTS = 10_000


@dataclass(frozen=True)
class TacheometerCase:
    """A station, its readings and calibration, all exact (see reference.casefile)."""

    control_points: Sequence[tuple[str, tuple[Fraction, Fraction, Fraction]]]
    station: tuple[Fraction, Fraction, Fraction]
    camera_offset: tuple[Fraction, Fraction, Fraction] | None
    camera_centre: tuple[Fraction, Fraction, Fraction] | None
    horizontal_angle: ExactAngle
    zenith_distance: ExactAngle
    zenith_place: ExactAngle
    d_alpha: ExactAngle
    d_omega: ExactAngle
    d_kappa: ExactAngle
    model: str = "additive"


def vertical_angle(zenith_place: ExactAngle, zenith_distance: ExactAngle) -> mpmath.mpf:
    """ν = Mz − θ — paper (7); θ must lie in (0°, 180°) (``out-of-range``)."""
    theta = zenith_distance.radians()
    if not (0 < theta < mp.pi):
        raise EOError("out-of-range", "zenith distance must lie strictly between 0° and 180°")
    return zenith_place.radians() - theta


def check_case(case: TacheometerCase) -> None:
    """The stated domains (docs/limits.md): circle readings in [0°, 360°), calibration within ±180°,
    at most :data:`MAX_CONTROL_POINTS` points; ``out-of-range`` / ``too-large``."""
    if len(case.control_points) > MAX_CONTROL_POINTS:
        raise EOError("too-large", f"control_points: {len(case.control_points)} points; at most {MAX_CONTROL_POINTS} "
                      "(docs/limits.md)")
    check_domain(case.horizontal_angle, "horizontal_angle", 0, 360)
    check_domain(case.zenith_place, "zenith_place", 0, 360)
    for name in ("d_alpha", "d_omega", "d_kappa"):
        check_domain(getattr(case, name), f"calibration.{name}", -180, 180, closed_high=True)


def warnings(result: dict) -> list[dict]:
    """Warnings on a rendered chain: ``facade-behind-camera`` when the line of sight (γ) points away from
    the façade, 90° < γ_(Y−V) < 270° — a camera centre on the far side of the façade plane turns α by 180°."""
    from .precision import decimal_fraction   # our own certified text, of any length (--digits 10000)

    g = decimal_fraction(result["gamma_YV"]["deg"])
    if 90 < g < 270:
        return [{"code": "facade-behind-camera", "message":
                 f"γ_(Y−V) = {result['gamma_YV']['dms']}: the line of sight points away from the façade, so α is "
                 "turned by about 180° from a view of it; is the camera centre on the far side of the façade plane?"}]
    return []


def camera_centre(case: TacheometerCase, nu: mpmath.mpf) -> list[mpmath.mpf]:
    """S: given directly, or station + offsets turned with the telescope — paper Table 3, Table 7."""
    if case.camera_centre is not None:
        return [to_mpf(x) for x in case.camera_centre]
    if case.camera_offset is None:
        raise EOError("bad-case", "camera_offset: needed when camera_centre is not given")
    gamma = case.horizontal_angle.radians()
    offset = camera_offset(gamma, nu, *(to_mpf(x) for x in case.camera_offset))
    return [to_mpf(s) + o for s, o in zip(case.station, offset)]


def rigid_angles(gamma, nu, gamma_Y, case: TacheometerCase):
    """Model ``rigid``: α, ω, κ read off the composed camera frame (derivations/telescope.py).

    o = optical axis, r = image x axis (the camera's right, −left); ω = elevation of o;
    α = azimuth of o − γ_Y (the sense of (4)–(6)); κ = the turn of r about o from the horizontal
    h = o × Z/|o × Z| (positive as Δκ is in the additive model).
    """
    C = camera_frame_rigid(gamma, nu, case.d_alpha.radians(), case.d_omega.radians(), case.d_kappa.radians())
    o = [C[i][0] for i in range(3)]
    r = [-C[i][1] for i in range(3)]
    omega = mpmath.atan2(o[2], mpmath.hypot(o[0], o[1]))
    alpha = normalise(mpmath.atan2(o[1], o[0]) - gamma_Y)
    h = [o[1], -o[0], mpmath.mpf(0)]
    hn = mpmath.hypot(h[0], h[1])
    h = [v / hn for v in h]
    hxr = [h[1] * r[2] - h[2] * r[1], h[2] * r[0] - h[0] * r[2], h[0] * r[1] - h[1] * r[0]]
    kappa = mpmath.atan2(mpmath.fsum(a * b for a, b in zip(hxr, o)), mpmath.fsum(a * b for a, b in zip(h, r)))
    return alpha, omega, kappa


def solve(case: TacheometerCase) -> dict:
    """The whole chain at the working precision: a dict of mpf leaves (certify it).

    Keys: plane {A, B, C, D, method, residuals {id: m}, max_abs_residual}, camera_centre,
    nadir {X, Y, Z}, distance (m, S to the plane), increments {dX, dY} (S → N), quarter,
    axis, and the angles rhumb, gamma_Y, gamma_YV, alpha, nu, omega, kappa.
    """
    if case.model not in MODELS:
        raise EOError("bad-case", f"model: {case.model!r} is not one of {', '.join(MODELS)}")
    check_case(case)
    nu = vertical_angle(case.zenith_place, case.zenith_distance)
    if not (-mp.pi / 2 < nu < mp.pi / 2):
        raise EOError("out-of-range", f"vertical angle ν = Mz − θ = {mpmath.nstr(nu * 180 / mp.pi, 12)}° lies outside "
                      "(−90°, 90°): check zenith_place (90° when the circle reads 90° at the horizon)")
    S = camera_centre(case, nu)
    ids = [pid for pid, _ in case.control_points]
    points = [[to_mpf(c) for c in xyz] for _, xyz in case.control_points]
    fitted = planes.fit_plane(points, "orthogonal", towards=S)
    l = planes.signed_distance(fitted.coefficients, S)
    scale = max([abs(x) for p in points for x in p] + [abs(x) for x in S] + [mpmath.mpf(1)])
    tiny = mpmath.mpf(10) ** (-(mp.dps // 2))
    if l <= scale * tiny:
        raise EOError("camera-on-plane", "the camera centre lies on the façade plane: the nadir direction is undefined")
    N = planes.foot(fitted, S)
    dX, dY = N[0] - S[0], N[1] - S[1]
    if mpmath.sqrt(dX * dX + dY * dY) <= l * tiny:
        raise EOError("undefined-direction", "the façade normal is vertical: the direction S→N has no horizontal component")
    direction = direction_from_increments(dX, dY)
    gamma = case.horizontal_angle.radians()
    gamma_YV = normalise(gamma - direction.direction)                      # paper (5)
    if case.model == "additive":
        alpha = normalise(gamma_YV + case.d_alpha.radians())               # paper (6)
        omega = nu - case.d_omega.radians()                                # paper (8)
        kappa = case.d_kappa.radians()                                     # paper Table 7
    else:
        alpha, omega, kappa = rigid_angles(gamma, nu, direction.direction, case)
    res = planes.residuals(fitted.coefficients, points)
    return chain_result(fitted.coefficients, fitted.method, dict(zip(ids, res)), S, N, l, (dX, dY), direction,
                        direction.direction, {"gamma_YV": gamma_YV, "alpha": alpha, "nu": nu, "omega": omega,
                                              "kappa": kappa})


def chain_result(coefficients, method: str, residuals: dict, S, N, l, increments, direction, gamma_Y, angles: dict) -> dict:
    """The chain's result in the contracted shape (the keys of `solve` and of the paper replay)."""
    A, B, C, D = coefficients
    return {
        "plane": {"A": A, "B": B, "C": C, "D": D, "method": method, "residuals": residuals,
                  "max_abs_residual": max(abs(r) for r in residuals.values())},
        "camera_centre": dict(zip("XYZ", S)),
        "nadir": dict(zip("XYZ", N)),
        "distance": l,
        "increments": {"dX": increments[0], "dY": increments[1]},
        "quarter": direction.quarter,
        "axis": direction.axis,
        "rhumb": angle_value(direction.rhumb),
        "gamma_Y": angle_value(gamma_Y),
        **{k: angle_value(angles[k]) for k in ("gamma_YV", "alpha", "nu", "omega", "kappa")},
    }
