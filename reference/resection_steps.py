"""``resect --steps``: space resection as lecture Q7–Q8 teaches it.

Conventions
-----------
* The initial approximations are the oracle's closed-form start (Grunert's P3P over well-spread
  triples, reference.resection), *written down as a hand computation would*: the centre to a
  whole object unit (a tenth when the object is smaller than 100 units), the angles to whole
  minutes — the size of an in-flight GNSS/INS start (lecture Q7).  A case's ``initial`` is used
  as given.
* Every shown iteration solves the normal equations N·δ = Aᵀ·P·v of lecture Q8 with the
  oracle's own design matrix and normal matrix (reference.resection._Problem.normal, the
  SymPy-derived Jacobian); iterations are shown until the corrections fall below 1e-15 of
  the unknowns, i.e. while they still change a shown digit; the final values, σ0 and the
  standard deviations are the certified ones of the command's JSON, whose own run (from the
  oracle's unrounded start, to full precision) may take more or fewer iterations: the result's
  title names both counts.
* The shown pose must agree with the certified one (``not-converged`` otherwise): the steps
  never show a different minimum than the oracle publishes.
"""

from __future__ import annotations

from fractions import Fraction

import mpmath
from mpmath import mp

from . import resection
from .catalogue import Catalogue
from .errors import EOError
from .numbers import parse_decimal
from .precision import to_mpf
from .steps import Rounding, certified_render, steps_text

SHOW_BELOW = mpmath.mpf(10) ** -15


def _round_start(p, big: bool):
    out = list(p)
    unit = Fraction(1) if big else Fraction(1, 10)
    for i in range(3):
        out[i] = to_mpf(Fraction(round(Fraction(mpmath.nstr(p[i], 30)) / unit)) * unit)
    for i in range(3, 6):
        minutes = round(Fraction(mpmath.nstr(p[i] * 10800 / mp.pi, 30)))
        out[i] = to_mpf(Fraction(minutes)) * mp.pi / 10800
    return out


def _angle_names(cat, names):
    return [cat.sym(n) for n in names]


def resection_steps(case: resection.ResectionCase, method: str, lang: str, rounding: Rounding, certified: dict | None = None,
                    units: tuple = (None, None)) -> dict:
    """The rendered steps; ``certified`` is the command's certified result (computed when not given),
    ``units`` the case's (image_unit, object_unit) when it names them."""
    cat = Catalogue(lang)

    def build():
        prob = resection._Problem(case)
        names = resection._unknown_names(prob)
        shown = _angle_names(cat, names)
        angle_idx = [i for i, n in enumerate(names) if n in prob.conv["angles"]]
        records = []
        n = len(prob.P)
        records.append(_rec(cat, "given", conv=case.convention, n=n, u=prob.u, r=2 * n - prob.u,
                            f=cat.point(str(parse_decimal(case.f) if False else _dec(case.f))),
                            x0=cat.point(_dec(case.x0)), y0=cat.point(_dec(case.y0))))
        if case.initial_position is not None:
            p = [to_mpf(v) for v in case.initial_position] + [a.radians() for a in case.initial_angles]
            if case.interior:
                p += [prob.f, prob.x0, prob.y0]
            source = "start.case"
        else:
            p = _round_start(prob.starts()[0], max(abs(x) for P in prob.P for x in P) >= 100)
            if case.interior:
                p[6:9] = [prob.f, prob.x0, prob.y0]
            source = "start.closed"
        records.append(_rec(cat, source, values=_pose_text(cat, shown, p, angle_idx, rounding)))
        if method == "separate":
            return records
        it = 0
        while True:
            it += 1
            if it > resection.MAX_ITERATIONS:
                raise EOError("not-converged", "the shown iterations did not converge")
            if it == 1:
                records.append(_design(cat, prob, p, shown))
            N, g, vtpv, delta, p_next = resection.linearised_step(prob, p)
            if it == 1:
                records.append(_rec(cat, "normal", matrix=_matrix_text(cat, N, shown), rhs=_vector_text(cat, g, shown),
                                    vtpv=cat.sig(vtpv, 6)))
            p = p_next
            big = max(abs(delta[i]) for i in range(prob.u))
            scale = 1 + max(abs(a) for a in p)
            records.append(_rec(cat, "iteration", k=it, corrections=_corrections(cat, shown, delta, angle_idx),
                                pose=_pose_text(cat, shown, p, angle_idx, rounding)))
            if big < SHOW_BELOW * scale:
                break
        return records

    records = certified_render(build, digits=40)
    data = certified if certified is not None else resection.resect_certified(case, method, 50)
    if method == "separate":
        n = len(case.points)
        records.append(_rec(cat, "q9", pairs=n * (n - 1) // 2, history=", ".join(cat.point(h) for h in data["history"]),
                            iterations=data["iterations"]))
        records.append(_rec(cat, "q9_angles"))
    shown = sum(1 for r in records if r["key"] == "iteration")
    records.append(_final(cat, data, units, shown))
    heading = cat.t("res.heading", conv=case.convention, method=cat.t("method." + method))
    return {"lang": lang, "round": rounding.mode, "steps": records, "text": steps_text(records, cat, heading)}


def _dec(q: Fraction) -> str:
    from .steps import exact_decimal

    return exact_decimal(q)


def _rec(cat, key, **fields) -> dict:
    return {"key": key, "ref": cat.t(f"res.{key}.ref"), "title": cat.t(f"res.{key}.title", **fields),
            "formula": cat.t(f"res.{key}.formula"), "substitution": cat.t(f"res.{key}.sub", **fields), "results": []}


def _pose_text(cat, shown, p, angle_idx, rounding: Rounding) -> str:
    places = rounding.places if rounding.mode == "places" else 4
    arc = rounding.arc_places if rounding.mode == "places" else 2
    parts = []
    for i, name in enumerate(shown):
        if i in angle_idx:
            parts.append(f"{name} = {cat.dms(p[i] * 180 / mp.pi, arc)}")
        else:
            parts.append(f"{name} = {cat.num(p[i], places)}")
    return ", ".join(parts)


def _corrections(cat, shown, delta, angle_idx) -> str:
    parts = []
    noise = mpmath.mpf(10) ** -30          # below the 40-digit rounding of the unknowns: shown as 0
    for i, name in enumerate(shown):
        value = delta[i] if abs(delta[i]) > noise else mpmath.mpf(0)
        if i in angle_idx:
            parts.append(f"δ{name} = {cat.sig(value * 648000 / mp.pi, 4)}″")
        else:
            parts.append(f"δ{name} = {cat.sig(value, 4)}")
    return ", ".join(parts)


def _matrix_text(cat, M, shown) -> str:
    rows = []
    for i in range(M.rows):
        rows.append(f"{shown[i]:>6}: " + "  ".join(cat.sig(M[i, j], 6).rjust(14) for j in range(M.cols)))
    return "\n".join(rows)


def _vector_text(cat, g, shown) -> str:
    return "\n".join(f"{shown[i]:>6}: {cat.sig(g[i], 6).rjust(14)}" for i in range(g.rows))


def _design(cat, prob, p, shown) -> dict:
    f, x0, y0 = prob.interior(p)
    lines = []
    for pid, (x, y), P in zip(prob.ids, prob.obs, prob.P):
        cx, cy = prob.forward(p[0], p[1], p[2], p[3], p[4], p[5], f, x0, y0, *P)
        J = prob.jacobian(p[0], p[1], p[2], p[3], p[4], p[5], f, x0, y0, *P)
        for label, row, v in (("x", J[0], x - cx), ("y", J[1], y - cy)):
            lines.append(f"{label}_{pid}: " + "  ".join(cat.sig(a, 5).rjust(12) for a in row[: prob.u])
                         + f"   | v = {cat.sig(v, 5)}")
    header = "       " + "  ".join(f"∂/∂{s}".rjust(12) for s in shown)
    return _rec(cat, "design", rows=header + "\n" + "\n".join(lines))


def _final(cat, d: dict, units: tuple = (None, None), shown: int = 0) -> dict:
    """The certified result.  Its title says how many iterations the steps show and how many the oracle's own
    run took (from its own start, to full precision): the two counts differ, and neither is hidden."""
    units = tuple(cat.t(f"unit.{u}") if u and f"unit.{u}" in cat.messages else u for u in units)
    pos = ", ".join(f"{k}_S = {cat.point(_short(v, 4))}" for k, v in d["position"].items())
    ang = ", ".join(f"{cat.t('sym.' + k) if 'sym.' + k in cat.messages else k} = "
                    f"{cat.dms(Fraction(parse_decimal(a['deg'])), 2)}" for k, a in d["angles"].items())
    sigma0 = _sig_text(cat, (d["sigma0"])) if d["sigma0"] is not None else cat.t("res.no_redundancy")
    std = []
    for k, v in (d.get("std") or {}).items():
        name = cat.sym(k)
        if "arcsec" in v:
            std.append(f"m_{name} = {_sig_text(cat, (v['arcsec']))}″")
        else:
            unit = (units[1] or cat.t("unit.object")) if v["unit"].startswith("object") else (units[0] or cat.t("unit.image"))
            std.append(f"m_{name} = {_sig_text(cat, (v['value']))} {unit}")
    res = "; ".join(f"{k}: {_sig_text(cat, (v['vx']))}, {_sig_text(cat, (v['vy']))}" for k, v in d["residuals"].items())
    note = cat.t("res.final.iterations", iterations=d["iterations"], shown=shown) if shown else ""
    return _rec(cat, "final", pos=pos, ang=ang, sigma0=sigma0, std=", ".join(std) or "—", res=res,
                note=note, image_unit=units[0] or cat.t("unit.image"))


def _short(text: str, places: int) -> str:
    from .precision import fraction_text

    return fraction_text(parse_decimal(text), -places)


def _sig_text(cat, text: str) -> str:
    """A certified decimal to 3 significant digits, in the catalogue's notation (·10⁻⁵ in Russian)."""
    return cat.sig(parse_decimal(text), 3)
