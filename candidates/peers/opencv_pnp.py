"""``python -m eo_reference.candidates.peers.opencv_pnp [iterative|sqpnp]``: OpenCV solvePnP on the resection family.

Frame conversion, spelled out.  OpenCV's camera has x right, y down, z along the optical axis
(points in front have z > 0) and projects u = f·X_c/Z_c, v = f·Y_c/Z_c; its pose maps object to
camera: X_c = R_cv·P + t, so S = −R_cvᵀ·t.  Our camera vector of an image point (its layout per
convention) is turned into OpenCV's by a fixed signed permutation F (c_cv = F·c_ours):
  aerial (x − x0, y − y0, −f):      F = diag(1, −1, −1), so (u, v) = (x − x0, −(y − y0));
  photo-theodolite (x − x0, f, z − z0): c_cv = (x, −z, f), so (u, v) = (x − x0, −(z − z0)).
Then R_ours (object ← camera) = R_cvᵀ·F, and the convention's angles are read from it.
"""

from __future__ import annotations

import sys

import numpy as np

from .._generated import collinearity as COL
from ..numpy_f64.families import REG, angles_of
from ..protocol import Refusal, serve

F = {"lecture-first-system": np.diag([1.0, -1.0, -1.0]), "wolf-opk": np.diag([1.0, -1.0, -1.0]),
     "photo-theodolite": np.array([[1.0, 0, 0], [0, 0, -1.0], [0, 1.0, 0]])}


def solve(inp, method: str):
    import cv2

    name = inp["convention"]
    if name not in F:
        raise Refusal("bad-case")
    cam = inp["camera"]
    f, x0, y0 = float(cam["f"]), float(cam.get("x0", "0")), float(cam.get("y0", "0"))
    obs = np.array([[float(v) for v in p["image"]] for p in inp["points"]])
    P = np.array([[float(v) for v in p["object"]] for p in inp["points"]])
    if len(P) < 3:
        raise Refusal("too-few-points")
    Fm = F[name]
    c = REG[name]["camera"]
    rays = np.zeros((len(obs), 3))
    rays[:, c["xi"]], rays[:, c["eta"]], rays[:, c["depth"]] = obs[:, 0] - x0, obs[:, 1] - y0, c["depth_sign"] * f
    cv_rays = rays @ Fm.T
    uv = cv_rays[:, :2] / cv_rays[:, 2:3] * f
    K = np.array([[f, 0, 0], [0, f, 0], [0, 0, 1.0]])
    flag = {"iterative": cv2.SOLVEPNP_ITERATIVE, "sqpnp": cv2.SOLVEPNP_SQPNP}[method]
    try:
        ok, rvec, tvec = cv2.solvePnP(P.astype(np.float64), uv.astype(np.float64), K, None, flags=flag)
    except cv2.error:
        raise Refusal("degenerate-geometry") from None
    if not ok:
        raise Refusal("degenerate-geometry")
    Rcv, _ = cv2.Rodrigues(rvec)
    S = (-Rcv.T @ tvec).ravel()
    R = Rcv.T @ Fm
    published = R.T if REG[name]["transpose"] else R
    ang, _ = angles_of(name, published)
    fwd = getattr(COL, f"image_from_object_{name.replace('-', '_')}")
    v = np.array([obs[i] - np.array(fwd(*S, *ang, f, x0, y0, *p)) for i, p in enumerate(P)]).ravel()
    r = 2 * len(P) - 6
    out = {"X_S": S[0], "Y_S": S[1], "Z_S": S[2], "sigma0": float(np.sqrt(v @ v / r)) if r > 0 else 0.0}
    out.update({k: np.degrees(a) for k, a in zip(REG[name]["angles"], ang)})
    return out


if __name__ == "__main__":
    method = sys.argv[1] if len(sys.argv) > 1 else "iterative"
    raise SystemExit(serve({"resection": lambda inp: solve(inp, method), "separate": lambda inp: solve(inp, method)}))
