"""The ``convert`` family in float64: a pose from one profile to another (numpy only).

Reads the profiles from the generated data (``_generated.rotation.PROFILES``) and the angle
matrices from the generated numpy functions; the rotation-vector and quaternion formulas are
written here (Rodrigues' formula; Shepperd's quaternion extraction).
"""

from __future__ import annotations

import numpy as np

from .._generated import rotation as ROT
from ..protocol import Refusal

CONV = {**ROT.REGISTRY, **ROT.PROFILE_REGISTRY}


def _conv_name(p: dict, name: str) -> str:
    return p.get("convention") or name


def _profile(name: str) -> dict:
    if name not in ROT.PROFILES:
        raise Refusal("unknown-convention")
    return ROT.PROFILES[name]


def _rodrigues(r) -> np.ndarray:
    r = np.asarray(r, dtype=float)
    theta = np.linalg.norm(r)
    if theta == 0:
        return np.eye(3)
    k = r / theta
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(theta) * K + (1 - np.cos(theta)) * K @ K


def _quat_matrix(w, x, y, z) -> np.ndarray:
    return np.array(ROT.matrix_from_quaternion(w, x, y, z), dtype=float)


def _canonical(q):
    for v in q:
        if abs(v) > 1e-12:
            return q if v > 0 else -q
    return q


def _quat_of(R) -> np.ndarray:
    tr = np.trace(R)
    c = [tr, R[0, 0], R[1, 1], R[2, 2]]
    k = int(np.argmax(c))
    if k == 0:
        s = 2 * np.sqrt(1 + tr)
        q = [s / 4, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s]
    elif k == 1:
        s = 2 * np.sqrt(1 + R[0, 0] - R[1, 1] - R[2, 2])
        q = [(R[2, 1] - R[1, 2]) / s, s / 4, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s]
    elif k == 2:
        s = 2 * np.sqrt(1 + R[1, 1] - R[0, 0] - R[2, 2])
        q = [(R[0, 2] - R[2, 0]) / s, (R[0, 1] + R[1, 0]) / s, s / 4, (R[1, 2] + R[2, 1]) / s]
    else:
        s = 2 * np.sqrt(1 + R[2, 2] - R[0, 0] - R[1, 1])
        q = [(R[1, 0] - R[0, 1]) / s, (R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, s / 4]
    return _canonical(np.array(q))


_SCALE = {"deg": np.pi / 180, "gon": np.pi / 200, "rad": 1.0}


def _published(p: dict, name: str, rot) -> np.ndarray:
    kind = p["representation"]
    n = {"euler": 3, "matrix": 9, "rotation-vector": 3, "quaternion": 4}[kind]
    if len(rot) != n:
        raise Refusal("usage")
    v = [float(t) for t in rot]
    if kind == "euler":
        conv = CONV[_conv_name(p, name)]
        return np.array(getattr(ROT, conv["matrix_function"])(*(a * _SCALE[p["unit"]] for a in v)), dtype=float)
    if kind == "rotation-vector":
        return _rodrigues(v)
    if kind == "quaternion":
        q = v if p["quaternion"] == "hamilton-wxyz" else ([v[3]] + v[:3] if p["quaternion"] == "hamilton-xyzw" else [v[3]] + [-x for x in v[:3]])
        if abs(np.linalg.norm(q) - 1) > 1e-6:
            raise Refusal("not-rotation")
        return _quat_matrix(*q)
    M = np.array(v).reshape(3, 3)
    if np.abs(M.T @ M - np.eye(3)).max() > 1e-6 or np.linalg.det(M) <= 0:
        raise Refusal("not-rotation")
    U, _, Vt = np.linalg.svd(M)
    return U @ Vt


def convert(inp):
    src, dst = _profile(inp["from"]), _profile(inp["to"])
    M = _published(src, inp["from"], inp["rotation"])
    R_src = M if src["maps"] == "camera ← world" else M.T
    P, W = np.array(src["camera_from_photogrammetric"], float), np.array(src["world_from_object"], float)
    R_c = P.T @ R_src @ W
    pos = np.array([float(v) for v in inp["position"]])
    C_src = pos if src["position"] == "centre" else -R_src.T @ pos
    C = W.T @ C_src
    P2, W2 = np.array(dst["camera_from_photogrammetric"], float), np.array(dst["world_from_object"], float)
    R_dst = P2 @ R_c @ W2.T
    M2 = R_dst if dst["maps"] == "camera ← world" else R_dst.T
    C2 = W2 @ C
    position = C2 if dst["position"] == "centre" else -R_dst @ C2
    out = {f"m{i + 1}{j + 1}": M2[i, j] for i in range(3) for j in range(3)}
    out.update({f"p{i + 1}": position[i] for i in range(3)})
    kind = dst["representation"]
    if kind == "euler":
        from .families import angles_of   # the registry's extraction recipe, shared with the rotation family
        (a1, a2, a3), lock = angles_of(_conv_name(dst, inp["to"]), M2)
        out.update({"angle1": np.degrees(a1), "angle2": np.degrees(a2), "angle3": np.degrees(a3), "gimbal": lock})
    elif kind == "rotation-vector":
        w, x, y, z = _quat_of(M2)
        s = np.sqrt(x * x + y * y + z * z)
        theta = 2 * np.arctan2(s, w)
        r = np.zeros(3) if s == 0 else theta * np.array([x, y, z]) / s
        out.update({f"r{i + 1}": r[i] for i in range(3)})
    elif kind == "quaternion":
        q = _quat_of(M2)
        if dst["quaternion"] == "hamilton-xyzw":
            q = np.array([q[1], q[2], q[3], q[0]])
        elif dst["quaternion"] == "jpl-xyzw":
            q = np.array([-q[1], -q[2], -q[3], q[0]])
        out.update({f"q{i + 1}": q[i] for i in range(4)})
    return out
