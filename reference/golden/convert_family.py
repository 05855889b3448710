"""The golden family ``convert``: a pose from one profile (reference/profiles) to another.

Inputs: ``from``, ``to`` (profile names), ``rotation`` (the source's representation: 3 angles in
the source profile's unit, 9 matrix entries by rows, a rotation vector in radians, or a
quaternion in the profile's order) and ``position`` (the source's centre or translation).
Expected fields: ``m11`` … ``m33`` the target's published matrix, ``p1`` … ``p3`` its position
(centre or translation, as the target gives it), and by the target's representation
``angle1`` … ``angle3`` (degrees, the principal solution, with ``gimbal`` the determined
combination or ""), ``r1`` … ``r3`` (the canonical rotation vector, θ ∈ [0, π]) or ``q1`` … ``q4``
(the canonical quaternion in the target's order, scalar part > 0).
"""

from __future__ import annotations

import itertools
from fractions import Fraction

import mpmath

from ..profiles import profiles


def _cv():
    from .. import convert   # imported when a convert case is computed or drawn, not when the golden package loads
    return convert
UNITS = {**{f"m{i}{j}": "1" for i in (1, 2, 3) for j in (1, 2, 3)}, "p1": "m", "p2": "m", "p3": "m",
         "angle1": "angle", "angle2": "angle", "angle3": "angle", "gimbal": "text",
         "r1": "1", "r2": "1", "r3": "1", "q1": "1", "q2": "1", "q3": "1", "q4": "1"}
INPUT_TEXT = ("`from`, `to` profile names (reference/profiles, `eo-reference conventions profiles`); `rotation` the "
              "source's rotation in its representation (3 angles in the source profile's unit, 9 matrix entries by rows, "
              "a rotation vector in radians, or a quaternion in the profile's order); `position` the source's camera centre "
              "or translation t = −R·C (m). Fields: `m11`…`m33` the target's published matrix, `p1`…`p3` its position, "
              "and `angle1`…`angle3` (degrees) with `gimbal`, or `r1`…`r3` (canonical rotation vector), or `q1`…`q4` "
              "(canonical quaternion, scalar part > 0, in the target's order)")
_NUM = {"type": "string", "pattern": r"^-?[0-9]+(\.[0-9]+)?([eE][-+]?[0-9]+)?$"}
INPUT_SCHEMA = {"type": "object", "additionalProperties": False, "required": ["from", "to", "rotation", "position"],
                "properties": {"from": {"type": "string"}, "to": {"type": "string"},
                               "rotation": {"type": "array", "items": _NUM, "minItems": 1, "maxItems": 9},
                               "position": {"type": "array", "items": _NUM, "minItems": 3, "maxItems": 3}}}


def compute(inp: dict) -> dict:
    cv = _cv()
    source, target = cv.profile(inp["from"]), cv.profile(inp["to"])
    values = cv.parse_rotation(source, inp["rotation"])
    position = [cv.parse_decimal(t, f"position[{i}]") for i, t in enumerate(inp["position"])]
    pose = cv.convert_exact(source, target, values, position)["pose"]
    out = {f"m{i + 1}{j + 1}": pose["matrix"][i][j] for i in range(3) for j in range(3)}
    out.update({f"p{i + 1}": v for i, v in enumerate(pose["position"])})
    if pose["representation"] == "euler":
        out.update({f"angle{i + 1}": a["deg"] for i, a in enumerate(pose["solutions"][0])})
        out["gimbal"] = pose["gimbal_lock"] or ""
    elif pose["representation"] == "rotation-vector":
        out.update({f"r{i + 1}": v for i, v in enumerate(pose["rotation_vector"])})
    elif pose["representation"] == "quaternion":
        out.update({f"q{i + 1}": v for i, v in enumerate(pose["quaternion"])})
    return out


def _dec(n: int, places: int) -> str:
    sign = "-" if n < 0 else ""
    n = abs(n)
    return f"{sign}{n // 10**places}.{n % 10**places:0{places}d}"


def _unit_quaternion(v):
    with mpmath.workdps(40):
        n = mpmath.sqrt(sum(mpmath.mpf(x) ** 2 for x in v))
        return [mpmath.nstr(mpmath.mpf(x) / n, 15, min_fixed=-20, max_fixed=20) for x in v]


def _rotation(p: dict, draw_int) -> list[str]:
    kind = p["representation"]
    if kind == "euler":
        scale = {"deg": 1, "gon": Fraction(400, 360), "rad": Fraction(3141592653589793, 10**15 * 180)}[p["unit"]]
        lim = (179_000_000, 89_000_000, 179_000_000)
        return [_dec(int(draw_int(-m, m) * scale), 6) for m in lim]
    if kind == "rotation-vector":
        return [_dec(draw_int(-1_500_000, 1_500_000), 6) for _ in range(3)]
    if kind == "quaternion":
        q = _unit_quaternion([draw_int(-1000, 1000) or 1 for _ in range(4)])
        return q
    cv = _cv()
    # a matrix: diag(1, −1, −1)·M_Wolf of drawn angles, rounded to 15 digits (nearest_rotation takes it back)
    ang = [draw_int(-170_000, 170_000) for _ in range(3)]
    with mpmath.workdps(40):
        R = cv.rotation.matrix_from_angles("wolf-opk", [mpmath.mpf(a) / 1000 * mpmath.pi / 180 for a in ang])
        R = [[-v if i > 0 else v for v in row] for i, row in enumerate(R)]
        return [mpmath.nstr(v, 15, min_fixed=-20, max_fixed=20) for row in R for v in row]


def draw_case(d) -> tuple[dict, list[str]]:
    """Drawn case k (``d`` is eo_reference.golden.strategies.Draw: a pure function of (family, k))."""
    names = tuple(profiles())
    src = d.choice(names)
    dst = d.choice(names)
    rot = _rotation(profiles()[src], d.integer)
    pos = [_dec(d.integer(-2_000_000_000, 2_000_000_000), 4) for _ in range(3)]
    return {"from": src, "position": pos, "rotation": rot, "to": dst}, ["random", "generic"]   # keys in line order


def _fixed_rotation(p: dict, kind: str = "plain") -> list[str]:
    rep = p["representation"]
    if rep == "euler":
        unit = p["unit"]
        cv = _cv()
        proper = cv.rotation.ALL[cv.convention_name(p)]["extraction"]["proper"]
        deg = {"plain": ("12.5", "-7.25", "131"), "gimbal": ("30", "90", "-20"), "kappa180": ("10", "5", "179.999999"),
               "kappa-180": ("10", "5", "-179.999999")}[kind]
        if proper and kind == "gimbal":
            deg = ("30", "0", "-20")    # proper Euler: the poles of the middle angle are 0 and 180
        if unit == "gon":   # 9 decimals of gon; the gimbal pole 90° = 100 gon stays exact
            return [_dec(round(Fraction(d) * 400 / 360 * 10**9), 9) for d in deg]
        if unit == "rad":
            return [_dec(round(Fraction(d) * 3141592653589793 / 180 / 10**6), 9) for d in deg]
        return list(deg)
    if rep == "rotation-vector":
        return ["0.3", "-0.2", "1.1"]
    if rep == "quaternion":
        q = {"plain": ["0.2", "0.4", "0.4", "0.8"], "negative": ["-0.2", "-0.4", "-0.4", "-0.8"],
             "half-turn": ["0", "0.6", "0", "0.8"]}.get(kind, ["0.2", "0.4", "0.4", "0.8"])
        return q if p["quaternion"] == "hamilton-wxyz" else q[1:] + q[:1]
    return ["0.36", "0.48", "-0.8", "-0.8", "0.6", "0", "0.48", "0.64", "0.6"]


def named() -> list:
    out = []
    pos = ["1200.5", "-340.25", "812"]
    NAMES = tuple(profiles())
    for src, dst in itertools.product(NAMES, NAMES):   # every ordered pair, the identity pairs included
        out.append(({"from": src, "to": dst, "rotation": _fixed_rotation(profiles()[src]), "position": pos}, ["pair"]))
    for src in NAMES:
        p = profiles()[src]
        if p["representation"] == "euler":
            for dst in ("wolf-opk", "colmap", "opencv-rvec"):
                out.append(({"from": src, "to": dst, "rotation": _fixed_rotation(p, "gimbal"), "position": pos},
                            ["boundary", "gimbal-lock"]))
                for k in ("kappa180", "kappa-180"):
                    out.append(({"from": src, "to": dst, "rotation": _fixed_rotation(p, k), "position": pos},
                                ["boundary", "kappa-near-180"]))
        if p["representation"] == "quaternion":
            for dst in ("wolf-opk", "opencv-rvec", "metashape-ypr"):
                out.append(({"from": src, "to": dst, "rotation": _fixed_rotation(p, "negative"), "position": pos},
                            ["boundary", "quaternion-sign"]))
                out.append(({"from": src, "to": dst, "rotation": _fixed_rotation(p, "half-turn"), "position": pos},
                            ["boundary", "quaternion-sign", "half-turn"]))
    for dst in NAMES:   # a gimbal-locked target (wolf-opk's φ = 90°) in every other profile
        out.append(({"from": "wolf-opk", "to": dst, "rotation": ["20", "90", "35"], "position": pos}, ["boundary", "gimbal-lock"]))
    out.append(({"from": "colmap", "to": "wolf-opk", "rotation": ["1", "1", "0", "0"], "position": pos},
                ["expected-error", "error:not-rotation"], "not a unit quaternion"))
    out.append(({"from": "nosuch", "to": "wolf-opk", "rotation": ["1", "2", "3"], "position": pos},
                ["expected-error", "error:unknown-convention"], "is not a profile"))
    out.append(({"from": "wolf-opk", "to": "colmap", "rotation": ["1", "2"], "position": pos},
                ["expected-error", "error:usage"], "takes 3 rotation numbers"))
    # inputs in the drawn cases' key order (sorted), the order in which generate and verify perturb them
    return [(dict(sorted(item[0].items())),) + tuple(item[1:]) for item in out]
