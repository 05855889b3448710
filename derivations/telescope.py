"""The total station's telescope frame and the camera-centre offset (paper Table 3).

Conventions
-----------
* Instrument (conditional) system X_Y, Y_Y, Z_Y of the paper, Z_Y up.  The horizontal circle
  reading γ is counted from +X_Y towards +Y_Y (the sense in which paper (4) counts direction
  angles); the vertical angle ν is the elevation of the line of sight above the horizontal.
* Telescope frame, columns of T(γ, ν) = R_Z(γ)·R_Y(−ν) (active rotations of column vectors,
  instrument ← telescope):  t1 the line of sight, t2 the horizontal (trunnion) axis pointing
  to γ + 90°, t3 the telescope's "up", perpendicular to the sight in its vertical plane.
* Finding (established by reproducing paper Table 7's X_S, Y_S, Z_S from Table 3 and Table 6):
  Table 3's increments are components in the telescope frame,
  ΔX^{I−S} along t3, ΔY^{I−S} along t2, ΔZ^{I−S} along t1 (the line of sight), i.e.
  S − I = T(γ, ν)·P·(ΔX, ΔY, ΔZ)ᵀ with P the permutation (ΔX, ΔY, ΔZ) → (ΔZ, ΔY, ΔX),
  det P = −1: as coordinate triples the offsets are given in a frame of the opposite
  handedness to the instrument system's coordinates.
"""

from __future__ import annotations

import functools

import sympy as sp

from .rotations import elementary, is_rotation

gamma, nu = sp.symbols("gamma nu", real=True)
d_alpha, d_omega, d_kappa = sp.symbols("d_alpha d_omega d_kappa", real=True)
dX, dY, dZ = sp.symbols("dX dY dZ", real=True)

#: Table 3 components -> telescope-frame components (sight, trunnion axis, up).
OFFSET_PERMUTATION = sp.Matrix([[0, 0, 1], [0, 1, 0], [1, 0, 0]])


@functools.cache   # derived once per process: functions() and markdown() reuse it
def telescope_frame() -> sp.Matrix:
    """T(γ, ν) = R_Z(γ)·R_Y(−ν): instrument ← telescope; columns t1 (sight), t2, t3."""
    return sp.simplify(elementary(2, gamma) * elementary(1, -nu))


@functools.cache
def camera_offset() -> sp.Matrix:
    """S − I in the instrument system from Table 3's increments — paper Table 3, Table 7."""
    return sp.simplify(telescope_frame() * OFFSET_PERMUTATION * sp.Matrix([dX, dY, dZ]))


@functools.cache
def rigid_camera() -> sp.Matrix:
    """Model ``rigid``: camera axes (columns: optical axis, left, up) = T(γ, ν)·R_Z(Δα)·R_Y(Δω)·R_X(Δκ).

    The camera is a rigid body on the telescope: its optical axis is turned from the line of
    sight by Δα about the telescope's up axis (towards +γ), lowered by Δω, and rolled by Δκ;
    with Δα = Δω = Δκ = 0 it is the telescope frame.
    """
    return sp.simplify(telescope_frame() * elementary(2, d_alpha) * elementary(1, d_omega) * elementary(0, d_kappa))


@functools.cache
def all_facts() -> dict[str, bool]:
    """What the derivation proves symbolically (asserted before any file is written)."""
    T = telescope_frame()
    return {
        "T is a rotation (TᵀT = I, det T = +1)": is_rotation(T),
        "t1 is the line of sight (cos ν cos γ, cos ν sin γ, sin ν)":
            sp.simplify(T[:, 0] - sp.Matrix([sp.cos(nu) * sp.cos(gamma), sp.cos(nu) * sp.sin(gamma), sp.sin(nu)])) == sp.zeros(3, 1),
        "t2 is horizontal": sp.simplify(T[2, 1]) == 0,
        "det P = -1 (Table 3's triple has the opposite handedness)": OFFSET_PERMUTATION.det() == -1,
        "rigid camera frame is a rotation": is_rotation(rigid_camera()),
        "rigid camera frame is the telescope frame when Δα = Δω = Δκ = 0":
            sp.simplify(rigid_camera().subs({d_alpha: 0, d_omega: 0, d_kappa: 0}) - telescope_frame()) == sp.zeros(3, 3),
    }


def functions(backend: str) -> list[str]:
    from .codegen import function_source

    return [
        function_source(
            "telescope_frame", [gamma, nu], telescope_frame(),
            "T(γ, ν) = R_Z(γ)·R_Y(−ν), instrument ← telescope, by rows; columns: sight, trunnion axis, up. Radians.",
            backend),
        function_source(
            "camera_offset", [gamma, nu, dX, dY, dZ], list(camera_offset()),
            "S − I (instrument system) from paper Table 3's ΔX, ΔY, ΔZ at circle readings γ, ν (radians) — paper Table 7.",
            backend),
        function_source(
            "camera_frame_rigid", [gamma, nu, d_alpha, d_omega, d_kappa], rigid_camera(),
            "Model rigid: camera axes (columns: optical axis, left, up) = T(γ, ν)·R_Z(Δα)·R_Y(Δω)·R_X(Δκ), by rows. Radians.",
            backend),
    ]


def markdown() -> str:
    T = telescope_frame()
    off = camera_offset()
    lines = ["# Telescope frame and camera-centre offset", "",
             "T(γ, ν) = R_Z(γ)·R_Y(−ν) (instrument ← telescope):", "", "```", sp.pretty(T, use_unicode=True), "```", "",
             "S − I = T·P·(ΔX, ΔY, ΔZ)ᵀ:", "", "```", sp.pretty(off, use_unicode=True), "```", "", "Proved:", ""]
    lines += [f"- {k}: {'yes' if v else 'NO'}" for k, v in all_facts().items()]
    return "\n".join(lines) + "\n"
