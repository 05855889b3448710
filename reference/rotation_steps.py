"""``rotation --steps``: the matrix from its elementary rotations (lecture Q2), and the angles back.

Conventions
-----------
* The elementary factors are the registry's own matrix function with the other two angles set
  to zero (M(t1, 0, 0), M(0, t2, 0), M(0, 0, t3)), so no matrix is typed here; the order of
  their product is the one that reproduces M (shown, and checked to the working precision).
* The angles back use the registry's extraction rule (reference.rotation.angles_from_matrix):
  the middle angle from one entry (arcsin for Tait–Bryan sequences, arccos for proper Euler),
  the outer two from atan2 of two entries each; for lecture-first-system these are the
  lecture's α = arctg(a3/c3), ω = arcsin(−b3), κ = arctg(b1/b2) (Q9).
* Entries are named a1…c3 (rows a, b, c) for lecture-first-system, m11…m33 otherwise.
"""

from __future__ import annotations

import mpmath
from mpmath import mp

from . import rotation
from .catalogue import Catalogue
from .errors import EOError
from .precision import to_mpf
from .steps import Rounding, certified_render, steps_text


def _label(name: str, i: int, j: int) -> str:
    return f"{'abc'[i]}{j + 1}" if name == "lecture-first-system" else f"m{i + 1}{j + 1}"


def _matrix(cat, M, places) -> str:
    return "\n".join("  ".join(cat.num(M[i][j], places).rjust(places + 4) for j in range(3)) for i in range(3))


def _mul(A, B):
    return [[mpmath.fsum(A[i][k] * B[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def rotation_steps(name: str, angles=None, matrix=None, tolerance=None, lang: str = "en", rounding: Rounding = Rounding()) -> dict:
    cat = Catalogue(lang)
    conv = rotation.convention(name)
    names = [cat.sym(n) for n in conv["angles"]]
    maps = cat.t("maps." + conv["maps"].replace(" ← ", "_from_"))   # "object ← image" → maps.object_from_image
    places = rounding.places if rounding.mode == "places" else 9
    arc = rounding.arc_places if rounding.mode == "places" else 2

    def rec(key, **f):
        return {"key": key, "ref": cat.t(f"rot.{key}.ref"), "title": cat.t(f"rot.{key}.title", **f),
                "formula": cat.t(f"rot.{key}.formula", **f), "substitution": cat.t(f"rot.{key}.sub", **f), "results": []}

    def build():
        out = []
        if angles is not None:
            rad = [a.radians() for a in angles]
            M = [list(r) for r in rotation.matrix_from_angles(name, rad)]
            zero = mpmath.mpf(0)
            factors = []
            for k in range(3):
                t = [zero, zero, zero]
                t[k] = rad[k]
                F = [list(r) for r in rotation.matrix_from_angles(name, t)]
                factors.append(F)
                out.append(rec("factor", k=k + 1, angle=names[k], axis=conv["axes"][k].upper(), frame=cat.t("frame." + conv["frame"]),
                               value=cat.dms(rad[k] * 180 / mp.pi, arc), matrix=_matrix(cat, F, places)))
            tiny = mpmath.mpf(10) ** (-(mp.dps - 5))
            orders = {"1·2·3": _mul(_mul(factors[0], factors[1]), factors[2]),
                      "3·2·1": _mul(_mul(factors[2], factors[1]), factors[0])}
            order = next((o for o, P in orders.items() if max(abs(P[i][j] - M[i][j]) for i in range(3) for j in range(3)) <= tiny), None)
            if order is None:
                raise EOError("internal", f"{name}: the elementary factors do not compose to the registry matrix")
            product = " · ".join(f"M_{names[int(c) - 1]}" for c in order.split("·"))
            entries = ", ".join(f"{_label(name, i, j)} = {cat.num(M[i][j], places)}" for i in range(3) for j in range(3))
            out.append(rec("product", product=product, maps=maps, matrix=_matrix(cat, M, places), entries=entries))
            R = M
        else:
            exact = [[to_mpf(matrix[3 * i + j]) for j in range(3)] for i in range(3)]
            R, defect = rotation.nearest_rotation(exact, to_mpf(tolerance))
            R = [list(r) for r in R]
            out.append(rec("given", defect=cat.sig(defect, 3), matrix=_matrix(cat, R, places)))
        sol = rotation.angles_from_matrix(name, R)
        e = conv["extraction"]

        def ent(spec):
            r, k, s = spec
            return ("−" if s < 0 else "") + _label(name, r, k), s * R[r][k]

        mid_label, mid = ent(e["middle"])
        (s1l, s1), (c1l, c1) = ent(e["first"][0]), ent(e["first"][1])
        (s3l, s3), (c3l, c3) = ent(e["third"][0]), ent(e["third"][1])
        first = sol.solutions[0]
        out.append(rec("back", fn="arccos" if e["proper"] else "arcsin", a1=names[0], a2=names[1], a3=names[2],
                       m=mid_label, s1=s1l, c1=c1l, s3=s3l, c3=c3l,
                       mv=cat.num(mid, places), s1v=cat.num(s1, places), c1v=cat.num(c1, places),
                       s3v=cat.num(s3, places), c3v=cat.num(c3, places),
                       v1=cat.dms(first[0] * 180 / mp.pi, arc), v2=cat.dms(first[1] * 180 / mp.pi, arc),
                       v3=cat.dms(first[2] * 180 / mp.pi, arc)))
        if len(sol.solutions) > 1:
            second = sol.solutions[1]
            out.append(rec("second", a1=names[0], a2=names[1], a3=names[2], v1=cat.dms(second[0] * 180 / mp.pi, arc),
                           v2=cat.dms(second[1] * 180 / mp.pi, arc), v3=cat.dms(second[2] * 180 / mp.pi, arc)))
        if sol.gimbal_lock:
            out.append(rec("lock", combo=sol.gimbal_lock))
        return out

    recs = certified_render(build)
    return {"lang": lang, "round": rounding.mode, "steps": recs, "text": steps_text(recs, cat, cat.t("rot.heading", conv=name, maps=maps))}
