"""A complete float64 implementation of every golden family, from the numpy twin of the generated code.

This is a candidate, judged by the oracle (``eo-reference conform``); it imports nothing from
reference/.  Inputs are read as Python floats (the correctly rounded binary64 of each decimal);
outputs are returned as floats and written in ``float.hex`` spelling.  Text (DMS) is handled
with exact rationals, as any careful float implementation would for a text format.
"""

from __future__ import annotations

import re
from fractions import Fraction
from itertools import combinations

import numpy as np

from .._generated import collinearity as COL
from .._generated import resection as RES
from .._generated import rotation as ROT
from .._generated import telescope as TEL
from ..protocol import Refusal

REG = ROT.REGISTRY


def _f(text) -> float:
    return float(text)


def _rad(deg) -> float:
    return np.radians(_f(deg))


# ---- dms ---------------------------------------------------------------------------------
_DMS = re.compile(r"""^([+-]?)(\d+)(?:[.,](\d+))?\s*(?:°|d)\s*(?:(\d+)(?:[.,](\d+))?\s*(?:'|′|m)\s*
                      (?:(\d+)(?:[.,](\d+))?\s*(?:"|″|s)(?:[.,](\d+))?)?)?$""", re.X)
_SPACED = re.compile(r"^([+-]?)(\d+)\s+(\d+)(?:\s+(\d+)(?:[.,](\d+))?)?$")


def _q(whole, frac):
    frac = frac or ""
    return Fraction(int(whole + frac), 10 ** len(frac))


def parse_dms(text: str) -> Fraction:
    t = text.strip()
    m = _DMS.match(t)
    if m:
        sign, d, df, mi, mf, s, sf, sf2 = m.groups()
        if (df and mi is not None) or (mf and s is not None) or (sf and sf2):
            raise Refusal("dms-syntax")
        sf = sf or sf2
    else:
        m = _SPACED.match(t)
        if not m:
            raise Refusal("dms-syntax")
        sign, d, mi, s, sf = m.groups()
        df = mf = None
    deg = _q(d, df)
    mins = _q(mi, mf) if mi is not None else Fraction(0)
    secs = _q(s, sf) if s is not None else Fraction(0)
    if mins >= 60 or secs >= 60:
        raise Refusal("dms-syntax")
    v = deg + mins / 60 + secs / 3600
    return -v if sign == "-" else v


def format_dms(deg: Fraction, places: int, normalise: bool) -> str:
    scale = 10**places
    total = deg * 3600 * scale
    q, r = divmod(total.numerator, total.denominator)
    if 2 * r > total.denominator or (2 * r == total.denominator and q % 2):
        q += 1
    if normalise:
        q %= 360 * 3600 * scale
    sign = "-" if q < 0 else ""
    q = abs(q)
    whole, frac = divmod(q, scale)
    d, rem = divmod(whole, 3600)
    mi, s = divmod(rem, 60)
    tail = f".{str(frac).rjust(places, '0')}" if places else ""
    return f"{sign}{d}°{mi:02d}'{s:02d}{tail}\""


def dms(inp):
    deg = parse_dms(inp["text"])
    return {"deg": float(deg), "dms": format_dms(deg, int(inp["places"]), bool(inp["normalise"]))}


# ---- direction ---------------------------------------------------------------------------
def direction_of(dx: float, dy: float):
    if dx == 0 and dy == 0:
        raise Refusal("undefined-direction")
    if dy == 0:
        return (0.0, "I", 0.0, "+X") if dx > 0 else (0.0, "III", 180.0, "-X")
    if dx == 0:
        return (90.0, "II", 90.0, "+Y") if dy > 0 else (90.0, "IV", 270.0, "-Y")
    r = np.degrees(np.arctan(abs(dy) / abs(dx)))
    if dx > 0 and dy > 0:
        return r, "I", r, None
    if dx < 0 < dy:
        return r, "II", 180.0 - r, None
    if dx < 0 and dy < 0:
        return r, "III", 180.0 + r, None
    return r, "IV", 360.0 - r, None


def direction(inp):
    r, quarter, d, axis = direction_of(_f(inp["dX"]), _f(inp["dY"]))
    return {"rhumb": r, "direction": d, "quarter": quarter, "axis": axis or ""}


# ---- plane, nadir -------------------------------------------------------------------------
#: the rank test on the centred points' singular values s0 ≥ s1 ≥ s2: coincident when s0 ≤ 1e-12 of the coordinates'
#: size, collinear when s1 ≤ RANK_RTOL·s0.  float64 leaves an exactly collinear set at s1 ≈ n·eps·s0 (~1e-15·s0,
#: whatever LAPACK kernels numpy's OpenBLAS picks on the CPU); the thinnest plane of the golden data has s1 ≈ 3e-7·s0.  (The eigenvalues of
#: the scatter matrix, the squares, were tested against 1e-24 before: an exact collinear set's noise there,
#: ~1e-17, sat above that on one machine and below it on another, with the same numpy.)
RANK_RTOL = 1e-10


def fit_plane(points: np.ndarray, towards: np.ndarray):
    if len(points) < 3:
        raise Refusal("too-few-points")
    c = points.mean(axis=0)
    d = points - c
    s = np.linalg.svd(d, compute_uv=False)
    if s[0] <= 1e-12 * max(1.0, float(np.abs(points).max())):
        raise Refusal("degenerate-plane")
    if s[1] <= s[0] * RANK_RTOL:
        raise Refusal("degenerate-plane")
    # the normal: the scatter matrix's eigenvector (on the golden camera-near-plane cases it is the more accurate of
    # the two here, ~1e-16 against the SVD's ~5e-15, and those cases' angles amplify the normal's error)
    _, V = np.linalg.eigh(d.T @ d)
    n = V[:, 0] / np.linalg.norm(V[:, 0])
    D = -float(n @ c)
    if n @ towards + D < 0:
        n, D = -n, -D
    return n, D


def plane(inp):
    P = np.array([[_f(v) for v in p] for p in inp["points"]])
    n, D = fit_plane(P, np.array([_f(v) for v in inp["towards"]]))
    return {"A": n[0], "B": n[1], "C": n[2], "D": D, "max_abs_residual": float(np.abs(P @ n + D).max())}


def nadir(inp):
    A, B, C, D = (_f(v) for v in inp["plane"])
    norm = np.sqrt(A * A + B * B + C * C)
    if norm == 0:
        raise Refusal("degenerate-plane")
    n = np.array([A, B, C]) / norm
    P = np.array([_f(v) for v in inp["point"]])
    l = float(n @ P + D / norm)
    N = P - n * l
    return {"distance": l, "X": N[0], "Y": N[1], "Z": N[2]}


# ---- tacheometer ----------------------------------------------------------------------------
def _angle_deg(text, unit):
    if unit == "dms":
        return float(parse_dms(text))
    v = _f(text)
    return v * 0.9 if unit == "gon" else v


def _unique_ids(points):
    if len({p["id"] for p in points}) != len(points):
        raise Refusal("bad-case")          # a case file with a repeated point id is malformed


def tacheometer(inp):
    _unique_ids(inp["control_points"])
    unit = inp.get("angle_unit", "dms")
    P = np.array([[_f(v) for v in p["xyz"]] for p in inp["control_points"]])
    gamma = np.radians(_angle_deg(inp["horizontal_angle"], unit))
    theta = _angle_deg(inp["zenith_distance"], unit)
    if not 0 < theta < 180:
        raise Refusal("out-of-range")
    nu = np.radians(_angle_deg(inp["zenith_place"], unit) - theta)
    if inp.get("camera_centre") is not None:
        S = np.array([_f(v) for v in inp["camera_centre"]])
    else:
        station = np.array([_f(v) for v in inp.get("station", ["0", "0", "0"])])
        S = station + np.array(TEL.camera_offset(gamma, nu, *(_f(v) for v in inp["camera_offset"])))
    n, D = fit_plane(P, S)
    l = float(n @ S + D)
    if l <= 1e-12 * max(1.0, float(np.abs(P).max())):
        raise Refusal("camera-on-plane")
    N = S - n * l
    dX, dY = N[0] - S[0], N[1] - S[1]
    if np.hypot(dX, dY) <= l * 1e-12:
        raise Refusal("undefined-direction")
    r, quarter, gY, _ = direction_of(dX, dY)
    gYV = (np.degrees(gamma) - gY) % 360.0
    cal = inp["calibration"]
    alpha = (gYV + _angle_deg(cal["d_alpha"], unit)) % 360.0
    nu_deg = np.degrees(nu)
    return {"X_S": S[0], "Y_S": S[1], "Z_S": S[2], "X_N": N[0], "Y_N": N[1], "Z_N": N[2], "distance": l,
            "rhumb": r, "gamma_Y": gY, "gamma_YV": gYV, "alpha": alpha, "nu": nu_deg,
            "omega": nu_deg - _angle_deg(cal["d_omega"], unit), "kappa": _angle_deg(cal["d_kappa"], unit),
            "quarter": quarter}


# ---- rotation -------------------------------------------------------------------------------
def matrix_of(name: str, rad) -> np.ndarray:
    if name not in REG:
        raise Refusal("unknown-convention")
    fn = getattr(ROT, REG[name]["matrix_function"])
    return np.array(fn(*rad), dtype=float)


_ALL = {**REG, **ROT.PROFILE_REGISTRY}   # the registry and the profiles' own conventions


def angles_of(name: str, M: np.ndarray):
    """Principal solution (radians) and the gimbal-lock label, by the registry's extraction recipe."""
    e = _ALL[name]["extraction"]

    def entry(spec):
        r, k, s = spec
        return s * M[r, k]

    m = entry(e["middle"])
    s1, c1 = entry(e["first"][0]), entry(e["first"][1])
    s3, c3 = entry(e["third"][0]), entry(e["third"][1])
    g = np.hypot(s1, c1)
    if g > 1e-12:
        t2 = np.arctan2(g, m) if e["proper"] else np.arctan2(m, g)
        return (np.arctan2(s1, c1), t2, np.arctan2(s3, c3)), ""
    pole = 0 if m > 0 else 1
    t2 = (0.0 if pole == 0 else np.pi) if e["proper"] else (np.pi / 2 if pole == 0 else -np.pi / 2)
    ls, lc = e["lock_first"][pole]
    a, _, c = _ALL[name]["angles"]
    k = e["lock_combination"][pole]
    return (np.arctan2(entry(ls), entry(lc)), t2, 0.0), f"{a} {'+' if k > 0 else '−'} {c}"


def rotation(inp):
    name = inp["convention"]
    if inp["mode"] == "angles-to-matrix":
        M = matrix_of(name, [_rad(a) for a in inp["angles"]])
        return {f"m{i + 1}{j + 1}": M[i, j] for i in range(3) for j in range(3)}
    if name not in REG:
        raise Refusal("unknown-convention")
    M = np.array([[_f(v) for v in row] for row in inp["matrix"]])
    if np.abs(M.T @ M - np.eye(3)).max() > 1e-9 or np.linalg.det(M) <= 0:
        raise Refusal("not-rotation")
    (a1, a2, a3), lock = angles_of(name, M)
    return {"angle1": np.degrees(a1), "angle2": np.degrees(a2), "angle3": np.degrees(a3), "gimbal": lock}


# ---- collinearity, jacobian ------------------------------------------------------------------
def _camera(inp):
    name = inp["convention"]
    if name not in REG:
        raise Refusal("unknown-convention")
    if REG[name]["camera"] is None:
        raise Refusal("bad-case")
    cam = inp["camera"]
    S = [_f(v) for v in inp["position"]]
    ang = [_rad(a) for a in inp["angles"]]
    return name.replace("-", "_"), S, ang, _f(cam["f"]), _f(cam["x0"]), _f(cam["y0"])


def collinearity(inp):
    n, S, ang, f, x0, y0 = _camera(inp)
    if inp["mode"] == "object-to-image":
        x, y = getattr(COL, f"image_from_object_{n}")(*S, *ang, f, x0, y0, *(_f(v) for v in inp["object"]))
        return {"x": x, "y": y}
    X, Y, Z = getattr(COL, f"object_from_image_{n}")(*S, *ang, f, x0, y0, *(_f(v) for v in inp["image"]), _f(inp["plane"]))
    return {"X": X, "Y": Y, "Z": Z}


def jacobian(inp):
    n, S, ang, f, x0, y0 = _camera(inp)
    J = getattr(COL, f"image_D_params_{n}")(*S, *ang, f, x0, y0, *(_f(v) for v in inp["object"]))
    return {f"d{'xy'[r]}_d{p}": float(J[r][k]) for r in range(2) for k, p in enumerate(COL.PARAMETERS)}


# ---- resection --------------------------------------------------------------------------------
def _kabsch(H):
    U, _, Vt = np.linalg.svd(H)
    D = np.diag([1.0, 1.0, 1.0 if np.linalg.det(U @ Vt) > 0 else -1.0])
    return U @ D @ Vt


def _triad(A):
    u, w = A[1] - A[0], A[2] - A[0]
    e1 = u / np.linalg.norm(u)
    e3 = np.cross(u, w)
    e3 /= np.linalg.norm(e3)
    return np.column_stack([e1, np.cross(e3, e1), e3])


class Resection:
    def __init__(self, inp):
        name = inp["convention"]
        if name not in REG:
            raise Refusal("unknown-convention")
        self.reg = REG[name]
        if self.reg["camera"] is None:
            raise Refusal("bad-case")
        _unique_ids(inp["points"])
        self.name, self.n = name, name.replace("-", "_")
        cam = inp["camera"]
        self.f, self.x0, self.y0 = _f(cam["f"]), _f(cam.get("x0", "0")), _f(cam.get("y0", "0"))
        self.obs = np.array([[_f(v) for v in p["image"]] for p in inp["points"]])
        self.P = np.array([[_f(v) for v in p["object"]] for p in inp["points"]])
        if len(self.P) < 3:
            raise Refusal("too-few-points")
        d = self.P - self.P.mean(axis=0)
        sv = np.linalg.svd(d, compute_uv=False)
        if sv[0] <= 1e-12 * max(1.0, np.abs(self.P).max()) or sv[1] <= 1e-12 * sv[0]:
            raise Refusal("degenerate-geometry")
        self.fwd = getattr(COL, f"image_from_object_{self.n}")
        self.jac = getattr(COL, f"image_D_params_{self.n}")

    def rays(self):
        c = self.reg["camera"]
        out = []
        for x, y in self.obs:
            r = np.zeros(3)
            r[c["xi"]], r[c["eta"]], r[c["depth"]] = x - self.x0, y - self.y0, c["depth_sign"] * self.f
            out.append(r / np.linalg.norm(r))
        return np.array(out)

    def pose(self, R, S):
        published = R.T if self.reg["transpose"] else R
        ang, _ = angles_of(self.name, published)
        return np.array([*S, *ang])

    def residuals(self, p):
        return np.array([self.obs[i] - np.array(self.fwd(*p[:3], *p[3:6], self.f, self.x0, self.y0, *P))
                         for i, P in enumerate(self.P)]).ravel()

    def behind(self, p):
        R = matrix_of(self.name, p[3:6])
        R = R.T if self.reg["transpose"] else R
        c = self.reg["camera"]
        v = (self.P - p[:3]) @ R
        return int(np.sum(c["depth_sign"] * v[:, c["depth"]] <= 0))

    def p3p(self, idx):
        j, P = self.rays()[list(idx)], self.P[list(idx)]
        a2, b2, c2 = np.sum((P[1] - P[2]) ** 2), np.sum((P[0] - P[2]) ** 2), np.sum((P[0] - P[1]) ** 2)
        ca, cb, cg = j[1] @ j[2], j[0] @ j[2], j[0] @ j[1]
        out = []
        for root in np.roots(RES.p3p_quartic(a2, b2, c2, ca, cb, cg)):
            if abs(root.imag) > 1e-8 * (1 + abs(root)) or root.real <= 0:
                continue
            v = root.real
            u = RES.p3p_u(a2, b2, c2, ca, cb, cg, v)[0]
            den = 1 + u * u - 2 * u * cg
            if u <= 0 or den <= 0:
                continue
            s1 = np.sqrt(c2 / den)
            Q = j * np.array([s1, u * s1, v * s1])[:, None]
            R = _triad(P) @ _triad(Q).T
            out.append(self.pose(R, P[0] - R @ Q[0]))
        return out

    def start(self):
        n = len(self.P)
        triples = sorted(combinations(range(min(n, 7)), 3),
                         key=lambda t: -np.linalg.norm(np.cross(self.P[t[1]] - self.P[t[0]], self.P[t[2]] - self.P[t[0]])))[:4]
        cands = [p for t in triples for p in self.p3p(t)]
        if not cands:
            raise Refusal("degenerate-geometry")
        return min(cands, key=lambda p: (self.behind(p), float(np.sum(self.residuals(p) ** 2))))

    def gauss_newton(self, p):
        for _ in range(50):
            J = np.vstack([np.array(self.jac(*p[:3], *p[3:6], self.f, self.x0, self.y0, *P), dtype=float)[:, :6] for P in self.P])
            v = self.residuals(p)
            delta = np.linalg.lstsq(J, v, rcond=None)[0]
            p = p + delta
            if np.abs(delta).max() <= 1e-15 * (1 + np.abs(p).max()):
                break
        return p

    def outputs(self, p):
        if self.behind(p):
            raise Refusal("degenerate-geometry")
        R = matrix_of(self.name, p[3:6])
        ang, _ = angles_of(self.name, R)
        v = self.residuals(p)
        r = 2 * len(self.P) - 6
        out = {"X_S": p[0], "Y_S": p[1], "Z_S": p[2], "sigma0": float(np.sqrt(v @ v / r)) if r > 0 else 0.0}
        out.update({k: np.degrees(a) for k, a in zip(self.reg["angles"], ang)})
        return out


def resection(inp):
    res = Resection(inp)
    return res.outputs(res.gauss_newton(res.start()))


def separate(inp):
    res = Resection(inp)
    S = res.start()[:3].copy()
    rays = res.rays()
    pairs = list(combinations(range(len(res.P)), 2))
    for _ in range(50):
        rows, vals = [], []
        for a, b in pairs:
            F, gx, gy, gz = RES.q9_residual(*S, *res.P[a], *res.P[b], rays[a] @ rays[b])
            rows.append([gx, gy, gz])
            vals.append(-F)
        delta = np.linalg.lstsq(np.array(rows), np.array(vals), rcond=None)[0]
        S = S + delta
        if np.abs(delta).max() <= 1e-15 * (1 + np.abs(S).max()):
            break
    U = (res.P - S) / np.linalg.norm(res.P - S, axis=1)[:, None]
    R = _kabsch(U.T @ rays)
    return res.outputs(res.pose(R, S))


FAMILIES = {"dms": dms, "direction": direction, "plane": plane, "nadir": nadir, "tacheometer": tacheometer,
            "rotation": rotation, "collinearity": collinearity, "jacobian": jacobian, "resection": resection,
            "separate": separate}
from .convert import convert as _convert  # noqa: E402  (the convert family: candidates/numpy_f64/convert.py)
FAMILIES["convert"] = _convert
