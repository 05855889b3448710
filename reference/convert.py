"""``eo-reference convert``: a full pose (rotation and position) from one profile to another.

Conventions
-----------
* The hub of every conversion is R_c, the rotation from the object frame to the
  photogrammetric camera frame (x right, y up, z backwards), and C, the camera centre in the
  object frame.  A profile (reference/profiles/*.json) states its published matrix M (from its
  angles, matrix, rotation vector or quaternion), the direction M maps, its camera axes
  P (profile camera = P · photogrammetric camera) and world axes W (profile world = W · object),
  and its position form.  Then R_prof = M (camera ← world) or Mᵀ (world ← camera) and
  R_c = Pᵀ · R_prof · W; the target is built by the inverse steps.  Translation t = −R_prof·C_prof.
* Angles are read in the profile's unit unless ``unit`` overrides it (deg, rad, gon, dms; only
  for an Euler source: a matrix, quaternion or rotation vector (radians) refuses it, ``usage``).
  Angles, and a rotation vector's length, are at most ``angles.MAX_TURNS`` turns.  The
  answer gives both Euler solutions (or the gimbal-lock family), the canonical quaternion and
  rotation vector (other sign / half turn flagged), and is certified at two precisions.
* Euler angles are answered in degrees (and radians, DMS) *and* in the target profile's own
  unit (``unit``, ``solutions_in_unit``): a gon profile (patb-opk, 400 gon = 360°) gets its
  angles in gon, labelled as such, beside the degrees.  The gon values are the certified degrees
  times 10/9, certified with the degrees' own disagreement scaled by 10/9.  (The golden convert
  family publishes degrees for every target; golden/README.md says so.)
"""

from __future__ import annotations

from fractions import Fraction
from typing import Sequence

import mpmath

from . import representations as rep
from . import rotation
from .angles import angle_value, check_rotation_vector, parse_angle
from .errors import EOError
from .numbers import parse_decimal
from .precision import GUARD_DIGITS, MIN_CERTIFIED_DIGITS, Certified, certify, certify_leaf, to_mpf, working_precision
from .profiles import profiles

MATRIX_TOLERANCE = Fraction(1, 10**6)


def profile(name: str) -> dict:
    try:
        return profiles()[name]
    except KeyError:
        raise EOError("unknown-convention", f"{name!r} is not a profile; see `eo-reference conventions profiles`") from None


def convention_name(p: dict) -> str:
    return p.get("convention", p["name"])


def _int_matrix(m) -> tuple:
    return tuple(tuple(mpmath.mpf(v) for v in row) for row in m)


def rotation_count(p: dict) -> int:
    return {"euler": 3, "matrix": 9, "rotation-vector": 3, "quaternion": 4}[p["representation"]]


def parse_rotation(p: dict, texts: Sequence[str], unit: str | None = None) -> list:
    """Exact values (ExactAngle or Fraction) of a profile's rotation from text."""
    n = rotation_count(p)
    if len(texts) != n:
        raise EOError("usage", f"{p['name']} ({p['representation']}) takes {n} rotation numbers, got {len(texts)}")
    if p["representation"] == "euler":
        return [parse_angle(t, unit or p["unit"], f"rotation[{i}]") for i, t in enumerate(texts)]
    if unit is not None:   # a vector, quaternion or matrix has no unit to choose: ignoring it would change the pose
        euler = ", ".join(q["name"] for q in profiles().values() if q["representation"] == "euler")
        raise EOError("usage", f"--unit applies only to a source of Euler angles ({euler}); {p['name']} gives a "
                               f"{p['representation']}" + (", always in radians" if p["representation"] == "rotation-vector" else ""))
    values = [parse_decimal(t, f"rotation[{i}]") for i, t in enumerate(texts)]
    if p["representation"] == "rotation-vector":
        check_rotation_vector(values, "--rotation")
    return values


def published_matrix(p: dict, values: Sequence) -> tuple:
    """The matrix M a profile publishes, from exact values, at the working precision."""
    kind = p["representation"]
    if kind == "euler":
        return rotation.matrix_from_angles(convention_name(p), [a.radians() for a in values])
    v = [to_mpf(x) for x in values]
    if kind == "matrix":
        R, _ = rotation.nearest_rotation([v[0:3], v[3:6], v[6:9]], to_mpf(MATRIX_TOLERANCE))
        return R
    if kind == "rotation-vector":
        return rep.matrix_from_rotation_vector(v)
    return rep.matrix_from_quaternion(v, p["quaternion"], to_mpf(MATRIX_TOLERANCE))


def hub_rotation(p: dict, M) -> tuple:
    """R_c (object → photogrammetric camera) from a profile's published matrix."""
    R_prof = M if p["maps"] == "camera ← world" else rep.transpose(M)
    P, W = _int_matrix(p["camera_from_photogrammetric"]), _int_matrix(p["world_from_object"])
    return rep.matmul(rep.matmul(rep.transpose(P), R_prof), W)


def profile_rotation(p: dict, R_c) -> tuple:
    """The camera ← world matrix of profile ``p`` (its own axes) for the hub rotation R_c."""
    P, W = _int_matrix(p["camera_from_photogrammetric"]), _int_matrix(p["world_from_object"])
    return rep.matmul(rep.matmul(P, R_c), rep.transpose(W))


def hub_centre(p: dict, R_prof, position) -> tuple:
    W = _int_matrix(p["world_from_object"])
    C_prof = position if p["position"] == "centre" else tuple(-v for v in rep.matvec(rep.transpose(R_prof), position))
    return rep.matvec(rep.transpose(W), C_prof)


def express(p: dict, R_c, C) -> dict:
    """A pose in profile ``p``: its rotation in its own representation and its position."""
    R_prof = profile_rotation(p, R_c)
    M = R_prof if p["maps"] == "camera ← world" else rep.transpose(R_prof)
    W = _int_matrix(p["world_from_object"])
    C_prof = rep.matvec(W, C)
    position = list(C_prof) if p["position"] == "centre" else [-v for v in rep.matvec(R_prof, C_prof)]
    out: dict = {"profile": p["name"], "representation": p["representation"], "position_form": p["position"],
                 "position": position, "matrix": [list(r) for r in M]}
    kind = p["representation"]
    if kind == "euler":
        sol = rotation.angles_from_matrix(convention_name(p), M)
        out["angle_names"] = list(p["angles"])
        out["solutions"] = [[angle_value(a) for a in s] for s in sol.solutions]
        out["gimbal_lock"] = sol.gimbal_lock
    elif kind == "rotation-vector":
        r, half = rep.rotation_vector_from_matrix(M)
        out["rotation_vector"] = list(r)
        out["half_turn"] = half
    elif kind == "quaternion":
        q = rep.quaternion_from_matrix(M)
        out["quaternion"] = list(rep.from_hamilton_wxyz(q, p["quaternion"]))
        out["quaternion_other_sign"] = [-v for v in out["quaternion"]]
        out["quaternion_order"] = p["quaternion"]
    return out


def convert_exact(source: dict, target: dict, values: Sequence, position: Sequence[Fraction], explain: bool = False) -> dict:
    """Evaluate the conversion at the working precision (to be called inside a precision context)."""
    M = published_matrix(source, values)
    R_prof = M if source["maps"] == "camera ← world" else rep.transpose(M)
    pos = tuple(to_mpf(v) for v in position)
    R_c = hub_rotation(source, M)
    C = hub_centre(source, R_prof, pos)
    result = {"from": source["name"], "to": target["name"], "pose": express(target, R_c, C)}
    if explain:
        P, W = source["camera_from_photogrammetric"], source["world_from_object"]
        Pt, Wt = target["camera_from_photogrammetric"], target["world_from_object"]
        R_t = profile_rotation(target, R_c)
        result["chain"] = [
            {"step": f"M = {source['name']} published matrix ({source['maps']}) from its {source['representation']}", "matrix": [list(r) for r in M]},
            {"step": "R_src = camera ← world of the source" + (" (M)" if source["maps"] == "camera ← world" else " (Mᵀ)"), "matrix": [list(r) for r in R_prof]},
            {"step": f"P_src = {P}, W_src = {W}; R_c = P_srcᵀ · R_src · W_src (object → photogrammetric camera)", "matrix": [list(r) for r in R_c]},
            {"step": f"C = W_srcᵀ · C_src{'' if source['position'] == 'centre' else ' with C_src = −R_srcᵀ·t'} (centre in the object frame)", "vector": list(C)},
            {"step": f"P_dst = {Pt}, W_dst = {Wt}; R_dst = P_dst · R_c · W_dstᵀ (camera ← world of the target)", "matrix": [list(r) for r in R_t]},
            {"step": f"target published matrix ({target['maps']})" + ("" if target["maps"] == "camera ← world" else " = R_dstᵀ"), "matrix": result["pose"]["matrix"]},
        ]
    return result


def convert(source_name: str, target_name: str, rotation_texts: Sequence[str], position_texts: Sequence[str],
            unit: str | None = None, digits: int = 50, explain: bool = False) -> dict:
    """The certified conversion of one pose (see the module doc)."""
    source, target = profile(source_name), profile(target_name)
    values = parse_rotation(source, rotation_texts, unit)
    if len(position_texts) != 3:
        raise EOError("usage", f"the position has 3 components, got {len(position_texts)}")
    position = [parse_decimal(t, f"position[{i}]") for i, t in enumerate(position_texts)]
    result = certify(lambda: convert_exact(source, target, values, position, explain), digits)
    pose = result["pose"]
    if pose["representation"] == "euler":
        pose["unit"] = target["unit"]
        pose["solutions_in_unit"] = [[_in_unit(a, target["unit"], digits) for a in s] for s in pose["solutions"]]
    return result


#: one degree in each profile unit (exact)
_PER_DEGREE = {"gon": Fraction(10, 9)}


def _in_unit(angle: dict, unit: str, digits: int) -> Certified:
    """A certified angle (``{"deg", "rad"}`` of Certified) in a profile ``unit`` (deg, rad, gon).

    gon = deg × 10/9 exactly: the high-precision degrees and their two-precision disagreement are
    both scaled, then certified as one value again (so no digit is published that the degrees did
    not certify).
    """
    if unit in ("deg", "rad"):
        return angle[unit]
    deg = angle["deg"]
    with working_precision(2 * (digits + GUARD_DIGITS)):
        k = to_mpf(_PER_DEGREE[unit])
        high = deg.value * k
        low = (deg.value + deg.err) * k
    # ×10/9 can move the disagreement into the next decade while the value stays in its own, one digit fewer:
    # the degrees passed the minimum, so the gon value may publish one digit less than they did, never fail
    return certify_leaf(low, high, digits, f"angle in {unit}", minimum=min(MIN_CERTIFIED_DIGITS, max(1, deg.digits - 1)))


def render_text(result: dict) -> str:
    pose = result["pose"]
    lines = [f"{result['from']} → {result['to']}"]
    if "chain" in result:
        for step in result["chain"]:
            lines.append(f"  {step['step']}")
            for row in step.get("matrix", []):
                lines.append("    [" + ", ".join(_short(v) for v in row) + "]")
            if "vector" in step:
                lines.append("    (" + ", ".join(_short(v) for v in step["vector"]) + ")")
    if pose["representation"] == "euler":
        unit = pose["unit"]
        for k, (sol, in_unit) in enumerate(zip(pose["solutions"], pose["solutions_in_unit"])):
            label = "solution" if k == 0 else "other solution"
            if unit != "deg":     # the profile's own unit first, then the degrees
                lines.append(f"{label} ({unit}, the profile's unit): " + ", ".join(
                    f"{n} = {v} {unit}" for n, v in zip(pose["angle_names"], in_unit)))
                label = " " * len(label) + " (degrees)"
            lines.append(f"{label}: " + ", ".join(f"{n} = {a['deg']}°" for n, a in zip(pose["angle_names"], sol)))
        if pose["gimbal_lock"]:
            lines.append(f"gimbal lock: only {pose['gimbal_lock']} is determined")
    elif pose["representation"] == "rotation-vector":
        lines.append("rotation vector: " + ", ".join(str(v) for v in pose["rotation_vector"])
                     + ("  (half turn: its negative is the same rotation)" if pose["half_turn"] else ""))
    elif pose["representation"] == "quaternion":
        lines.append(f"quaternion ({pose['quaternion_order']}): " + ", ".join(str(v) for v in pose["quaternion"])
                     + "  (its negative is the same rotation)")
    else:
        lines += ["matrix:"] + ["  [" + ", ".join(str(v) for v in row) + "]" for row in pose["matrix"]]
    lines.append(f"{'camera centre' if pose['position_form'] == 'centre' else 'translation t = −R·C'}: "
                 + ", ".join(str(v) for v in pose["position"]))
    return "\n".join(lines)


def _short(v) -> str:
    text = str(v)
    return text if len(text) <= 14 else text[:14] + "…"
