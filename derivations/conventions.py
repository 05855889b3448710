"""The conventions registry (a convention is data) and everything derived from one.

Conventions
-----------
* Every matrix is built from :func:`derivations.rotations.elementary` — active, right-handed
  rotations of column vectors — never typed.  A convention names the axis sequence, whether
  the axes are rotating (intrinsic: M = R_i(a)·R_j(b)·R_k(c)) or static (extrinsic:
  M = R_k(c)·R_j(b)·R_i(a)), a sign per angle (the convention's positive sense against the
  right-hand rule), and whether the published matrix is that active product or its transpose
  (a passive matrix, mapping the other way).
* ``maps`` says which frame the published matrix maps to which, for column vectors:
  ``object ← image`` means object-space components = M · image-space components.
* Camera conventions also fix the image layout: which camera-frame components the image
  coordinates (x − x0, y − y0) fill, which component holds ±f, and which object coordinate
  is held fixed when a ray is intersected with a plane (Z for aerial, Y — the façade
  normal — for the terrestrial photo-theodolite system).
* Angles from a matrix: the middle angle from the one entry that is ±sin (Tait–Bryan) or ±cos
  (proper Euler) of it, found by symbolic search, computed robustly as an atan2 of that entry
  and the hypotenuse of its row/column partners; the outer angles by atan2 of entries found
  the same way.  Two solutions in general; at gimbal lock one family, reported with the third
  angle set to 0 and the combination (t1 ± t3) that is determined.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import sympy as sp

from .rotations import elementary, is_rotation, trig_zero

t1, t2, t3 = sp.symbols("t1 t2 t3", real=True)
u = sp.Symbol("u", real=True)   # a free shift, for the gimbal-lock families
AXIS = {"x": 0, "y": 1, "z": 2}


@dataclass(frozen=True)
class ImageLayout:
    """Where the image coordinates sit in the camera frame, and the plane used for image → object."""

    xi: int            # camera component holding x − x0
    eta: int           # camera component holding y − y0
    depth: int         # camera component holding depth_sign·f
    depth_sign: int    # −1: the negative (image plane behind S, lecture "z = −f"); +1: the positive
    plane_axis: int    # object coordinate held fixed for image → object
    image_names: tuple[str, str] = ("x", "y")


@dataclass(frozen=True)
class Convention:
    name: str
    angles: tuple[str, str, str]
    axes: str                    # axis of the 1st, 2nd, 3rd angle
    frame: str                   # "rotating" (intrinsic) or "static" (extrinsic)
    signs: tuple[int, int, int] = (1, 1, 1)
    transpose: bool = False      # published matrix = (active product)ᵀ
    maps: str = "fixed ← body"
    image: ImageLayout | None = None
    source: str = ""
    description: str = ""
    positive: tuple[str, str, str] = field(default=("", "", ""))


def _euler(name: str) -> Convention:
    frame = "static" if name[0] == "s" else "rotating"
    return Convention(
        name=name, angles=("ai", "aj", "ak"), axes=name[1:], frame=frame, maps="fixed ← body",
        source="transforms3d.euler naming (Gohlke's transformations.py)",
        description=f"{'static (extrinsic)' if frame == 'static' else 'rotating (intrinsic)'} axes "
                    f"{name[1]}, {name[2]}, {name[3]}; active rotation of column vectors",
        positive=("right-hand rule",) * 3,
    )


EULER_NAMES = ("sxyz", "sxyx", "sxzy", "sxzx", "syzx", "syzy", "syxz", "syxy", "szxy", "szxz", "szyx", "szyz",
               "rzyx", "rxyx", "ryzx", "rxzx", "rxzy", "ryzy", "rzxy", "ryxy", "ryxz", "rzxz", "rxyz", "rzyz")

CAMERA = (
    Convention(
        name="lecture-first-system", angles=("alpha", "omega", "kappa"), axes="yxz", frame="rotating",
        maps="object ← image", image=ImageLayout(0, 1, 2, -1, 2),
        source="lecture Q2 (A = A_α·A_ω·A_κ, the direction cosines a1…c3), Q4, Q5",
        description="aerial first system: α about Y (longitudinal tilt), ω about the once-turned X "
                    "(transverse tilt), κ about the twice-turned Z (swing); A maps (x − x0, y − y0, −f) to "
                    "the object-parallel frame S X′Y′Z′",
        positive=("right-hand rule about Y", "right-hand rule about X", "right-hand rule about Z"),
    ),
    Convention(
        name="wolf-opk", angles=("omega", "phi", "kappa"), axes="xyz", frame="rotating", transpose=True,
        maps="image ← object", image=ImageLayout(0, 1, 2, -1, 2),
        source="Wolf & Dewitt, Elements of Photogrammetry; Mikhail, Bethel & McGlone",
        description="M = M_κ·M_φ·M_ω with the passive elementary matrices; M maps object-space "
                    "differences to image space; x = x0 − f·(m11ΔX + m12ΔY + m13ΔZ)/(m31ΔX + m32ΔY + m33ΔZ)",
        positive=("right-hand rule about X", "right-hand rule about Y", "right-hand rule about Z"),
    ),
    Convention(
        name="photo-theodolite", angles=("alpha", "omega", "kappa"), axes="zxy", frame="rotating",
        signs=(-1, 1, -1), maps="object ← camera", image=ImageLayout(0, 2, 1, 1, 1, ("x", "z")),
        source="paper (figure 3): terrestrial photo-theodolite system",
        description="terrestrial system of the paper: object X along the façade, Y towards it, Z up; "
                    "camera x right, optical axis along camera y, image z up; α turns the optical axis "
                    "about Z from +Y towards +X, ω raises it, κ rolls the image about the optical axis; "
                    "the image point is (x − x0, f, z − z0) in the positive plane",
        positive=("clockwise seen from above (+Y towards +X), as a horizontal circle reads",
                  "optical axis raised above the horizontal",
                  "image x axis turned up (counter-clockwise as the photographer looks along the axis)"),
    ),
)

def _from_profile(p: dict) -> Convention:
    """The convention of a software/textbook profile that gives its own rotation (reference/profiles/*.json)."""
    r = p["rotation"]
    src = "; ".join(s["title"] + (f" <{s['url']}>" if s.get("url") else "") for s in p["sources"])
    return Convention(
        name=p["name"], angles=tuple(p["angles"]), axes=r["axes"], frame=r["frame"], signs=tuple(r["signs"]),
        transpose=r["transpose"], maps=p["maps"].replace("camera", "image").replace("world", "object"),
        source=src, description=p["title"] + (f"; {p['notes']}" if p.get("notes") else ""),
        positive=tuple(p["positive"]))


def _profile_conventions() -> tuple[Convention, ...]:
    from eo_reference.profiles import profiles   # a leaf module (standard library only)

    return tuple(_from_profile(p) for p in profiles().values() if p["representation"] == "euler" and "rotation" in p)


PROFILE_CONVENTIONS = _profile_conventions()

REGISTRY: dict[str, Convention] = {c.name: c for c in CAMERA}
REGISTRY.update({n: _euler(n) for n in EULER_NAMES})
#: conventions of the software/textbook profiles that give their own rotation; kept apart from
#: REGISTRY (the 3 camera conventions and 24 Euler sequences) so that what draws from the
#: registry (golden strategies) is unchanged by adding a profile
PROFILE_REGISTRY: dict[str, Convention] = {c.name: c for c in PROFILE_CONVENTIONS}
ALL: dict[str, Convention] = {**REGISTRY, **PROFILE_REGISTRY}


def active_product(c: Convention) -> sp.Matrix:
    """The active product of the three elementary rotations (before any transpose)."""
    rot = [elementary(AXIS[a], s * t) for a, s, t in zip(c.axes, c.signs, (t1, t2, t3))]
    if c.frame == "rotating":
        return rot[0] * rot[1] * rot[2]
    return rot[2] * rot[1] * rot[0]


@functools.lru_cache(maxsize=None)
def matrix(c: Convention) -> sp.Matrix:
    """The published matrix of convention ``c`` in its ``maps`` direction."""
    m = active_product(c)
    return sp.expand(m.T if c.transpose else m)


def object_from_camera(c: Convention) -> sp.Matrix:
    """Rotation taking camera-frame (image-space) components to object-space components."""
    m = matrix(c)
    return m.T if c.transpose else m


# --- angles from a matrix, derived by symbolic search ------------------------------------

@dataclass(frozen=True)
class Extraction:
    """How to read the angles of ``c`` back from its matrix (indices into the published M)."""

    proper: bool                       # proper Euler (middle angle by cos) or Tait–Bryan (by sin)
    middle: tuple[int, int, int]       # (row, col, sign): sign·M[row,col] = sin t2 (TB) or cos t2 (proper)
    first: tuple[tuple[int, int, int], tuple[int, int, int]]   # (sin-entry, cos-entry), each (row, col, sign)
    third: tuple[tuple[int, int, int], tuple[int, int, int]]
    lock_first: tuple[tuple[int, int, int], tuple[int, int, int]]  # at lock, with t3 = 0, for the "+" pole
    lock_first_minus: tuple[tuple[int, int, int], tuple[int, int, int]]
    lock_combination: tuple[int, int]  # at the +/− pole: t1 + k·t3 is determined, k = value

    def lock_first_and_minus(self):
        return (self.lock_first, self.lock_first_minus)


_SCREEN = ({t1: sp.Rational(3, 7), t2: sp.Rational(-5, 11), t3: sp.Rational(2, 13), u: sp.Rational(7, 9)},
           {t1: sp.Rational(-9, 8), t2: sp.Rational(4, 5), t3: sp.Rational(13, 6), u: sp.Rational(-1, 3)})


def _zero(expr: sp.Expr) -> bool:
    """expr ≡ 0: screened numerically at two points (30 digits), then proved by simplification."""
    for point in _SCREEN:
        if abs(sp.N(expr.subs(point), 30)) > sp.Float("1e-25"):
            return False
    return trig_zero(expr)


def _match(expr: sp.Expr, target: sp.Expr) -> int:
    """+1 or −1 if expr = ±target identically, else 0."""
    if _zero(expr - target):
        return 1
    if _zero(expr + target):
        return -1
    return 0


def extraction(c: Convention) -> Extraction:
    M = matrix(c)
    proper = c.axes[0] == c.axes[2]
    mid_target = sp.cos(t2) if proper else sp.sin(t2)
    g = sp.sin(t2) if proper else sp.cos(t2)
    middle = None
    for r in range(3):
        for k in range(3):
            s = _match(M[r, k], mid_target)
            if s:
                middle = (r, k, s)
    assert middle, f"{c.name}: no entry is ±{mid_target}"
    r0, k0, _ = middle

    def find(cells, angle):
        found_s = found_c = None
        for (r, k) in cells:
            q = sp.cancel(sp.factor(M[r, k]) / g)
            s = _match(q, sp.sin(angle))
            if s and found_s is None:
                found_s = (r, k, s)
            s = _match(q, sp.cos(angle))
            if s and found_c is None:
                found_c = (r, k, s)
        assert found_s and found_c, f"{c.name}: no sin/cos pair for {angle}"
        return found_s, found_c

    row = [(r0, k) for k in range(3) if k != k0]
    col = [(r, k0) for r in range(3) if r != r0]
    try:
        first, third = find(row + col, t1), find(row + col, t3)
    except AssertionError:
        raise
    # Gimbal lock: substitute the poles of t2 and t3 = 0, find sin t1 / cos t1 entries.
    poles = (0, sp.pi) if proper else (sp.pi / 2, -sp.pi / 2)

    def lock(pole):
        L = M.subs({t2: pole, t3: 0})
        fs = fc = None
        for r in range(3):
            for k in range(3):
                if (r, k) == (r0, k0) or r == r0 or k == k0:
                    continue
                s = _match(L[r, k], sp.sin(t1))
                if s and fs is None:
                    fs = (r, k, s)
                s = _match(L[r, k], sp.cos(t1))
                if s and fc is None:
                    fc = (r, k, s)
        assert fs and fc, f"{c.name}: gimbal-lock entries not found"
        return fs, fc

    def combination(pole):
        L = M.subs(t2, pole)
        for kk in (1, -1):
            if all(_zero(e) for e in L.subs({t1: t1 + u, t3: t3 - kk * u}, simultaneous=True) - L):
                return kk
        raise AssertionError(f"{c.name}: no determined combination at the pole")

    return Extraction(proper, middle, first, third, lock(poles[0]), lock(poles[1]),
                      (combination(poles[0]), combination(poles[1])))


def facts(c: Convention) -> dict[str, bool]:
    M = matrix(c)
    return {f"{c.name}: RᵀR = I and det R = +1": is_rotation(M)}


# --- code generation -------------------------------------------------------------------

def py_name(name: str) -> str:
    return name.replace("-", "_")


def registry_data(registry: dict | None = None) -> dict:
    """The registry as plain data (str/int/tuples), with the derived extraction recipe."""
    out = {}
    for name, c in (REGISTRY if registry is None else registry).items():
        e = extraction(c)
        out[name] = {
            "angles": c.angles, "axes": c.axes, "frame": c.frame, "signs": c.signs, "transpose": c.transpose,
            "maps": c.maps, "source": c.source, "description": c.description, "positive": c.positive,
            "camera": None if c.image is None else {
                "xi": c.image.xi, "eta": c.image.eta, "depth": c.image.depth, "depth_sign": c.image.depth_sign,
                "plane_axis": c.image.plane_axis, "image_names": c.image.image_names},
            "extraction": {
                "proper": e.proper, "middle": e.middle, "first": e.first, "third": e.third,
                "lock_first": (e.lock_first, e.lock_first_minus), "lock_combination": e.lock_combination,
            },
            "matrix_function": f"matrix_{py_name(name)}",
        }
    return out


qw, qx, qy, qz = sp.symbols("qw qx qy qz", real=True)


def quaternion_matrix() -> sp.Matrix:
    """R(q) for a Hamilton quaternion q = w + xi + yj + zk (not normalised: divided by |q|²),
    derived from the sandwich v ↦ q·v·q̄ with SymPy's quaternion algebra (i² = j² = k² = ijk = −1)."""
    q = sp.Quaternion(qw, qx, qy, qz)
    n2 = qw**2 + qx**2 + qy**2 + qz**2
    cols = []
    for e in ((1, 0, 0), (0, 1, 0), (0, 0, 1)):
        v = q * sp.Quaternion(0, *e) * sp.Quaternion(qw, -qx, -qy, -qz)
        cols.append([sp.expand(v.b) / n2, sp.expand(v.c) / n2, sp.expand(v.d) / n2])
    return sp.Matrix(3, 3, lambda i, j: cols[j][i])


def quaternion_facts() -> dict[str, bool]:
    R = quaternion_matrix()
    unit = {qw: sp.sqrt(1 - qx**2 - qy**2 - qz**2)}
    ortho = all(sp.simplify(e.subs(unit)) == 0 for e in (R.T * R - sp.eye(3)))
    axis_angle = sp.Symbol("theta", real=True)
    # R(cos θ/2, sin θ/2·e_z) is the active rotation by θ about z (Rodrigues), for the sense check
    rz = R.subs({qw: sp.cos(axis_angle / 2), qx: 0, qy: 0, qz: sp.sin(axis_angle / 2)})
    sense = all(trig_zero(sp.simplify(e)) for e in (rz - elementary(2, axis_angle)))
    return {"R(q) of a unit Hamilton quaternion is orthogonal": ortho,
            "R(cos θ/2, sin θ/2·ẑ) = R_z(θ): the active, right-handed sense": sense}


def functions(backend: str) -> list[str]:
    from .codegen import function_source

    out = [function_source("matrix_from_quaternion", [qw, qx, qy, qz], quaternion_matrix(),
                           "R(q) for the Hamilton quaternion q = qw + qx·i + qy·j + qz·k (any non-zero norm; "
                           "active: v ↦ q·v·q̄). Derived in derivations/conventions.py.", backend)]
    for name, c in ALL.items():
        a, b, k = c.angles
        doc = (f"{name}: published matrix ({c.maps}) for angles {a}={t1}, {b}={t2}, {k}={t3} in radians; by rows. "
               f"Derived in derivations/conventions.py.")
        out.append(function_source(f"matrix_{py_name(name)}", [t1, t2, t3], matrix(c), doc, backend))
    return out


def _formulas(c: Convention, e: Extraction) -> str:
    """The atan2 forms used to read the angles back, in the convention's angle names."""
    def m(spec):
        r, k, sgn = spec
        return f"{'−' if sgn < 0 else ''}M[{r + 1}][{k + 1}]"
    a, b, k = c.angles
    (s1, c1), (s3, c3) = e.first, e.third
    g = f"hypot({m(s1)}, {m(c1)})"
    mid = f"{b} = atan2({g}, {m(e.middle)})" if e.proper else f"{b} = atan2({m(e.middle)}, {g})"
    lock = "; ".join(f"at the {pole} pole {a} = atan2({m(ls)}, {m(lc)}), {k} = 0"
                     for pole, (ls, lc) in zip(("first", "second"), e.lock_first_and_minus()))
    return (f"{mid}; {a} = atan2({m(s1)}, {m(c1)}); {k} = atan2({m(s3)}, {m(c3)}); second solution "
            f"({a} + 180°, {'−' + b if e.proper else '180° − ' + b}, {k} + 180°); {lock}")


def markdown() -> str:
    lines = ["# Rotation conventions", "",
             "Each matrix is the product of elementary rotations derived by Rodrigues' formula; "
             "RᵀR = I and det R = +1 are proved exactly for every entry.", ""]
    for name, c in ALL.items():
        e = extraction(c)
        M = matrix(c)
        names = dict(zip((t1, t2, t3), sp.symbols(" ".join(c.angles))))
        lines += [f"## {name}", "", c.description + ".", "",
                  f"- angles: {', '.join(c.angles)}; axes {c.axes}, {c.frame}; signs {c.signs}; maps {c.maps}"
                  + ("; published as the transpose of the active product" if c.transpose else ""),
                  f"- source: {c.source}" if c.source else "",
                  f"- positive senses: {'; '.join(c.positive)}",
                  f"- middle angle from M[{e.middle[0]}][{e.middle[1]}] (sign {e.middle[2]:+d}), "
                  f"{'proper Euler (cos)' if e.proper else 'Tait–Bryan (sin)'}; at gimbal lock "
                  f"{c.angles[0]} {'+' if e.lock_combination[0] > 0 else '−'} {c.angles[2]} (first pole) and "
                  f"{c.angles[0]} {'+' if e.lock_combination[1] > 0 else '−'} {c.angles[2]} (second pole) are determined",
                  f"- angles from M: {_formulas(c, e)}",
                  "", "```", sp.pretty(M.subs(names), use_unicode=True, wrap_line=False), "```", ""]
    lines += ["Proved:", ""] + [f"- {k}: {'yes' if v else 'NO'}" for c in ALL.values() for k, v in facts(c).items()]
    return "\n".join(l for l in lines if l is not None) + "\n"


def all_facts() -> dict[str, bool]:
    out: dict[str, bool] = dict(quaternion_facts())
    for c in ALL.values():
        out.update(facts(c))
    return out


def data() -> dict:
    from eo_reference.profiles import profiles

    return {"REGISTRY": registry_data(), "PROFILE_REGISTRY": registry_data(PROFILE_REGISTRY),
            # the profiles as read from reference/profiles/*.json (for the candidates, which read no reference code)
            "PROFILES": {name: {k: (tuple(map(tuple, v)) if k in ("camera_from_photogrammetric", "world_from_object") else v)
                                for k, v in p.items() if k in ("representation", "convention", "unit", "maps", "quaternion",
                                                               "camera_from_photogrammetric", "world_from_object", "position",
                                                               "angles")}
                         for name, p in profiles().items()}}
