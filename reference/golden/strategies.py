"""Case drawing and named cases for the golden families.

Conventions
-----------
* **Drawing is a pure function of (family, k).**  Case k of a family is drawn by the family's
  strategy from its own generator, ``random.Random`` seeded with the first 16 bytes of
  sha256("eo-reference golden <family> <k>") (:class:`Draw`).  Nothing else enters: not the
  process's imports, memory layout, hash order or other tests, and not how many cases are drawn
  (so every tier is a prefix of the same sequence).  Hypothesis is not used for drawing: its
  derandomised engine mixes in process state (its constant pool is collected from the loaded
  modules: importing eo_reference.cli first changed a drawn tacheometer case), and its
  deliberate bias towards special values (0, ±1, equal values, range ends) is what the golden
  data's bulk must not have.  :func:`hypothesis_strategy` wraps a family's strategy for
  property tests.
* **Generic cases** (tag ``generic``) draw every angle, increment, coordinate and noise value
  from a continuous range with 9–12 decimals (digits beyond float32's 24 bits, and no exact
  special values: no axis, no equal magnitudes, no repeated angle, no integer degrees);
  :func:`special_values` names what a generic case must not hit and draws are redrawn (from the
  same generator) if they do.
* **Named cases** ``named_<family>()`` carry their category as tags: ``boundary`` with a named
  sub-tag (axis, quarter-edge, azimuth-wrap, dms-carry, gimbal-lock, kappa-near-180,
  omega-near-90, noise-free, …), ``near-degenerate``, ``seed-example``, and ``expected-error``
  (with the sub-tag ``error:<code>``).  An expected-error item is ``(inputs, tags, reason)``:
  ``reason`` a fragment of the oracle's message that states why it refuses (a test checks the
  code and the reason); other items are ``(inputs, tags)``.
"""

from __future__ import annotations

import hashlib
import random
from typing import Callable

import mpmath
from fractions import Fraction

from .. import paper, rotation
from .._generated import collinearity as gen

CAMERAS = tuple(gen.CAMERA_CONVENTIONS)
NAMES = tuple(rotation.REGISTRY)


class Draw:
    """The generator of one drawn case: uniform integers from ``random.Random(seed)``."""

    def __init__(self, family: str, k: int, stream: str = ""):
        digest = hashlib.sha256(f"eo-reference golden {family}{stream} {k}".encode("utf-8")).digest()
        self._rnd = random.Random(int.from_bytes(digest[:16], "big"))

    def integer(self, lo: int, hi: int) -> int:
        return self._rnd.randint(lo, hi)

    def choice(self, seq):
        return seq[self._rnd.randrange(len(seq))]

    def boolean(self) -> bool:
        return bool(self._rnd.getrandbits(1))

    def real(self, lo, hi, places: int) -> str:
        """Decimal text of a value uniform on [lo, hi] with ``places`` decimals (its last digit nonzero)."""
        scale = 10**places
        lo, hi = (Fraction(b) if isinstance(b, str) else b for b in (lo, hi))   # decimal text ("0.01") read exactly
        while True:
            n = self._rnd.randint(int(lo * scale), int(hi * scale))
            if n % 10:
                return dec(n, places)


def dec(n: int, places: int) -> str:
    """The decimal text of n·10^-places."""
    sign = "-" if n < 0 else ""
    digits = str(abs(n)).rjust(places + 1, "0")
    return sign + (digits if places == 0 else digits[:-places] + "." + digits[-places:])


def fixed(x: mpmath.mpf, places: int) -> str:
    """x rounded to ``places`` decimals, as decimal text (mpmath; no binary float)."""
    return dec(int(mpmath.nint(x * mpmath.mpf(10) ** places)), places)


def _m(text: str) -> mpmath.mpf:
    return mpmath.mpf(text)


def _rad(text: str) -> mpmath.mpf:
    return mpmath.mpf(text) * mpmath.pi / 180


def _generic(draw_once: Callable[[Draw], tuple[dict, list[str]]], ok: Callable[[dict], bool] = lambda _: True):
    """A strategy that redraws (from the same generator) until ``ok`` holds: no exact special value."""
    def strategy(d: Draw):
        while True:
            inputs, tags = draw_once(d)
            if ok(inputs):
                return inputs, tags
    return strategy


# ---- dms ----------------------------------------------------------------------------------
def dms(d: Draw):
    deg, mins, secs = d.integer(0, 719), d.integer(1, 59), d.integer(0, 59)
    nfrac = d.integer(1, 6)
    frac = d.real(0, 1, nfrac).split(".")[1]
    style = d.choice(["seed", "marked", "spaced", "letters"])
    sign = d.choice(["", "", "", "-"])
    text = {"seed": f"{deg}°{mins:02d}'{secs:02d}\",{frac}", "marked": f"{deg}°{mins:02d}'{secs:02d}.{frac}\"",
            "spaced": f"{deg} {mins} {secs}.{frac}", "letters": f"{deg}d{mins}m{secs}.{frac}s"}[style]
    return {"text": sign + text, "places": str(d.integer(0, 6)), "normalise": d.boolean()}, ["random", "generic", f"style-{style}"]


def named_dms():
    out = [({"text": "0°00'59.9995\"", "places": "3", "normalise": False}, ["boundary", "dms-carry"]),
           ({"text": "0°59'59.99995\"", "places": "4", "normalise": False}, ["boundary", "dms-carry"]),
           ({"text": "359°59'59.9996\"", "places": "3", "normalise": True}, ["boundary", "dms-carry", "azimuth-wrap"]),
           ({"text": "359°59'59.9996\"", "places": "3", "normalise": False}, ["boundary", "dms-carry"]),
           ({"text": "0°00'00.0005\"", "places": "3", "normalise": False}, ["boundary", "half-even"]),
           ({"text": "0°00'00.0015\"", "places": "3", "normalise": False}, ["boundary", "half-even"]),
           ({"text": "-0°07'38.6\"", "places": "1", "normalise": False}, ["boundary", "negative"]),
           ({"text": "-0°07'38.6\"", "places": "1", "normalise": True}, ["boundary", "negative", "azimuth-wrap"]),
           ({"text": "-10°00'00\"", "places": "0", "normalise": True}, ["boundary", "azimuth-wrap", "negative"]),
           ({"text": "725°30'00\"", "places": "0", "normalise": True}, ["boundary", "azimuth-wrap"]),
           ({"text": "45°00'00\"", "places": "2", "normalise": False}, ["boundary", "integer-degrees"])]
    for _, text in paper.TABLE_5 + paper.TABLE_6 + paper.TABLE_7:
        if "°" in text:
            out.append(({"text": text, "places": "3", "normalise": True}, ["seed-example", "paper"]))
    for bad, reason in (("241°60'00\"", "minutes must be below 60"), ("241°20'60\"", "seconds must be below 60"),
                        ("12 61", "minutes must be below 60"), ("abc", "is not degrees-minutes-seconds text"),
                        ("1°2'3\",4,5", "is not degrees-minutes-seconds text"),
                        ("241.5°20'", "only the last component may have a fraction")):
        out.append(({"text": bad, "places": "3", "normalise": False}, ["expected-error", "error:dms-syntax"], reason))
    return out


# ---- direction ----------------------------------------------------------------------------
def _direction_once(d: Draw):
    return {"dX": d.real(-5000, 5000, 9), "dY": d.real(-5000, 5000, 9)}, ["random", "generic"]


direction = _generic(_direction_once, lambda i: i["dX"].lstrip("-") != i["dY"].lstrip("-"))


def named_direction():
    # the error case first: the smoke tier holds it (tests judge a value given for an expected error)
    out = [({"dX": "0", "dY": "0"}, ["expected-error", "error:undefined-direction"], "both coordinate increments are zero")]
    for dx, dy, tag in (("1", "0", "axis"), ("0", "1", "axis"), ("-1", "0", "axis"), ("0", "-1", "axis"),
                        ("-2.5", "0", "axis"), ("0", "-0.125", "axis"),
                        ("1", "1", "quarter-edge"), ("-1", "1", "quarter-edge"), ("-1", "-1", "quarter-edge"),
                        ("1", "-1", "quarter-edge"), ("0.5", "-0.5", "quarter-edge"), ("1", "-0.000000001", "azimuth-wrap"),
                        ("1", "0.000000001", "near-axis"), ("-0.000000001", "1", "near-axis"),
                        ("3", "4", "float32-exact"), ("-0.75", "0.25", "float32-exact")):
        out.append(({"dX": dx, "dY": dy}, ["boundary", tag]))
    out.append(({"dX": "-5.141788", "dY": "-26.47739"}, ["seed-example", "paper"]))
    return out


# ---- plane, nadir -------------------------------------------------------------------------
def _frame(az: str, el: str):
    """A unit normal of azimuth az and elevation el (degrees) and two unit vectors spanning its plane."""
    a, e = _rad(az), _rad(el)
    n = [mpmath.cos(e) * mpmath.cos(a), mpmath.cos(e) * mpmath.sin(a), mpmath.sin(e)]
    u = [-mpmath.sin(a), mpmath.cos(a), mpmath.mpf(0)]
    w = [n[1] * u[2] - n[2] * u[1], n[2] * u[0] - n[0] * u[2], n[0] * u[1] - n[1] * u[0]]
    return n, u, w


def plane(d: Draw):
    """3–8 points near a plane of continuous orientation and offset (roughness up to 1 cm), and a reference point."""
    with mpmath.workdps(40):
        n, u, w = _frame(d.real(0, 360, 9), d.real(-80, 80, 9))
        c = [_m(d.real(-1000, 1000, 6)) for _ in range(3)]
        anchors = [("-20", "-20"), ("20", "-15"), ("0", "25")]
        pts = []
        for i in range(d.integer(3, 8)):
            a, b = (_m(v) for v in anchors[i]) if i < 3 else (_m(d.real(-25, 25, 6)), _m(d.real(-25, 25, 6)))
            a, b = a + _m(d.real(-1, 1, 6)), b + _m(d.real(-1, 1, 6))
            rough = _m(d.real("-0.01", "0.01", 6))
            pts.append([fixed(c[k] + a * u[k] + b * w[k] + rough * n[k], 9) for k in range(3)])
        towards = [fixed(c[k] + 30 * n[k], 9) for k in range(3)]
    return {"points": pts, "towards": towards}, ["random", "generic"]


def named_plane():
    t1 = [[c.replace(",", ".") for c in xyz] for _, xyz in paper.TABLE_1]
    return [({"points": t1, "towards": ["-0.002732", "-0.038100", "0.073941"]}, ["seed-example", "paper"]),
            ({"points": [["0", "0", "0"], ["1", "0", "0"], ["0", "1", "0"], ["1", "1", "0"]], "towards": ["0", "0", "1"]},
             ["boundary", "exact-plane", "axis"]),
            ({"points": [["0", "0", "0"], ["1", "0", "0"], ["2", "0.000001", "0"]], "towards": ["0", "0", "1"]},
             ["near-degenerate", "nearly-collinear"]),
            ({"points": [["0", "0", "0"], ["10", "0", "0"], ["5", "0.001", "0"], ["7", "-0.001", "0"]], "towards": ["0", "0", "1"]},
             ["near-degenerate", "nearly-collinear"]),
            ({"points": [["0", "0", "0"], ["1", "1", "1"]], "towards": ["0", "0", "1"]},
             ["expected-error", "error:too-few-points"], "a plane needs at least 3 points"),
            ({"points": [["0", "0", "0"], ["1", "1", "1"], ["2", "2", "2"]], "towards": ["0", "0", "1"]},
             ["expected-error", "error:degenerate-plane"], "points are collinear"),
            ({"points": [["3", "3", "3"]] * 4, "towards": ["0", "0", "1"]},
             ["expected-error", "error:degenerate-plane"], "points coincide")]


def nadir(d: Draw):
    coeffs = [d.real(-1, 1, 12) for _ in range(3)] + [d.real(-1000, 1000, 9)]
    return {"plane": coeffs, "point": [d.real(-1000, 1000, 9) for _ in range(3)]}, ["random", "generic"]


def named_nadir():
    return [({"plane": [v.replace(",", ".") for _, v in paper.TABLE_2], "point": ["-0.002732", "-0.038100", "0.073941"]},
             ["seed-example", "paper"]),
            ({"plane": ["0", "0", "1", "0"], "point": ["1", "2", "0"]}, ["boundary", "point-on-plane"]),
            ({"plane": ["0", "0", "2", "-4"], "point": ["1", "2", "5"]}, ["boundary", "axis"]),
            ({"plane": ["0", "0", "0", "1"], "point": ["1", "2", "3"]},
             ["expected-error", "error:degenerate-plane"], "the plane's normal (A, B, C) is zero")]


# ---- tacheometer --------------------------------------------------------------------------
def tacheometer(d: Draw):
    """A façade of continuous azimuth 5–60 m from the station, 3–7 control points on it (roughness
    up to 8 mm), continuous readings, offsets and calibration (angles in decimal degrees)."""
    with mpmath.workdps(40):
        az = _rad(d.real(0, 360, 9))
        c, s = mpmath.cos(az), mpmath.sin(az)
        dist = _m(d.real(5, 60, 6))
        pts = []
        for i in range(d.integer(3, 7)):
            along = _m(d.real(-20, 20, 6)) if i > 2 else _m(("-15", "15", "0")[i]) + _m(d.real(-1, 1, 6))
            up = _m(d.real(0, 12, 6)) if i > 2 else _m(("1", "2", "9")[i]) + _m(d.real("-0.5", "0.5", 6))
            rough = _m(d.real("-0.008", "0.008", 6))
            pts.append({"id": str(100 + i), "xyz": [fixed((dist + rough) * c - along * s, 9),
                                                    fixed((dist + rough) * s + along * c, 9), fixed(up, 9)]})
    inputs = {
        "kind": "tacheometer", "control_points": pts, "station": [d.real("-0.01", "0.01", 9) for _ in range(3)],
        "camera_offset": [d.real("0", "0.1", 9), d.real("-0.05", "0.05", 9), d.real("0", "0.1", 9)],
        "camera_centre": None, "angle_unit": "deg",
        "horizontal_angle": d.real(0, 360, 9), "zenith_distance": d.real(60, 120, 9), "zenith_place": "90",
        "calibration": {k: d.real(-1, 1, 9) for k in ("d_alpha", "d_omega", "d_kappa")},
        "model": "additive",
    }
    return inputs, ["random", "generic"]


def _facade(az: str):
    pts = [{"id": "1", "xyz": ["-20", "-5", "1"]}, {"id": "2", "xyz": ["-20", "5", "2"]}, {"id": "3", "xyz": ["-20", "0", "8"]}]
    rot = {"0": lambda x, y: (x, y), "90": lambda x, y: (-y, x), "180": lambda x, y: (-x, -y), "270": lambda x, y: (y, -x)}[az]
    for p in pts:
        x, y = rot(int(p["xyz"][0]), int(p["xyz"][1]))
        p["xyz"][:2] = [str(x), str(y)]
    return pts


def named_tacheometer():
    base = paper.case_357_json()
    out = [(base, ["seed-example", "paper"])]
    for az in ("0", "90", "180", "270"):
        out.append((dict(base, control_points=_facade(az), camera_centre=["0", "0", "1.5"]), ["boundary", "quarter-edge", "axis"]))
    out.append((dict(base, horizontal_angle="259°00'36.72\""), ["boundary", "azimuth-wrap"]))
    # the camera 2.46 mm in front of the façade plane: close, but a value (tacheometer-bd8c27d66fc9630a)
    near = dict(base, camera_centre=[v.replace(",", ".") for v in paper.TABLE_1[0][1]])
    out.append((near, ["boundary", "camera-near-plane"]))
    out.append((dict(base, zenith_distance="0°00'00\""), ["expected-error", "error:out-of-range"],
                "zenith distance must lie strictly between 0° and 180°"))
    out.append((dict(base, zenith_distance="180°00'00\""), ["expected-error", "error:out-of-range"],
                "zenith distance must lie strictly between 0° and 180°"))
    out.append((dict(base, control_points=_facade("0"), camera_centre=["-20", "3", "1.5"]),
                ["expected-error", "error:camera-on-plane"], "the camera centre lies on the façade plane"))
    flat = [{"id": "1", "xyz": ["0", "0", "0"]}, {"id": "2", "xyz": ["10", "0", "0"]}, {"id": "3", "xyz": ["0", "10", "0"]}]
    out.append((dict(base, control_points=flat, camera_centre=["2", "3", "5"]),
                ["expected-error", "error:undefined-direction"], "the façade normal is vertical"))
    out.append((dict(base, control_points=base["control_points"][:2]), ["expected-error", "error:too-few-points"],
                "a plane needs at least 3 points"))
    line = [{"id": str(i), "xyz": ["-20", str(i), str(i)]} for i in range(1, 4)]
    out.append((dict(base, control_points=line), ["expected-error", "error:degenerate-plane"], "points are collinear"))
    twice = [base["control_points"][0], base["control_points"][0]] + base["control_points"][1:]
    out.append((dict(base, control_points=twice), ["expected-error", "error:bad-case"], "duplicate id"))
    return out


# ---- rotation ------------------------------------------------------------------------------
def _rotation_angles_once(d: Draw):
    ang = [d.real(-180, 180, 12) for _ in range(3)]
    return {"convention": d.choice(NAMES), "mode": "angles-to-matrix", "angles": ang}, ["random", "generic"]


def _matrix_text(name, angles_deg):
    from ..precision import working_precision
    with working_precision(60):
        M = rotation.matrix_from_angles(name, [_rad(a) for a in angles_deg])
        return [[mpmath.nstr(v, 40, min_fixed=-5, max_fixed=5) for v in row] for row in M]


def _rotation_matrix_once(d: Draw):
    name = d.choice(NAMES)
    proper = rotation.REGISTRY[name]["extraction"]["proper"]
    middle = d.real(1, 179, 9) if proper else d.real(-89, 89, 9)
    ang = [d.real(-179, 179, 9), middle, d.real(-179, 179, 9)]
    return {"convention": name, "mode": "matrix-to-angles", "matrix": _matrix_text(name, ang)}, ["random", "generic", "inverse"]


def rotation_case(d: Draw):
    return _rotation_angles_once(d) if d.boolean() else _rotation_matrix_once(d)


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
    out.append(({"convention": "sxyz", "mode": "angles-to-matrix", "angles": ["30", "30", "30"]}, ["boundary", "repeated-angle"]))
    out.append(({"convention": "sxyz", "mode": "angles-to-matrix", "angles": ["90", "0", "0"]}, ["boundary", "axis"]))
    out.append(({"convention": "photo-theodolite", "mode": "angles-to-matrix", "angles": ["342.69616080647", "16.641", "0.23325"]},
                ["seed-example", "paper"]))
    out.append(({"convention": "nope", "mode": "angles-to-matrix", "angles": ["1", "2", "3"]},
                ["expected-error", "error:unknown-convention"], "is not a registry convention"))
    out.append(({"convention": "rzyx", "mode": "matrix-to-angles", "matrix": [["1", "0", "0"], ["0", "1", "0"], ["0", "0", "-1"]]},
                ["expected-error", "error:not-rotation"], "det M is not positive"))
    out.append(({"convention": "rzyx", "mode": "matrix-to-angles", "matrix": [["1", "0.1", "0"], ["0", "1", "0"], ["0", "0", "1"]]},
                ["expected-error", "error:not-rotation"], "exceeds the tolerance"))
    return out


# ---- collinearity, jacobian ------------------------------------------------------------------
def pose(d: Draw, name):
    if name == "photo-theodolite":
        ang = [d.real(0, 360, 9), d.real(-60, 60, 9), d.real(-10, 10, 9)]
        pos = [d.real(-5, 5, 9) for _ in range(2)] + [d.real(0, 3, 9)]
        cam = {"f": d.real(20, 22, 6), "x0": d.real("-0.1", "0.1", 6), "y0": d.real("-0.1", "0.1", 6)}
    else:
        ang = [d.real(-6, 6, 9), d.real(-6, 6, 9), d.real(-180, 180, 9)]
        pos = [d.real(-1000, 1000, 6) for _ in range(2)] + [d.real(1000, 3000, 6)]
        cam = {"f": d.real(150, 155, 6), "x0": d.real("-0.05", "0.05", 6), "y0": d.real("-0.05", "0.05", 6)}
    return pos, ang, cam


def _object_in_front(name, pos, ang, cam, a, b, depth):
    """An object point on the ray through image offset (a, b) mm at the given depth (exact decimal text)."""
    from ..precision import working_precision
    with working_precision(50):
        conv = rotation.REGISTRY[name]
        R = rotation.matrix_from_angles(name, [_rad(v) for v in ang])
        R = [[R[j][i] for j in range(3)] for i in range(3)] if conv["transpose"] else R
        c = conv["camera"]
        ray = [mpmath.mpf(0)] * 3
        ray[c["xi"]], ray[c["eta"]], ray[c["depth"]] = mpmath.mpf(a), mpmath.mpf(b), c["depth_sign"] * mpmath.mpf(cam["f"])
        dvec = [sum(R[i][k] * ray[k] for k in range(3)) for i in range(3)]
        L = mpmath.sqrt(sum(v * v for v in dvec))
        return [mpmath.nstr(mpmath.mpf(p) + mpmath.mpf(depth) * dvec[i] / L, 15, min_fixed=-5, max_fixed=8)
                for i, p in enumerate(pos)]


def _image_offset(d: Draw, cam, half: int, places: int = 6) -> str:
    return d.real(-half * mpmath.mpf(cam["f"]) / 150, half * mpmath.mpf(cam["f"]) / 150, places)


def _depth(d: Draw, name) -> str:
    return d.real(10, 60, 6) if name == "photo-theodolite" else d.real(800, 3000, 6)


def collinearity(d: Draw):
    name = d.choice(CAMERAS)
    pos, ang, cam = pose(d, name)
    obj = _object_in_front(name, pos, ang, cam, _image_offset(d, cam, 80), _image_offset(d, cam, 80), _depth(d, name))
    inputs = {"convention": name, "position": pos, "angles": ang, "camera": cam}
    if d.boolean():
        return {**inputs, "mode": "object-to-image", "object": obj}, ["random", "generic"]
    k = rotation.REGISTRY[name]["camera"]["plane_axis"]
    image = [_image_offset(d, cam, 80) for _ in range(2)]
    return {**inputs, "mode": "image-to-object", "image": image, "plane": obj[k]}, ["random", "generic", "inverse"]


def jacobian(d: Draw):
    name = d.choice(CAMERAS)
    pos, ang, cam = pose(d, name)
    obj = _object_in_front(name, pos, ang, cam, _image_offset(d, cam, 80), _image_offset(d, cam, 80), _depth(d, name))
    return {"convention": name, "position": pos, "angles": ang, "camera": cam, "mode": "object-to-image", "object": obj}, \
        ["random", "generic"]


def named_collinearity():
    base = {"position": ["1000", "2000", "1500"], "angles": ["0", "0", "0"], "camera": {"f": "153.24", "x0": "0", "y0": "0"}}
    return [({"convention": "lecture-first-system", **base, "mode": "object-to-image", "object": ["1000", "2000", "0"]},
             ["boundary", "principal-point"]),
            ({"convention": "lecture-first-system", **base, "mode": "image-to-object", "image": ["0", "0"], "plane": "0"},
             ["boundary", "horizontal-image"]),
            ({"convention": "lecture-first-system", **base, "mode": "object-to-image", "object": ["1100", "1900", "0"]},
             ["boundary", "integer-inputs"]),
            ({"convention": "photo-theodolite", "position": ["0", "0", "0"], "angles": ["0", "89", "0"],
              "camera": {"f": "21", "x0": "0", "y0": "0"}, "mode": "object-to-image", "object": ["0.1", "1", "60"]},
             ["boundary", "omega-near-90"]),
            ({"convention": "photo-theodolite", "position": ["-0.002732", "-0.038100", "0.073941"],
              "angles": ["342.69616080647", "16.641", "0.23325"], "camera": {"f": "21", "x0": "0", "y0": "0"},
              "mode": "object-to-image", "object": ["-10.701", "-25.447", "4.347"]}, ["seed-example", "paper"]),
            ({"convention": "sxyz", **base, "mode": "object-to-image", "object": ["1", "2", "3"]},
             ["expected-error", "error:bad-case"], "has no camera model"),
            ({"convention": "nope", **base, "mode": "object-to-image", "object": ["1", "2", "3"]},
             ["expected-error", "error:unknown-convention"], "is not a registry convention")]


def named_jacobian():
    return [c for c in named_collinearity() if c[0].get("mode") == "object-to-image"]


# ---- resection, separate -------------------------------------------------------------------
def _resection_draw(d: Draw, noisy: bool):
    name = d.choice(CAMERAS)
    pos, ang, cam = pose(d, name)
    n = d.integer(4, 9)
    corners = [(-60, -60), (60, -50), (0, 65)]
    f = mpmath.mpf(cam["f"]) / 150
    places = 6 if noisy else NOISE_FREE_SPOT_PLACES
    pts = []
    for i in range(n):
        if i < 3:
            a, b = (fixed((mpmath.mpf(v) + mpmath.mpf(d.real(-2, 2, places))) * f, places) for v in corners[i])
        else:
            a, b = _image_offset(d, cam, 65, places), _image_offset(d, cam, 65, places)
        pts.append({"id": str(i + 1), "object": _object_in_front(name, pos, ang, cam, a, b, _depth(d, name))})
    amp = mpmath.mpf(d.real("0.0005", "0.005", 7)) if noisy else 0     # mm on the image
    for p in pts:
        p["noise"] = (d.real(-amp, amp, 9), d.real(-amp, amp, 9)) if noisy else ("0", "0")
    return _resection_inputs(name, pos, ang, cam, pts, None if noisy else NOISE_FREE_PLACES)


def resection(d: Draw):
    return _resection_draw(d, True), ["random", "generic", "noisy"]


def _resection_inputs(name, pos, ang, cam, pts, places: int | None = None):
    """The case's inputs: images to 15 significant digits, or to ``places`` decimals (noise-free cases)."""
    from ..precision import working_precision
    n = name.replace("-", "_")
    with working_precision(50):
        out = []
        for p in pts:
            x, y = getattr(gen, f"image_from_object_{n}")(
                *(mpmath.mpf(v) for v in pos), *(_rad(v) for v in ang),
                mpmath.mpf(cam["f"]), mpmath.mpf(cam["x0"]), mpmath.mpf(cam["y0"]), *(mpmath.mpf(v) for v in p["object"]))
            x += mpmath.mpf(p["noise"][0])
            y += mpmath.mpf(p["noise"][1])
            text = (lambda v: mpmath.nstr(v, 15, min_fixed=-5, max_fixed=5)) if places is None else (lambda v: fixed(v, places))
            out.append({"id": p["id"], "image": [text(x), text(y)],
                        "object": p["object"]})
    return {"kind": "resection", "convention": name, "camera": cam, "points": out, "initial": None}


NOISE_FREE = 4     # named noise-free cases: no noise added; σ0 is the rounding of the images to NOISE_FREE_PLACES
#: a noise-free case's image spots are drawn to 12 decimals and its images published to 9 (mm), as in the
#: lecture's data: σ0 ≈ 1e-10 mm, far below any noise (≥ 1e-4 mm) and far above what binary64 inputs resolve
#: (≈ 1e-14 mm at 60 mm), so that σ0's tolerance is relative to its own size (generate.statistic_cap) and an
#: answer σ0 = 0 fails.  (With images at 15 digits of 6-decimal spots σ0 sat at the binary64 floor, ~2e-14 mm:
#: numpy_f64's σ0 was off by 8–196 % of itself there, so no tolerance below σ0 was honest.)
NOISE_FREE_SPOT_PLACES = 12
NOISE_FREE_PLACES = 9


def named_resection():
    from ..resources import read_example

    example = read_example("resection-aerial.json")   # a missing example is an error, not 0 cases
    out = [(example, ["seed-example", "lecture"])]
    out += [(_resection_draw(Draw("resection", k, "-noise-free"), False), ["boundary", "noise-free"]) for k in range(NOISE_FREE)]
    coll = dict(example, points=[dict(p, object=[str(100 * i), str(100 * i), "0"]) for i, p in enumerate(example["points"])])
    same = dict(example, points=[dict(p, object=["100", "200", "0"]) for p in example["points"]])
    twice = dict(example, points=[example["points"][0]] + example["points"])
    out += [(dict(example, points=example["points"][:2]), ["expected-error", "error:too-few-points"], "at least"),
            (coll, ["expected-error", "error:degenerate-geometry"], "collinear"),
            (same, ["expected-error", "error:degenerate-geometry"], "coincide"),
            (twice, ["expected-error", "error:bad-case"], "duplicate id"),
            (dict(example, convention="sxyz"), ["expected-error", "error:bad-case"], "without a camera model"),
            (dict(example, convention="nope"), ["expected-error", "error:unknown-convention"], "is not a registry convention")]
    return out


STRATEGIES: dict[str, tuple[Callable[[Draw], tuple[dict, list[str]]], Callable[[], list]]] = {
    "dms": (dms, named_dms), "direction": (direction, named_direction), "plane": (plane, named_plane),
    "nadir": (nadir, named_nadir), "tacheometer": (tacheometer, named_tacheometer),
    "rotation": (rotation_case, named_rotation),
    "collinearity": (collinearity, named_collinearity), "jacobian": (jacobian, named_jacobian),
    "resection": (resection, named_resection), "separate": (resection, named_resection),
}


def drawn(family: str, k: int) -> tuple[dict, list[str]]:
    """Case k of the family's generic draw: a pure function of (family, k)."""
    # resection and separate share their inputs' strategy and their stream (the same drawn poses)
    stream = "resection" if family == "separate" else family
    return STRATEGIES[family][0](Draw(stream, k))


def named(family: str) -> list[tuple[dict, list[str], str | None]]:
    """The family's named cases as (inputs, tags, reason or None)."""
    return [(item[0], item[1], item[2] if len(item) > 2 else None) for item in STRATEGIES[family][1]()]


def hypothesis_strategy(family: str):
    """The family's generic draw as a Hypothesis strategy (for property tests): k from Hypothesis."""
    from hypothesis import strategies as st
    return st.integers(0, 2**32).map(lambda k: drawn(family, k))


from . import convert_family as _convert_family  # noqa: E402  (the convert family: rotation conventions)
STRATEGIES["convert"] = (_convert_family.draw_case, _convert_family.named)
