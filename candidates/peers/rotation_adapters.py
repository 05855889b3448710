"""scipy ``Rotation`` and transforms3d as rotation-family candidates (frames in rotation_map.py)."""

from __future__ import annotations

import warnings

import numpy as np

from .._generated.rotation import REGISTRY
from ..protocol import Refusal

from .rotation_map import as_euler, scipy_seq


def _convention(name):
    try:
        return as_euler(name)
    except KeyError:
        raise Refusal("unknown-convention") from None


def _lock_label(name: str, middle_deg: float) -> str:
    e = REGISTRY[name]["extraction"]
    if e["proper"]:
        pole = 0 if abs(middle_deg) < 90 else 1
    else:
        pole = 0 if middle_deg > 0 else 1
    a, _, c = REGISTRY[name]["angles"]
    return f"{a} {'+' if e['lock_combination'][pole] > 0 else '−'} {c}"


def _family(to_matrix, to_angles):
    def rotation(inp):
        name = inp["convention"]
        euler, signs, transpose = _convention(name)
        if inp["mode"] == "angles-to-matrix":
            ang = [s * np.radians(float(a)) for s, a in zip(signs, inp["angles"])]
            M = to_matrix(euler, ang)
            M = M.T if transpose else M
            return {f"m{i + 1}{j + 1}": M[i, j] for i in range(3) for j in range(3)}
        M = np.array([[float(v) for v in row] for row in inp["matrix"]])
        M = M.T if transpose else M
        ang, locked = to_angles(euler, M)
        deg = [s * np.degrees(a) for s, a in zip(signs, ang)]
        return {"angle1": deg[0], "angle2": deg[1], "angle3": deg[2], "gimbal": _lock_label(name, deg[1]) if locked else ""}
    return rotation


def _scipy_matrix(euler, ang):
    from scipy.spatial.transform import Rotation
    return Rotation.from_euler(scipy_seq(euler), ang).as_matrix()


def _scipy_angles(euler, M):
    from scipy.spatial.transform import Rotation
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            ang = Rotation.from_matrix(M).as_euler(scipy_seq(euler))
        except ValueError:           # scipy refuses an improper matrix (det ≤ 0)
            raise Refusal("not-rotation") from None
    return ang, any("Gimbal lock" in str(w.message) for w in caught)


def _t3d_matrix(euler, ang):
    from transforms3d.euler import euler2mat
    return euler2mat(*ang, axes=euler)


def _t3d_angles(euler, M):
    from transforms3d.euler import mat2euler
    ang = mat2euler(M, axes=euler)
    proper = euler[1] == euler[3]
    g = abs(np.sin(ang[1])) if proper else abs(np.cos(ang[1]))
    return ang, g < 1e-12


SCIPY = {"rotation": _family(_scipy_matrix, _scipy_angles)}
TRANSFORMS3D = {"rotation": _family(_t3d_matrix, _t3d_angles)}
