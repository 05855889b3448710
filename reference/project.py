"""``eo-reference project``: collinearity object → image and image → object on a plane (lecture Q5–Q6).

Conventions
-----------
* Case file (JSON, numbers as decimal strings)::

    {"kind": "projection", "convention": "lecture-first-system",
     "camera": {"f": "153.24", "x0": "0", "y0": "0"},
     "pose": {"position": ["X_S", "Y_S", "Z_S"], "angles": ["a1", "a2", "a3"]}, "angle_unit": "dms",
     "object_points": [{"id": "1", "xyz": ["X", "Y", "Z"]}],
     "image_points": [{"id": "a", "xy": ["x", "y"], "plane": "Z of the plane"}]}

  ``plane`` is the object coordinate along the convention's plane axis (Z for the aerial
  conventions, Y — the façade — for photo-theodolite).
* Lecture Q6: each image point also gets (x⁰, y⁰), its place on the untilted (horizontal) image
  of the same bundle, x⁰ = −f·X′/Z′, y⁰ = −f·Y′/Z′ (X = H·x⁰/f over flat ground).
* The rotation R (object ← camera) is the registry's matrix (transposed when the convention
  publishes image ← object).  Forward: the camera vector r = Rᵀ·(P − S), x − x0 = depth_sign·f·r_ξ/r_depth
  (lecture Q5 inverse formulas, x − x0 = −f·X*/Z* for the aerial system).  Inverse: the ray
  d = R·(x − x0, y − y0, ∓f) meets the plane: P = S + (c − S_plane)/d_plane · d (lecture Q5).
  tests/test_coursework.py holds both against the SymPy-generated collinearity functions.
"""

from __future__ import annotations

import mpmath
from mpmath import mp

from . import casefile, rotation
from .angles import parse_angle
from .catalogue import Catalogue
from .errors import EOError
from .numbers import parse_decimal
from .precision import certify, to_mpf
from .steps import Rounding, certified_render, exact_decimal, steps_text

_N = {"type": "string"}
_T = {"type": "array", "items": _N, "minItems": 3, "maxItems": 3}
SCHEMA = {
    "type": "object", "additionalProperties": False, "required": ["kind", "convention", "camera", "pose"],
    "properties": {
        "kind": {"const": "projection"}, "convention": {"type": "string"},
        "camera": {"type": "object", "additionalProperties": False, "required": ["f"],
                   "properties": {"f": _N, "x0": _N, "y0": _N}},
        "pose": {"type": "object", "additionalProperties": False, "required": ["position", "angles"],
                 "properties": {"position": _T, "angles": _T}},
        "angle_unit": {"enum": ["dms", "deg", "rad", "gon"]},
        "object_points": {"type": "array", "items": {"type": "object", "additionalProperties": False,
                          "required": ["id", "xyz"], "properties": {"id": {"type": "string"}, "xyz": _T}}},
        "image_points": {"type": "array", "items": {"type": "object", "additionalProperties": False,
                         "required": ["id", "xy", "plane"],
                         "properties": {"id": {"type": "string"}, "plane": _N,
                                        "xy": {"type": "array", "items": _N, "minItems": 2, "maxItems": 2}}}},
    },
}


def read_case(data) -> dict:
    casefile.validate(data, SCHEMA)
    conv = rotation.convention(data["convention"])
    if conv["camera"] is None:
        raise EOError("bad-case", f"convention: {data['convention']!r} has no camera model")
    unit = data.get("angle_unit", "dms")
    cam = data["camera"]
    return {
        "convention": data["convention"], "conv": conv,
        "f": parse_decimal(cam["f"], "camera.f"), "x0": parse_decimal(cam.get("x0", "0"), "camera.x0"),
        "y0": parse_decimal(cam.get("y0", "0"), "camera.y0"),
        "S": tuple(parse_decimal(v, f"pose.position[{i}]") for i, v in enumerate(data["pose"]["position"])),
        "angles": tuple(parse_angle(a, unit, f"pose.angles[{i}]") for i, a in enumerate(data["pose"]["angles"])),
        "objects": [(p["id"], tuple(parse_decimal(v, f"object_points[{i}].xyz") for v in p["xyz"]))
                    for i, p in enumerate(data.get("object_points", []))],
        "images": [(p["id"], tuple(parse_decimal(v, f"image_points[{i}].xy") for v in p["xy"]),
                    parse_decimal(p["plane"], f"image_points[{i}].plane")) for i, p in enumerate(data.get("image_points", []))],
    }


def object_rotation(case) -> list[list]:
    """R, object ← camera, at the working precision."""
    M = rotation.matrix_from_angles(case["convention"], [a.radians() for a in case["angles"]])
    return [[M[j][i] for j in range(3)] for i in range(3)] if case["conv"]["transpose"] else [list(r) for r in M]


def forward_one(case, R, P):
    """(x, y, r) of object point P: r = Rᵀ(P − S) the camera vector."""
    cam = case["conv"]["camera"]
    S = [to_mpf(v) for v in case["S"]]
    d = [to_mpf(P[i]) - S[i] for i in range(3)]
    r = [mpmath.fsum(R[j][i] * d[j] for j in range(3)) for i in range(3)]
    if cam["depth_sign"] * r[cam["depth"]] <= 0:
        raise EOError("degenerate-geometry", "the object point lies behind the camera")
    k = cam["depth_sign"] * to_mpf(case["f"]) / r[cam["depth"]]
    return to_mpf(case["x0"]) + k * r[cam["xi"]], to_mpf(case["y0"]) + k * r[cam["eta"]], d, r


def inverse_one(case, R, xy, plane):
    cam = case["conv"]["camera"]
    c = [mpmath.mpf(0)] * 3
    c[cam["xi"]] = to_mpf(xy[0]) - to_mpf(case["x0"])
    c[cam["eta"]] = to_mpf(xy[1]) - to_mpf(case["y0"])
    c[cam["depth"]] = cam["depth_sign"] * to_mpf(case["f"])
    ray = [mpmath.fsum(R[i][j] * c[j] for j in range(3)) for i in range(3)]
    a = cam["plane_axis"]
    S = [to_mpf(v) for v in case["S"]]
    tiny = mpmath.mpf(10) ** (-(mp.dps // 2))
    if abs(ray[a]) <= tiny * mpmath.sqrt(mpmath.fsum(v * v for v in ray)):
        raise EOError("degenerate-geometry", "the image ray runs parallel to the plane")
    t = (to_mpf(plane) - S[a]) / ray[a]
    if t <= 0:
        raise EOError("degenerate-geometry", "the plane lies behind the camera along this ray")
    return [S[i] + t * ray[i] for i in range(3)], c, ray, t


def horizontal_one(case, ray):
    """Lecture Q6: (x⁰, y⁰) on the untilted image of the same bundle — x⁰ = −f·X′/Z′, y⁰ = −f·Y′/Z′
    for the aerial system (generally depth_sign·f·ray_ξ/ray_depth)."""
    cam = case["conv"]["camera"]
    k = cam["depth_sign"] * to_mpf(case["f"]) / ray[cam["depth"]]
    return k * ray[cam["xi"]], k * ray[cam["eta"]]


def compute(case) -> dict:
    R = object_rotation(case)
    out = {"rotation_object_from_camera": [list(r) for r in R], "image": {}, "object": {}, "horizontal": {}}
    names = case["conv"]["camera"]["image_names"]
    for pid, P in case["objects"]:
        x, y, _, _ = forward_one(case, R, P)
        out["image"][pid] = {names[0]: x, names[1]: y}
    for pid, xy, plane in case["images"]:
        P, _, ray, _ = inverse_one(case, R, xy, plane)
        out["object"][pid] = dict(zip("XYZ", P))
        h = horizontal_one(case, ray)
        out["horizontal"][pid] = {f"{names[0]}0": h[0], f"{names[1]}0": h[1]}
    return out


def project_steps(case, lang: str, rounding: Rounding) -> dict:
    cat = Catalogue(lang)
    places = rounding.places if rounding.mode == "places" else 6
    lecture = case["convention"] == "lecture-first-system"
    labels = ["a1", "a2", "a3", "b1", "b2", "b3", "c1", "c2", "c3"] if lecture else \
        [f"r{i}{j}" for i in range(1, 4) for j in range(1, 4)]
    names = case["conv"]["camera"]["image_names"]

    def build():
        R = object_rotation(case)
        recs = []
        ent = ", ".join(f"{labels[3 * i + j]} = {cat.num(R[i][j], 9)}" for i in range(3) for j in range(3))
        recs.append(_rec(cat, "matrix", conv=case["convention"], entries=ent))
        for pid, P in case["objects"]:
            x, y, d, r = forward_one(case, R, P)
            recs.append(_rec(cat, "forward", id=pid,
                             d=", ".join(f"Δ{a} = {cat.num(v, places)}" for a, v in zip("XYZ", d)),
                             r=", ".join(f"{a}* = {cat.num(v, places)}" for a, v in zip("XYZ", r)),
                             x=f"{names[0]} = {cat.num(x, places)}", y=f"{names[1]} = {cat.num(y, places)}"))
        for pid, xy, plane in case["images"]:
            P, c, ray, t = inverse_one(case, R, xy, plane)
            recs.append(_rec(cat, "inverse", id=pid, plane=cat.point(exact_decimal(plane)),
                             c=", ".join(cat.num(v, places) for v in c),
                             ray=", ".join(f"{a}′ = {cat.num(v, places)}" for a, v in zip("XYZ", ray)),
                             t=cat.num(t, places + 3),
                             P=", ".join(f"{a} = {cat.num(v, places)}" for a, v in zip("XYZ", P))))
            h = horizontal_one(case, ray)
            recs.append(_rec(cat, "horizontal", id=pid, x=cat.num(h[0], places), y=cat.num(h[1], places)))
        return recs

    recs = certified_render(build)
    return {"lang": lang, "round": rounding.mode, "steps": recs, "text": steps_text(recs, cat, cat.t("proj.heading", conv=case["convention"]))}


def _rec(cat, key, **fields):
    return {"key": key, "ref": cat.t(f"proj.{key}.ref"), "title": cat.t(f"proj.{key}.title", **fields),
            "formula": cat.t(f"proj.{key}.formula"), "substitution": cat.t(f"proj.{key}.sub", **fields), "results": []}


def command(args) -> tuple[dict, str]:
    from .output import render
    from . import steps

    case = read_case(casefile.read_json(args.input))
    if not case["objects"] and not case["images"]:
        raise EOError("bad-case", "object_points, image_points: give at least one point to project")
    result = render(certify(lambda: compute(case), args.digits))
    data = {"convention": case["convention"], **result}
    lines = [f"{pid}: " + ", ".join(f"{k} = {v}" for k, v in xy.items()) for pid, xy in result["image"].items()]
    lines += [f"{pid}: " + ", ".join(f"{k} = {v}" for k, v in P.items()) for pid, P in result["object"].items()]
    lines += [f"{pid} (horizontal image, lecture Q6): " + ", ".join(f"{k} = {v}" for k, v in h.items())
              for pid, h in result["horizontal"].items()]
    return steps.attach(args, data, "\n".join(lines), lambda r: project_steps(case, args.lang, r))
