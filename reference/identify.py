"""Which convention made these pairs: a search over registry × angle order × angle signs ×
axis flips × transpose × unit, answering every exact explanation.

Conventions
-----------
* A pair is ``{"angles": [a, b, c], "matrix": 3×3}`` (or ``"quaternion"``, four numbers, in place
  of the matrix: tried as Hamilton w-first and Hamilton scalar-last; or ``"rotation_vector"`` in
  place of the angles: R = exp([r]×), with r in radians).
* An explanation is the composition M = D_L · F(R_conv(π(s ⊙ angles in unit))) · D_R: a
  registry convention (reference/profiles included), a permutation π of the given angles, a
  sign per angle, a unit (deg, rad, gon), F = identity or transpose, and axis flips D_L, D_R
  = diag(±1, ±1, ±1) (both proper, or both improper so that M stays a rotation).  Every
  composition whose worst entry deviation over all pairs is within the tolerance is reported,
  simplest first (fewest changes from the convention as published).
* Each distinct matrix is reported once.  Compositions that give the same matrix for every angle
  triple are one explanation, spelled the simplest way (fewest changes, then fewest flipped axes):
  (D_L, D_R) and (−D_L, −D_R) always coincide (−I commutes with everything, so
  −I·X·−I = X and diag(−1, 1, 1)·X·diag(−1, −1, −1) = diag(1, −1, −1)·X), and two registry
  conventions may publish the same matrix (wolf-opk = rxyz transposed).  The other conventions
  of a group are kept under ``same_matrix`` (and named in ``composition``); respellings of the
  same convention (another flip pair, order or sign) are dropped.  "The same for every triple"
  is decided on two fixed generic probe triples (:data:`PROBES`) to 12 digits: distinct
  compositions of these trigonometric products differ there by far more.
* Screening runs at 20 digits, and a survivor is confirmed at the working precision.
* Inputs: the tolerance lies in [0, 1) (0: an exact match only), as for ``rotation --tolerance``;
  every angle is at most ``angles.MAX_TURNS`` turns in the pairs' unit, and a rotation vector's
  length at most that many turns in radians (``out-of-range``).
* Every matrix is checked first: ``not-rotation`` if max |MᵀM − I| exceeds max(tolerance, 1e-3) (rounded matrices pass)
  or det M ≤ 0.
* Flags: a pair is ``identity`` when every angle is zero (within the tolerance), ``small-angles``
  when the largest angle in radians is below √tolerance (the product's order and the
  second-order terms are then below the tolerance, so the order cannot be told), and
  ``gimbal-lock`` when an explaining convention has its middle angle at a pole.  Pairs without
  a flag discriminate.
"""

from __future__ import annotations

import itertools
from fractions import Fraction
from typing import Sequence

import mpmath
from mpmath import mp

from . import representations as rep
from . import rotation
from .errors import EOError
from .precision import to_mpf, working_precision

UNITS = ("deg", "rad", "gon")
ORDERS = tuple(itertools.permutations(range(3)))
SIGNS = tuple(itertools.product((1, -1), repeat=3))
PROPER = ((1, 1, 1), (1, -1, -1), (-1, 1, -1), (-1, -1, 1))
IMPROPER = tuple(tuple(-v for v in d) for d in PROPER)
FLIPS = tuple((a, b) for a in PROPER for b in PROPER) + tuple((a, b) for a in IMPROPER for b in IMPROPER)
LETTERS = ("a", "b", "c")
#: angle triples (in each composition's unit) on which two compositions are compared: generic values, no
#: symmetry (no zero, no right angle, no two equal magnitudes), far from every pole in deg, rad and gon
PROBES = ((Fraction(3711, 100), Fraction(-6137, 100), Fraction(12373, 100)),
          (Fraction(1193, 100), Fraction(7331, 100), Fraction(-15217, 100)))


def _to_rad(value: Fraction, unit: str) -> mpmath.mpf:
    v = to_mpf(value)
    if unit == "deg":
        return v * mp.pi / 180
    if unit == "gon":
        return v * mp.pi / 200
    return v


def check_rotation(M, tolerance, where: str) -> None:
    A = mpmath.matrix([[mpmath.mpf(v) for v in row] for row in M])
    defect = max(abs(x) for x in (A.T * A - mpmath.eye(3)))
    limit = max(tolerance, mpmath.mpf("1e-3"))   # a matrix rounded to 4 decimals stays in
    if defect > limit:
        raise EOError("not-rotation", f"{where}: max |MᵀM − I| = {mpmath.nstr(defect, 3)} exceeds {mpmath.nstr(limit, 3)}: not a rotation")
    if mpmath.det(A) <= 0:
        raise EOError("not-rotation", f"{where}: det M ≤ 0: an improper matrix (a reflection) is no rotation")


def _num(v, field: str) -> mpmath.mpf:
    from .numbers import parse_decimal
    return to_mpf(parse_decimal(v, field))


def _targets(pair: dict, i: int = 0) -> list[tuple[str, tuple]]:
    """(label, matrix) hypotheses for a pair's right-hand side."""
    if "matrix" in pair:
        if len(pair["matrix"]) != 3 or any(len(row) != 3 for row in pair["matrix"]):
            raise EOError("bad-case", f"pairs[{i}].matrix must be 3×3")
        return [("matrix", tuple(tuple(_num(v, f"pairs[{i}].matrix") for v in row) for row in pair["matrix"]))]
    if "quaternion" not in pair or len(pair["quaternion"]) != 4:
        raise EOError("bad-case", f"pairs[{i}] needs a 3×3 matrix or a quaternion of 4 numbers")
    q = [_num(v, f"pairs[{i}].quaternion") for v in pair["quaternion"]]
    return [(f"quaternion {order}", rep.matrix_from_quaternion(q, order, mpmath.mpf("1e-6")))
            for order in ("hamilton-wxyz", "hamilton-xyzw")]


def _variant_matrix(R, flip, transposed):
    (dl, dr) = flip
    if transposed:
        R = rep.transpose(R)
    return tuple(tuple(dl[i] * R[i][j] * dr[j] for j in range(3)) for i in range(3))


def _deviation(A, B) -> mpmath.mpf:
    return max(abs(A[i][j] - B[i][j]) for i in range(3) for j in range(3))


def _changes(order, signs, unit, flip, transposed, given_unit) -> int:
    return ((order != (0, 1, 2)) + sum(s < 0 for s in signs) + (unit != given_unit) + (flip != FLIPS[0])
            + bool(transposed))


def describe(conv: str, order, signs, unit, flip, transposed, target_label="matrix") -> str:
    names = rotation.ALL[conv]["angles"]
    ang = ", ".join(f"{'−' if s < 0 else ''}{LETTERS[k]}" for k, s in zip(order, signs))
    parts = [f"{'transposed ' if transposed else ''}{conv}"]
    dl, dr = flip
    if dl != (1, 1, 1):
        parts.insert(0, f"diag{dl} ×")
    if dr != (1, 1, 1):
        parts.append(f"× diag{dr}")
    text = " ".join(parts) + f", ({', '.join(names)}) = ({ang}) in {unit}"
    return text if target_label == "matrix" else text + f" [{target_label}]"


def _magnitudes_differ(V, T, tol) -> bool:
    """Whether some entry of V and T differ in magnitude by more than tol (stops at the first)."""
    for Vi, Ti in zip(V, T):
        for v, t in zip(Vi, Ti):
            if abs(abs(v) - abs(t)) > tol:
                return True
    return False


#: the most compositions × pairs one run evaluates (a matrix or an entry comparison each; screening and
#: confirmation together): about 9 s of CPU.  Generic pairs need far fewer (100 identical pairs: 34,360);
#: pairs that do not discriminate within the tolerance (small angles, a loose tolerance) could need
#: millions, and are refused ``too-large`` (docs/limits.md)
MAX_WORK = 50_000


class _Work:
    """The evaluations counted against :data:`MAX_WORK`; ``weak``: the flag (:func:`_angle_flag`) of each pair."""

    def __init__(self, tol, weak: list) -> None:
        self.done = 0
        self.tol = tol
        self.weak = weak

    def spend(self, n: int = 1) -> None:
        self.done += n
        if self.done > MAX_WORK:
            head = (f"the pairs do not discriminate the compositions within the tolerance {mpmath.nstr(self.tol, 3)}: "
                    f"more than {MAX_WORK:,} compositions × pairs would be evaluated")
            if all(self.weak):           # a tighter tolerance cannot help: the angles themselves are (nearly) zero
                names = " or ".join(f"`{n}`" for n in sorted(set(self.weak)))
                raise EOError("too-large", f"{head}; every pair is {names} (its angles too small to tell the compositions "
                              "apart): use a pair with larger angles (docs/limits.md)")
            raise EOError("too-large", f"{head}; tighten the tolerance, or use pairs with larger angles (docs/limits.md)")


def _angle_flag(angles, tol) -> str | None:
    """``identity`` when every angle is within the tolerance of 0, ``small-angles`` when the largest one's square is
    (the products of angles the compositions differ by are then below it), else None."""
    biggest = max(abs(v) for v in angles)
    if biggest <= tol:
        return "identity"
    return "small-angles" if biggest ** 2 <= tol else None


def _explanations(conv, pairs_rad, targets, tol, orders, signs_all, flips, given_unit, work: _Work):
    """Compositions of one convention explaining every pair (at the current precision)."""
    out = []
    fn = rotation.matrix_from_angles
    for unit in UNITS:
        for order in orders:
            for signs in signs_all:
                worst_by = {}
                alive = None
                for p_index, (angles, tgts) in enumerate(zip(pairs_rad, targets)):
                    a = angles[unit]
                    work.spend()
                    R = fn(conv, [s * a[k] for k, s in zip(order, signs)])
                    found = {}
                    for t_index, (label, T) in enumerate(tgts):
                        for transposed in (False, True):
                            V = rep.transpose(R) if transposed else R
                            if _magnitudes_differ(V, T, tol):
                                continue   # no flip can help: the magnitudes differ
                            for flip in flips:
                                key = (t_index, transposed, flip)
                                if alive is not None and key not in alive:
                                    continue
                                work.spend()
                                d = _deviation(_variant_matrix(V, flip, False), T)
                                if d <= tol:
                                    found[key] = max(d, worst_by.get(key, 0))
                    alive = set(found)
                    worst_by = found
                    if not alive:
                        break
                for (t_index, transposed, flip), worst in (worst_by.items() if alive else ()):
                    out.append({"convention": conv, "order": order, "signs": signs, "unit": unit, "flip": flip,
                                "transposed": transposed, "target": targets[0][t_index][0], "residual": worst,
                                "changes": _changes(order, signs, unit, flip, transposed, given_unit)})
    return out


_NUM = {"type": ["string", "number"]}
_TRIPLE = {"type": "array", "minItems": 3, "maxItems": 3, "items": _NUM}
SCHEMA = {
    "type": "object", "additionalProperties": False, "required": ["pairs"],
    "properties": {
        "unit": {"enum": ["deg", "rad", "gon"]},
        "tolerance": _NUM,
        "pairs": {"type": "array", "minItems": 1, "items": {
            "type": "object", "additionalProperties": False,
            "properties": {"angles": _TRIPLE, "rotation_vector": _TRIPLE,
                           "matrix": {"type": "array", "minItems": 3, "maxItems": 3, "items": _TRIPLE},
                           "quaternion": {"type": "array", "minItems": 4, "maxItems": 4, "items": _NUM}},
            "oneOf": [{"required": ["angles", "matrix"]}, {"required": ["angles", "quaternion"]},
                      {"required": ["rotation_vector", "matrix"]}]}},
    },
}


def identify_file(path, digits: int = 30) -> dict:
    """``conventions identify --input FILE``: read, validate, search (see the module doc)."""
    from . import casefile, rotation
    from .numbers import parse_decimal

    data = casefile.read_json(path)
    casefile.refuse_too_many(data, "pairs", rotation.MAX_PAIRS, "pairs")
    casefile.validate(data, SCHEMA)
    tol = parse_decimal(data.get("tolerance", "1e-9"), "tolerance")
    rotation.check_tolerance(tol, "tolerance")   # [0, 1), as rotation --tolerance and audit --matrix
    out = identify(data["pairs"], tol, data.get("unit", "deg"), digits=max(30, min(digits, 60)))
    # the registry entries that match exactly as published (or transposed), in the given unit and order
    out["matches"] = [{"convention": e["convention"], "variant": "transposed" if e["transposed"] else "as published"}
                      for head in out["explanations"] for e in [head, *head["same_matrix"]]
                      if e["order"] == [0, 1, 2] and e["signs"] == [1, 1, 1] and e["unit"] == data.get("unit", "deg")
                      and e["left_flip"] == [1, 1, 1] and e["right_flip"] == [1, 1, 1]]
    return out


def _pair_angles(pair: dict, i: int, given_unit: str) -> dict:
    """The pair's angles in radians as read in each unit; ``out-of-range`` beyond
    :data:`angles.MAX_TURNS` turns in the unit the pairs are given in."""
    from .angles import check_turns
    from .numbers import parse_decimal

    vals = [parse_decimal(v, f"pairs[{i}].angles") for v in pair["angles"]]
    if len(vals) != 3:
        raise EOError("bad-case", f"pairs[{i}].angles must hold 3 numbers")
    for k, (v, text) in enumerate(zip(vals, pair["angles"])):
        check_turns(v, given_unit, text, f"pairs[{i}].angles[{k}]")
    return {u: [_to_rad(v, u) for v in vals] for u in UNITS}


def identify(pairs: Sequence[dict], tolerance: Fraction, given_unit: str = "deg", conventions: Sequence[str] | None = None,
             digits: int = 30, full_search: bool = True) -> dict:
    """Every composition explaining all pairs, with flags (see the module doc)."""
    if not pairs:
        raise EOError("bad-case", "identify needs at least one pair")
    names = list(conventions or rotation.ALL)
    orders = ORDERS if full_search else ((0, 1, 2),)
    signs_all = SIGNS if full_search else ((1, 1, 1),)
    flips = FLIPS if full_search else (FLIPS[0],)
    with working_precision(digits):
        tol = to_mpf(tolerance)
        targets = [_targets(p, i) for i, p in enumerate(pairs)]
        for i, tg in enumerate(targets):
            for label, T in tg:
                check_rotation(T, tol, f"pairs[{i}] ({label})")
        pairs_rad = [_pair_angles(p, i, given_unit) if "angles" in p else None for i, p in enumerate(pairs)]
        if any(p is None for p in pairs_rad):
            return _identify_rvec(pairs, targets, tol)
        with working_precision(20):
            work = _Work(tol, [_angle_flag(a[given_unit], tol) for a in pairs_rad])
            screened = [e for c in names for e in _explanations(c, pairs_rad, targets, tol * 2 + mpmath.mpf("1e-15"), orders, signs_all, flips, given_unit, work)]
        confirmed = []
        for e in screened:
            got = _explanations(e["convention"], pairs_rad, targets, tol, (e["order"],), (e["signs"],), (e["flip"],), given_unit, work)
            confirmed += [g for g in got if g["unit"] == e["unit"] and g["transposed"] == e["transposed"] and g["target"] == e["target"]]
        confirmed.sort(key=lambda e: (e["changes"], _flipped_axes(e), e["residual"], e["convention"]))
        flags = _flags(pairs_rad, confirmed, tol, given_unit)
        nearest = [] if confirmed else _nearest(names, pairs_rad, targets, given_unit)
        return {"tolerance": mpmath.nstr(tol, 3), "pairs": len(pairs),
                "explanations": _distinct(confirmed),
                "flags": flags,
                "discriminating_pairs": [i for i, f in enumerate(flags) if not f],
                "nearest": nearest}


def _flipped_axes(e: dict) -> int:
    return sum(v < 0 for d in e["flip"] for v in d)


def _probe_matrix(e: dict) -> tuple:
    """The composition's matrix on :data:`PROBES`, its entries to 12 digits (a hashable key)."""
    key = []
    with working_precision(30):
        for probe in PROBES:
            a = [_to_rad(v, e["unit"]) for v in probe]
            R = rotation.matrix_from_angles(e["convention"], [s * a[k] for k, s in zip(e["order"], e["signs"])])
            M = _variant_matrix(rep.transpose(R) if e["transposed"] else R, e["flip"], False)
            key += [mpmath.nstr(v, 12, min_fixed=-1, max_fixed=1) if abs(v) > mpmath.mpf("1e-20") else "0"
                    for row in M for v in row]
    return tuple(key)


def _distinct(confirmed: list[dict]) -> list[dict]:
    """One public explanation per distinct matrix (``confirmed`` is sorted simplest first): the first of each
    group, with the simplest spelling of every other convention of the group under ``same_matrix``."""
    groups: dict[tuple, list[dict]] = {}
    for e in confirmed:
        groups.setdefault((e["target"], _probe_matrix(e)), []).append(e)
    out = []
    for members in groups.values():
        head, seen = _public(members[0]), {(members[0]["convention"], members[0]["transposed"])}
        same = []
        for e in members[1:]:
            if (e["convention"], e["transposed"]) not in seen:
                seen.add((e["convention"], e["transposed"]))
                same.append(_public(e))
        head["same_matrix"] = same
        if same:
            head["composition"] += "; the same matrix as " + "; ".join(x["composition"] for x in same)
        out.append(head)
    return out


def _public(e: dict) -> dict:
    return {"composition": describe(e["convention"], e["order"], e["signs"], e["unit"], e["flip"], e["transposed"], e["target"]),
            "convention": e["convention"], "order": list(e["order"]), "signs": list(e["signs"]), "unit": e["unit"],
            "left_flip": list(e["flip"][0]), "right_flip": list(e["flip"][1]), "transposed": e["transposed"],
            "target": e["target"], "residual": mpmath.nstr(e["residual"], 3), "changes": e["changes"]}


def _flags(pairs_rad, confirmed, tol, unit) -> list[list[str]]:
    out = []
    for i, angles in enumerate(pairs_rad):
        a = angles[unit]
        f = [flag] if (flag := _angle_flag(a, tol)) else []
        for e in confirmed[:50]:
            aa = angles[e["unit"]]
            mid = e["signs"][1] * aa[e["order"][1]]
            proper = rotation.ALL[e["convention"]]["extraction"]["proper"]
            g = abs(mpmath.sin(mid)) if proper else abs(mpmath.cos(mid))
            if g <= mpmath.sqrt(tol) and "gimbal-lock" not in f:
                f.append("gimbal-lock")
        out.append(f)
    return out


def _nearest(names, pairs_rad, targets, given_unit) -> list[dict]:
    """The closest compositions (registry as published or transposed, every order and unit), with the tolerance each would need."""
    best = []
    with working_precision(20):
        for conv in names:
            for unit in UNITS:
                for transposed in (False, True):
                    worst = mpmath.mpf(0)
                    for angles, tgts in zip(pairs_rad, targets):
                        R = _variant_matrix(rotation.matrix_from_angles(conv, angles[unit]), FLIPS[0], transposed)
                        worst = max(worst, min(_deviation(R, T) for _, T in tgts))
                    best.append((worst, conv, unit, transposed))
    best.sort(key=lambda b: (b[0], b[1]))
    return [{"composition": describe(c, (0, 1, 2), (1, 1, 1), u, FLIPS[0], t), "tolerance_needed": mpmath.nstr(w, 3)}
            for w, c, u, t in best[:5]]


def _identify_rvec(pairs, targets, tol) -> dict:
    """Pairs of a rotation vector and a matrix: is M = R(r) or R(r)ᵀ (radians)?"""
    worst = {False: mpmath.mpf(0), True: mpmath.mpf(0)}
    for i, (p, tg) in enumerate(zip(pairs, targets)):
        if "rotation_vector" not in p:
            raise EOError("bad-case", f"pairs[{i}] has neither angles nor rotation_vector")
        from .angles import check_rotation_vector
        from .numbers import parse_decimal
        r = [parse_decimal(v, f"pairs[{i}].rotation_vector") for v in p["rotation_vector"]]
        check_rotation_vector(r, f"pairs[{i}].rotation_vector")
        R = rep.matrix_from_rotation_vector([to_mpf(v) for v in r])
        for t in (False, True):
            worst[t] = max(worst[t], min(_deviation(_variant_matrix(R, FLIPS[0], t), T) for _, T in tg))
    expl = [{"composition": ("transposed " if t else "") + "rotation vector (OpenCV Rodrigues: R = exp([r]×), radians)",
             "transposed": t, "residual": mpmath.nstr(w, 3)} for t, w in worst.items() if w <= tol]
    flags = [["identity"] if all(parse_abs_zero(v) for v in p["rotation_vector"]) else [] for p in pairs]
    return {"tolerance": mpmath.nstr(tol, 3), "pairs": len(pairs), "explanations": expl, "flags": flags,
            "discriminating_pairs": [i for i, f in enumerate(flags) if not f], "nearest": [] if expl else
            [{"composition": ("transposed " if t else "") + "rotation vector", "tolerance_needed": mpmath.nstr(w, 3)} for t, w in worst.items()]}


def parse_abs_zero(v) -> bool:
    from .numbers import parse_decimal
    return parse_decimal(v, "rotation_vector") == 0
