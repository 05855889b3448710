"""Hypothesis strategies and named cases for the golden families.

Every strategy draws integers only and spells them as decimal strings, so a case's inputs are
exact and reproducible.  ``named(family)`` lists the hand-picked categories a reader can find
by tag: boundaries (quarter edges and axes, azimuth wrap at 0°/360°, DMS carries, ω → ±90°,
gimbal lock, κ near ±180°), near-degenerate geometry, the seeds' own examples, and
expected-error cases.  Each drawn or named item is ``(inputs, tags)``.
"""

from __future__ import annotations

import mpmath
from hypothesis import strategies as st

from .. import paper, rotation
from .._generated import collinearity as gen

CAMERAS = tuple(gen.CAMERA_CONVENTIONS)


def _round_trig(fn, degrees, scale: int) -> int:
    """round(scale·fn(degrees)) computed with mpmath (no binary float even when choosing inputs)."""
    with mpmath.workdps(30):
        return int(mpmath.nint(scale * fn(mpmath.mpf(degrees) * mpmath.pi / 180)))


def dec(n: int, places: int) -> str:
    """The decimal text of n·10^-places."""
    sign = "-" if n < 0 else ""
    digits = str(abs(n)).rjust(places + 1, "0")
    return sign + (digits if places == 0 else digits[:-places] + "." + digits[-places:])


# ---- dms ----------------------------------------------------------------------------------
@st.composite
def dms(draw):
    d, m, s = draw(st.integers(0, 719)), draw(st.integers(0, 59)), draw(st.integers(0, 59))
    nfrac = draw(st.integers(0, 4))
    frac = str(draw(st.integers(0, 10**nfrac - 1))).rjust(nfrac, "0") if nfrac else ""
    style = draw(st.sampled_from(["seed", "marked", "spaced", "letters"]))
    sign = draw(st.sampled_from(["", "", "", "-"]))
    tail = f".{frac}" if frac else ""
    text = {"seed": f"{d}°{m:02d}'{s:02d}\"" + (f",{frac}" if frac else ""),
            "marked": f"{d}°{m:02d}'{s:02d}{tail}\"", "spaced": f"{d} {m} {s}{tail}",
            "letters": f"{d}d{m}m{s}{tail}s"}[style]
    inputs = {"text": sign + text, "places": str(draw(st.integers(0, 6))), "normalise": draw(st.booleans())}
    return inputs, ["random", f"style-{style}"]


def named_dms():
    out = [({"text": "0°00'59.9995\"", "places": "3", "normalise": False}, ["boundary", "dms-carry"]),
           ({"text": "0°59'59.99995\"", "places": "4", "normalise": False}, ["boundary", "dms-carry"]),
           ({"text": "359°59'59.9996\"", "places": "3", "normalise": True}, ["boundary", "dms-carry", "azimuth-wrap"]),
           ({"text": "359°59'59.9996\"", "places": "3", "normalise": False}, ["boundary", "dms-carry"]),
           ({"text": "-0°07'38.6\"", "places": "1", "normalise": False}, ["boundary", "negative"]),
           ({"text": "-10°00'00\"", "places": "0", "normalise": True}, ["boundary", "azimuth-wrap", "negative"])]
    for _, text in paper.TABLE_5 + paper.TABLE_6 + paper.TABLE_7:
        if "°" in text:
            out.append(({"text": text, "places": "3", "normalise": True}, ["seed-example", "paper"]))
    for bad in ("241°60'00\"", "241°20'60\"", "12 61", "abc", "1°2'3\",4,5", "241.5°20'"):
        out.append(({"text": bad, "places": "3", "normalise": False}, ["expected-error"]))
    return out


# ---- direction ----------------------------------------------------------------------------
@st.composite
def direction(draw):
    p = draw(st.integers(0, 6))
    return {"dX": dec(draw(st.integers(-10**9, 10**9)), p), "dY": dec(draw(st.integers(-10**9, 10**9)), p)}, ["random"]


def named_direction():
    out = []
    for dx, dy, tag in (("1", "0", "axis"), ("0", "1", "axis"), ("-1", "0", "axis"), ("0", "-1", "axis"),
                        ("1", "1", "quarter-edge"), ("-1", "1", "quarter-edge"), ("-1", "-1", "quarter-edge"),
                        ("1", "-1", "quarter-edge"), ("1", "-0.000000001", "azimuth-wrap"),
                        ("1", "0.000000001", "near-axis"), ("-0.000000001", "1", "near-axis"),
                        ("-5.141788", "-26.47739", "seed-example")):
        out.append(({"dX": dx, "dY": dy}, ["boundary", tag] if tag != "seed-example" else ["seed-example", "paper"]))
    out.append(({"dX": "0", "dY": "0"}, ["expected-error"]))
    return out


# ---- plane, nadir -------------------------------------------------------------------------
@st.composite
def plane(draw):
    """Points on a plane of random orientation (plus roughness), 3–8 of them, and a reference point."""
    n = draw(st.integers(3, 8))
    az, el = draw(st.integers(0, 359)), draw(st.integers(-80, 80))
    # plane basis from integer direction cosines (scaled), exact in decimal
    ce = _round_trig(mpmath.cos, el, 10**6)
    nx = _round_trig(mpmath.cos, az, ce) // 1000
    ny = _round_trig(mpmath.sin, az, ce) // 1000
    nz = _round_trig(mpmath.sin, el, 1000)
    u = (-ny, nx, 0) if (nx, ny) != (0, 0) else (1, 0, 0)
    w = (ny * u[2] - nz * u[1], nz * u[0] - nx * u[2], nx * u[1] - ny * u[0])
    pts = []
    anchors = [(-20, -20), (20, -15), (0, 25)]
    for i in range(n):
        a, b = anchors[i] if i < 3 else (draw(st.integers(-25, 25)), draw(st.integers(-25, 25)))
        rough = draw(st.integers(-8, 8))
        pts.append([dec(a * u[k] * 1000 // 1000 + b * w[k] // 1000 + rough * nx // 1000 + 7000 * k, 3) for k in range(3)])
    towards = [dec(nx * 30 + 7000 * k, 3) for k in range(3)]
    return {"points": pts, "towards": towards}, ["random"]


def named_plane():
    t1 = [[c.replace(",", ".") for c in xyz] for _, xyz in paper.TABLE_1]
    out = [({"points": t1, "towards": ["-0.002732", "-0.038100", "0.073941"]}, ["seed-example", "paper"]),
           ({"points": [["0", "0", "0"], ["1", "0", "0"], ["2", "0.000001", "0"]], "towards": ["0", "0", "1"]},
            ["near-degenerate", "nearly-collinear"]),
           ({"points": [["0", "0", "0"], ["10", "0", "0"], ["5", "0.001", "0"], ["7", "-0.001", "0"]], "towards": ["0", "0", "1"]},
            ["near-degenerate", "nearly-collinear"]),
           ({"points": [["0", "0", "0"], ["1", "1", "1"]], "towards": ["0", "0", "1"]}, ["expected-error"]),
           ({"points": [["0", "0", "0"], ["1", "1", "1"], ["2", "2", "2"]], "towards": ["0", "0", "1"]}, ["expected-error"]),
           ({"points": [["3", "3", "3"]] * 4, "towards": ["0", "0", "1"]}, ["expected-error"])]
    return out


@st.composite
def nadir(draw):
    coeffs = [dec(draw(st.integers(-10**7, 10**7)), 7) for _ in range(3)] + [dec(draw(st.integers(-10**8, 10**8)), 5)]
    point = [dec(draw(st.integers(-10**6, 10**6)), 4) for _ in range(3)]
    return {"plane": coeffs, "point": point}, ["random"]


def named_nadir():
    return [({"plane": [v.replace(",", ".") for _, v in paper.TABLE_2], "point": ["-0.002732", "-0.038100", "0.073941"]},
             ["seed-example", "paper"]),
            ({"plane": ["0", "0", "1", "0"], "point": ["1", "2", "0"]}, ["boundary", "point-on-plane"]),
            ({"plane": ["0", "0", "0", "1"], "point": ["1", "2", "3"]}, ["expected-error"])]


# ---- tacheometer --------------------------------------------------------------------------
@st.composite
def tacheometer(draw):
    az = draw(st.integers(0, 359_999))                  # façade normal azimuth, millidegrees
    dist = draw(st.integers(5_000, 60_000))             # mm
    c = _round_trig(mpmath.cos, mpmath.mpf(az) / 1000, 10**6)     # direction cosines · 10⁶
    s = _round_trig(mpmath.sin, mpmath.mpf(az) / 1000, 10**6)
    pts = []
    for i in range(draw(st.integers(3, 7))):
        along = draw(st.integers(-20_000, 20_000)) if i > 2 else (-15_000, 15_000, 0)[i]
        up = draw(st.integers(0, 12_000)) if i > 2 else (1_000, 2_000, 9_000)[i]
        rough = draw(st.integers(-8, 8))
        x = ((dist + rough) * c - along * s) // 10**6
        y = ((dist + rough) * s + along * c) // 10**6
        pts.append({"id": str(100 + i), "xyz": [dec(x, 3), dec(y, 3), dec(up, 3)]})
    gamma = draw(st.integers(0, 359_999))
    theta = draw(st.integers(60_000, 120_000))
    inputs = {
        "kind": "tacheometer", "control_points": pts, "station": ["0", "0", "0"],
        "camera_offset": [dec(draw(st.integers(0, 100_000)), 6), dec(draw(st.integers(-50_000, 50_000)), 6),
                          dec(draw(st.integers(0, 100_000)), 6)],
        "camera_centre": None, "angle_unit": "deg",
        "horizontal_angle": dec(gamma, 3), "zenith_distance": dec(theta, 3), "zenith_place": "90",
        "calibration": {k: dec(draw(st.integers(-1000, 1000)), 3) for k in ("d_alpha", "d_omega", "d_kappa")},
        "model": "additive",
    }
    return inputs, ["random"]


def named_tacheometer():
    base = paper.case_357_json()
    out = [(base, ["seed-example", "paper"])]
    for az in ("0", "90", "180", "270"):
        pts = [{"id": "1", "xyz": ["-20", "-5", "1"]}, {"id": "2", "xyz": ["-20", "5", "2"]}, {"id": "3", "xyz": ["-20", "0", "8"]}]
        rot = {"0": lambda x, y: (x, y), "90": lambda x, y: (-y, x), "180": lambda x, y: (-x, -y), "270": lambda x, y: (y, -x)}[az]
        for p in pts:
            x, y = rot(int(p["xyz"][0]), int(p["xyz"][1]))
            p["xyz"][:2] = [str(x), str(y)]
        d = dict(base, control_points=pts, camera_centre=["0", "0", "1.5"])
        out.append((d, ["boundary", "quarter-edge", "axis"]))
    wrap = dict(base, horizontal_angle="259°00'36.72\"")
    out.append((wrap, ["boundary", "azimuth-wrap"]))
    out.append((dict(base, zenith_distance="0°00'00\""), ["expected-error"]))
    on = dict(base, camera_centre=[v.replace(",", ".") for v in paper.TABLE_1[0][1]])
    out.append((on, ["expected-error"]))
    return out


# ---- rotation ------------------------------------------------------------------------------
NAMES = tuple(rotation.REGISTRY)


@st.composite
def rotation_angles(draw):
    name = draw(st.sampled_from(NAMES))
    ang = [dec(draw(st.integers(-180_000_000, 180_000_000)), 6) for _ in range(3)]
    return {"convention": name, "mode": "angles-to-matrix", "angles": ang}, ["random"]


def _matrix_text(name, angles_deg):
    import mpmath

    from ..precision import working_precision
    with working_precision(60):
        M = rotation.matrix_from_angles(name, [mpmath.mpf(a) * mpmath.pi / 180 for a in angles_deg])
        return [[mpmath.nstr(v, 40, min_fixed=-5, max_fixed=5) for v in row] for row in M]


@st.composite
def rotation_matrix(draw):
    name = draw(st.sampled_from(NAMES))
    ang = [dec(draw(st.integers(-179_000, 179_000)), 3) for _ in range(3)]
    return {"convention": name, "mode": "matrix-to-angles", "matrix": _matrix_text(name, ang)}, ["random", "inverse"]


def named_rotation():
    out = []
    for name in NAMES:
        proper = rotation.REGISTRY[name]["extraction"]["proper"]
        poles = ("0", "180") if proper else ("90", "-90")
        for pole in poles:
            out.append(({"convention": name, "mode": "angles-to-matrix", "angles": ["30", pole, "-20"]}, ["boundary", "gimbal-lock"]))
            out.append(({"convention": name, "mode": "matrix-to-angles", "matrix": _matrix_text(name, ["30", pole, "0"])},
                        ["boundary", "gimbal-lock", "inverse"]))
        out.append(({"convention": name, "mode": "angles-to-matrix", "angles": ["179.999999", "10", "-179.999999"]},
                    ["boundary", "kappa-near-180"]))
        near = "89.9999" if not proper else "0.0001"
        out.append(({"convention": name, "mode": "matrix-to-angles", "matrix": _matrix_text(name, ["10", near, "20"])},
                    ["near-degenerate", "near-gimbal-lock", "inverse"]))
    out.append(({"convention": "photo-theodolite", "mode": "angles-to-matrix", "angles": ["342.69616080647", "16.641", "0.23325"]},
                ["seed-example", "paper"]))
    out.append(({"convention": "nope", "mode": "angles-to-matrix", "angles": ["1", "2", "3"]}, ["expected-error"]))
    out.append(({"convention": "rzyx", "mode": "matrix-to-angles", "matrix": [["1", "0", "0"], ["0", "1", "0"], ["0", "0", "-1"]]},
                ["expected-error"]))
    out.append(({"convention": "rzyx", "mode": "matrix-to-angles", "matrix": [["1", "0.1", "0"], ["0", "1", "0"], ["0", "0", "1"]]},
                ["expected-error"]))
    return out


# ---- collinearity, jacobian ------------------------------------------------------------------
@st.composite
def pose(draw, name):
    if name == "photo-theodolite":
        ang = [dec(draw(st.integers(0, 359_999)), 3), dec(draw(st.integers(-60_000, 60_000)), 3), dec(draw(st.integers(-10_000, 10_000)), 3)]
        pos = [dec(draw(st.integers(-5000, 5000)), 3) for _ in range(2)] + [dec(draw(st.integers(0, 3000)), 3)]
        cam = {"f": "21", "x0": dec(draw(st.integers(-100, 100)), 3), "y0": dec(draw(st.integers(-100, 100)), 3)}
    else:
        ang = [dec(draw(st.integers(-6000, 6000)), 3), dec(draw(st.integers(-6000, 6000)), 3), dec(draw(st.integers(-180_000, 180_000)), 3)]
        pos = [dec(draw(st.integers(-10**6, 10**6)), 3) for _ in range(2)] + [dec(draw(st.integers(1_000_000, 3_000_000)), 3)]
        cam = {"f": "153.24", "x0": dec(draw(st.integers(-50, 50)), 3), "y0": dec(draw(st.integers(-50, 50)), 3)}
    return pos, ang, cam


def _object_in_front(name, pos, ang, cam, a, b, depth):
    """An object point on the ray through image offset (a, b) mm at the given depth (exact decimal text)."""
    import mpmath

    from ..precision import working_precision
    with working_precision(50):
        conv = rotation.REGISTRY[name]
        R = rotation.matrix_from_angles(name, [mpmath.mpf(v) * mpmath.pi / 180 for v in ang])
        R = [[R[j][i] for j in range(3)] for i in range(3)] if conv["transpose"] else R
        c = conv["camera"]
        ray = [mpmath.mpf(0)] * 3
        ray[c["xi"]], ray[c["eta"]], ray[c["depth"]] = mpmath.mpf(a), mpmath.mpf(b), c["depth_sign"] * mpmath.mpf(cam["f"])
        d = [sum(R[i][k] * ray[k] for k in range(3)) for i in range(3)]
        L = mpmath.sqrt(sum(v * v for v in d))
        return [mpmath.nstr(mpmath.mpf(p) + depth * d[i] / L, 15, min_fixed=-5, max_fixed=8) for i, p in enumerate(pos)]


@st.composite
def collinearity(draw):
    name = draw(st.sampled_from(CAMERAS))
    pos, ang, cam = draw(pose(name))
    a, b = draw(st.integers(-80, 80)), draw(st.integers(-80, 80))
    depth = draw(st.integers(10, 60)) if name == "photo-theodolite" else draw(st.integers(800, 3000))
    obj = _object_in_front(name, pos, ang, cam, a * int(cam["f"].split(".")[0]) // 150, b * int(cam["f"].split(".")[0]) // 150, depth)
    inputs = {"convention": name, "position": pos, "angles": ang, "camera": cam}
    if draw(st.booleans()):
        return {**inputs, "mode": "object-to-image", "object": obj}, ["random"]
    k = rotation.REGISTRY[name]["camera"]["plane_axis"]
    image = [dec(draw(st.integers(-80_000, 80_000)) * int(cam["f"].split(".")[0]) // 150, 3) for _ in range(2)]
    return {**inputs, "mode": "image-to-object", "image": image, "plane": obj[k]}, ["random", "inverse"]


@st.composite
def jacobian(draw):
    inputs, tags = draw(collinearity())
    if inputs["mode"] != "object-to-image":
        name = inputs["convention"]
        obj = _object_in_front(name, inputs["position"], inputs["angles"], inputs["camera"], 10, -20,
                               30 if name == "photo-theodolite" else 1500)
        inputs = {k: v for k, v in inputs.items() if k not in ("image", "plane")}
        inputs.update(mode="object-to-image", object=obj)
    return inputs, ["random"]


def named_collinearity():
    base = {"position": ["1000", "2000", "1500"], "angles": ["0", "0", "0"], "camera": {"f": "153.24", "x0": "0", "y0": "0"}}
    out = [({"convention": "lecture-first-system", **base, "mode": "object-to-image", "object": ["1000", "2000", "0"]},
            ["boundary", "principal-point"]),
           ({"convention": "lecture-first-system", **base, "mode": "image-to-object", "image": ["0", "0"], "plane": "0"},
            ["boundary", "horizontal-image"]),
           ({"convention": "photo-theodolite", "position": ["0", "0", "0"], "angles": ["0", "89", "0"],
             "camera": {"f": "21", "x0": "0", "y0": "0"}, "mode": "object-to-image", "object": ["0.1", "1", "60"]},
            ["boundary", "omega-near-90"]),
           ({"convention": "photo-theodolite", "position": ["-0.002732", "-0.038100", "0.073941"],
             "angles": ["342.69616080647", "16.641", "0.23325"], "camera": {"f": "21", "x0": "0", "y0": "0"},
             "mode": "object-to-image", "object": ["-10.701", "-25.447", "4.347"]}, ["seed-example", "paper"]),
           ({"convention": "sxyz", **base, "mode": "object-to-image", "object": ["1", "2", "3"]}, ["expected-error"])]
    return out


def named_jacobian():
    return [(c, t) for c, t in named_collinearity() if c.get("mode") == "object-to-image"]


# ---- resection, separate -------------------------------------------------------------------
@st.composite
def resection(draw):
    name = draw(st.sampled_from(CAMERAS))
    pos, ang, cam = draw(pose(name))
    n = draw(st.integers(4, 9))
    corners = [(-60, -60), (60, -50), (0, 65)]
    pts = []
    fscale = int(cam["f"].split(".")[0])
    for i in range(n):
        a, b = corners[i] if i < 3 else (draw(st.integers(-65, 65)), draw(st.integers(-65, 65)))
        depth = draw(st.integers(10, 60)) if name == "photo-theodolite" else draw(st.integers(800, 3000))
        obj = _object_in_front(name, pos, ang, cam, a * fscale // 150, b * fscale // 150, depth)
        pts.append({"id": str(i + 1), "object": obj, "a": a * fscale // 150, "b": b * fscale // 150})
    noise = draw(st.sampled_from([0, 0, 1, 5]))      # micrometres on the image
    for p in pts:
        nx, ny = draw(st.integers(-noise, noise)), draw(st.integers(-noise, noise))
        p["noise"] = (nx, ny)
    return _resection_inputs(name, pos, ang, cam, pts), ["random", "noise-free" if noise == 0 else "noisy"]


def _resection_inputs(name, pos, ang, cam, pts):
    import mpmath

    from ..precision import working_precision
    n = name.replace("-", "_")
    with working_precision(50):
        out = []
        for p in pts:
            x, y = getattr(gen, f"image_from_object_{n}")(
                *(mpmath.mpf(v) for v in pos), *(mpmath.mpf(v) * mpmath.pi / 180 for v in ang),
                mpmath.mpf(cam["f"]), mpmath.mpf(cam["x0"]), mpmath.mpf(cam["y0"]), *(mpmath.mpf(v) for v in p["object"]))
            x += mpmath.mpf(p["noise"][0]) / 1000
            y += mpmath.mpf(p["noise"][1]) / 1000
            out.append({"id": p["id"], "image": [mpmath.nstr(x, 15, min_fixed=-5, max_fixed=5), mpmath.nstr(y, 15, min_fixed=-5, max_fixed=5)],
                        "object": p["object"]})
    return {"kind": "resection", "convention": name, "camera": cam, "points": out, "initial": None}


def named_resection():
    from ..resources import read_example

    example = read_example("resection-aerial.json")   # a missing example is an error, not 0 cases
    coll = dict(example, points=[dict(p, object=[str(100 * i), str(100 * i), "0"]) for i, p in enumerate(example["points"])])
    return [(example, ["seed-example", "lecture"]),
            (dict(example, points=example["points"][:2]), ["expected-error"]),
            (coll, ["expected-error"])]


STRATEGIES = {
    "dms": (dms(), named_dms), "direction": (direction(), named_direction), "plane": (plane(), named_plane),
    "nadir": (nadir(), named_nadir), "tacheometer": (tacheometer(), named_tacheometer),
    "rotation": (st.one_of(rotation_angles(), rotation_matrix()), named_rotation),
    "collinearity": (collinearity(), named_collinearity), "jacobian": (jacobian(), named_jacobian),
    "resection": (resection(), named_resection), "separate": (resection(), named_resection),
}
from . import convert_family as _convert_family  # noqa: E402
STRATEGIES["convert"] = (_convert_family.strategy(), _convert_family.named)
