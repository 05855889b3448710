"""Step-by-step solutions (``--steps``): the paper's chain (1)–(8) as a hand computation.

Conventions
-----------
* A chain is a list of :class:`Step` records of raw values (mpf at the working precision):
  which source equation (``ref``), the fields substituted into its formula, and which of them
  are its results.  Words and formulas come from the message catalogue (reference/lang/),
  numbers are formatted by reference.catalogue; nothing here is prose.
* What a step *carries* forward is decided by a ``take(name, value, kind, places)`` callback:
  the exact value (``--round`` none), the value rounded as displayed (a hand computation:
  ``--round paper`` with the paper's printed places, or ``--places N``), or a student's own
  figure (reference.check replays the chain from it).  With exact carrying the chain's results
  equal reference.tacheometer.solve (tests/test_steps.py holds them together).
* Displayed text is certified like any published value: the chain is built and rendered at
  two working precisions and must render identically (``uncertified`` otherwise).
* Kinds: ``len`` (metres), ``mm`` (a length shown in millimetres), ``coef`` (dimensionless),
  ``ang`` (an angle in radians, shown in DMS), ``sig`` (significant digits), ``text``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Callable

import mpmath
from mpmath import mp

from . import plane as planes
from . import tacheometer
from ._generated.telescope import camera_offset
from .angles import direction_from_increments, normalise
from .catalogue import Catalogue
from .errors import EOError
from .precision import fraction_of, fraction_text, to_mpf, working_precision

#: decimals printed by the paper for each quantity (seconds of arc for angles) — paper Tables 2, 4, 7
PAPER_PLACES = {
    "A": 7, "B": 7, "C": 7, "D": 5, "residual": 1, "X_S": 6, "Y_S": 6, "Z_S": 6, "lambda": 7, "l": 5,
    "X_N": 5, "Y_N": 5, "Z_N": 5, "check": 6, "dX": 6, "dY": 5, "ratio": 7, "rhumb": 3, "gamma_Y": 3,
    "gamma_YV": 3, "alpha": 2, "nu": 1, "omega": 1, "kappa": 1, "gamma": 1, "theta": 1, "Mz": 1,
    "d_alpha": 1, "d_omega": 1, "d_kappa": 1, "oX": 6, "oY": 6, "oZ": 6,
}
#: the printed figure of each quantity of image 357 (reference.printed), by step field name
def _printed_357() -> dict:
    from .printed import T2, T7, TABLE_4, TABLE_4_CHECK

    out = {k: T2[k] for k in "ABCD"}
    out.update({k: T7[k] for k in ("X_S", "Y_S", "Z_S", "dX", "dY", "rhumb", "gamma_Y", "gamma_YV", "alpha", "nu",
                                   "omega", "kappa")})
    out.update(dict(zip(("X_N", "Y_N", "Z_N"), TABLE_4)))
    out["check"] = TABLE_4_CHECK
    out["quarter"] = T7["quarter"]
    return out


@dataclass(frozen=True)
class Rounding:
    """How a hand computation rounds: ``paper`` (the paper's printed places), ``places`` or ``none``."""

    mode: str = "none"
    places: int = 4
    arc_places: int = 1

    def __post_init__(self):
        if self.mode not in ("paper", "places", "none"):
            raise EOError("usage", f"--round {self.mode!r}: use paper or none (or --places N)")
        if not (0 <= self.places <= 20 and 0 <= self.arc_places <= 12):
            raise EOError("out-of-range", "--places must lie in 0…20 and --arc-places in 0…12")

    @property
    def carries_rounded(self) -> bool:
        return self.mode != "none"

    def decimals(self, name: str, kind: str) -> int:
        if kind == "sig":
            return PAPER_PLACES.get(name, 6)
        if self.mode == "paper" and name in PAPER_PLACES:
            return PAPER_PLACES[name]
        if self.mode == "none":
            return {"ang": 4, "mm": 3, "sig": 6}.get(kind, 9)
        if kind == "ang":
            return self.arc_places
        if kind == "mm":
            return max(0, self.places - 3)
        return self.places


def round_value(value: mpmath.mpf, kind: str, places: int) -> mpmath.mpf:
    """The value a hand computation writes down: lengths to ``places`` decimals, angles to
    ``places`` decimals of a second of arc (exact half-even rounding)."""
    if kind in ("len", "coef"):
        return to_mpf(Fraction(fraction_text(fraction_of(value), -places)))
    if kind == "mm":
        return to_mpf(Fraction(fraction_text(fraction_of(value * 1000), -places))) / 1000
    if kind == "ang":
        seconds = Fraction(fraction_text(fraction_of(value * 648000 / mp.pi), -places))
        return to_mpf(seconds) * mp.pi / 648000
    return value


Take = Callable[[str, mpmath.mpf, str, int], mpmath.mpf]


@dataclass
class Step:
    """One step: its key, the source reference, the fields of its formula and which are results."""

    key: str
    ref: str
    fields: dict = field(default_factory=dict)       # name -> (value, kind)
    results: tuple = ()
    extra: dict = field(default_factory=dict)        # template fields that are texts


class Chain:
    """Builds steps and carries values through ``take``."""

    def __init__(self, rounding: Rounding, take: Take | None = None, note: Callable[[str, str], None] | None = None):
        self.rounding = rounding
        self.steps: list[Step] = []
        self._take = take
        self._note = note

    def note(self, name: str, value: str) -> None:
        """A discrete result (the quarter) that a checker may judge; nothing is carried."""
        if self._note is not None:
            self._note(name, value)

    def carry(self, name: str, value, kind: str):
        places = self.rounding.decimals(name, kind)
        if self._take is not None:
            return self._take(name, value, kind, places)
        if self.rounding.carries_rounded and kind in ("len", "coef", "ang", "mm"):
            return round_value(value, kind, places)
        return value

    def step(self, key: str, ref: str, given: dict, results: dict, **extra) -> dict:
        """Record a step; return its results as carried."""
        carried = {n: self.carry(n, v, k) for n, (v, k) in results.items()}
        fields = dict(given)
        fields.update({n: (carried[n], k) for n, (v, k) in results.items()})
        self.steps.append(Step(key, ref, fields, tuple(results), extra))
        return carried


def _deg(rad):
    return rad * 180 / mp.pi


def tacheometer_chain(case: tacheometer.TacheometerCase, chain: Chain) -> dict:
    """Paper (1)–(8) step by step; returns the carried values by name."""
    ids = [pid for pid, _ in case.control_points]
    pts = [[to_mpf(c) for c in xyz] for _, xyz in case.control_points]
    gamma = case.horizontal_angle.radians()
    theta = case.zenith_distance.radians()
    Mz = case.zenith_place.radians()
    nu_exact = tacheometer.vertical_angle(case.zenith_place, case.zenith_distance)

    # camera centre S (Table 3 offsets turned with the telescope; or given)
    if case.camera_centre is not None:
        S = chain.step("S", "S_given", {}, {f"{a}_S": (to_mpf(v), "len") for a, v in zip("XYZ", case.camera_centre)})
    else:
        I = [to_mpf(v) for v in case.station]
        off = [to_mpf(v) for v in case.camera_offset]
        o = camera_offset(gamma, nu_exact, *off)
        given = {"X_I": (case.station[0], "in"), "Y_I": (case.station[1], "in"), "Z_I": (case.station[2], "in"),
                 "dX_o": (case.camera_offset[0], "in"), "dY_o": (case.camera_offset[1], "in"),
                 "dZ_o": (case.camera_offset[2], "in"),
                 "gamma": (gamma, "ang"), "nu": (nu_exact, "ang"),
                 "oX": (o[0], "len"), "oY": (o[1], "len"), "oZ": (o[2], "len")}
        S = chain.step("S", "S_offset", given, {f"{a}_S": (I[i] + o[i], "len") for i, a in enumerate("XYZ")})
    S = [S["X_S"], S["Y_S"], S["Z_S"]]

    # (1) plane, least squares, unit normal towards S
    n = len(pts)
    centroid = [mpmath.fsum(p[i] for p in pts) / n for i in range(3)]
    fitted = planes.fit_plane(pts, "orthogonal", towards=S)
    given = {"n": (mpmath.mpf(n), "int"), "Xc": (centroid[0], "len"), "Yc": (centroid[1], "len"), "Zc": (centroid[2], "len")}
    co = chain.step("plane", "p1", given, {k: (v, "len" if k == "D" else "coef") for k, v in zip("ABCD", fitted.coefficients)})
    coeffs = [co[k] for k in "ABCD"]
    for (pid, xyz), p in zip(case.control_points, pts):
        r = planes.signed_distance(coeffs, p)
        chain.step("residual", "p2_residual", {"X": (xyz[0], "in"), "Y": (xyz[1], "in"), "Z": (xyz[2], "in"),
                                               **{k: (co[k], "coef") for k in "ABCD"}},
                   {"residual": (r, "mm")}, id=pid)

    # (2) distance l and λ
    A, B, C, D = coeffs
    lam = 1 / mpmath.sqrt(A * A + B * B + C * C)
    l_value = (A * S[0] + B * S[1] + C * S[2] + D) * lam
    got = chain.step("l", "p2", {**{k: (co[k], "coef") for k in "ABCD"}, "X_S": (S[0], "len"), "Y_S": (S[1], "len"),
                                 "Z_S": (S[2], "len")}, {"lambda": (lam, "coef"), "l": (l_value, "len")})
    l = got["l"]
    if l <= 0:
        raise EOError("camera-on-plane", "the camera centre lies on (or behind) the façade plane")

    # (3) the foot N
    # (3) with the unit normal (A, B, C)·λ: the paper's X_N = X_S − A·l when the plane is normalised (λ = 1)
    N = chain.step("N", "p3", {**{k: (co[k], "coef") for k in "ABC"}, "X_S": (S[0], "len"), "Y_S": (S[1], "len"),
                               "Z_S": (S[2], "len"), "l": (l, "len"), "lambda": (got["lambda"], "coef")},
                   {f"{a}_N": (S[i] - coeffs[i] * lam * l, "len") for i, a in enumerate("XYZ")})
    N = [N["X_N"], N["Y_N"], N["Z_N"]]
    chain.step("check", "p1_check", {**{k: (co[k], "coef") for k in "ABCD"}, "X_N": (N[0], "len"), "Y_N": (N[1], "len"),
                                     "Z_N": (N[2], "len")}, {"check": (planes.plane_value(coeffs, N), "sig")})

    # increments S → N
    inc = chain.step("increments", "p4_increments", {"X_S": (S[0], "len"), "Y_S": (S[1], "len"), "X_N": (N[0], "len"),
                                                     "Y_N": (N[1], "len")},
                     {"dX": (N[0] - S[0], "len"), "dY": (N[1] - S[1], "len")})
    dX, dY = inc["dX"], inc["dY"]
    direction = direction_from_increments(dX, dY)

    # (4) rhumb and quarter, γ_Y
    ratio = abs(dY / dX) if dX != 0 else None
    r = chain.step("rhumb", "p4", {"dX": (dX, "len"), "dY": (dY, "len"),
                                   "ratio": (ratio if ratio is not None else mpmath.mpf(0), "coef")},
                   {"rhumb": (direction.rhumb, "ang")})["rhumb"]
    q = direction.quarter
    chain.note("quarter", q)
    gamma_Y_value = {"I": r, "II": mp.pi - r, "III": mp.pi + r, "IV": 2 * mp.pi - r}[q] if direction.axis is None else direction.direction
    gY = chain.step("gamma_Y", f"p4_quarter_{q}", {"rhumb": (r, "ang"), "dX": (dX, "len"), "dY": (dY, "len")},
                    {"gamma_Y": (normalise(gamma_Y_value), "ang")}, quarter=q)["gamma_Y"]

    # (5) γ_(Y−V)
    raw = gamma - gY
    gYV = chain.step("gamma_YV", "p5", {"gamma": (gamma, "ang"), "gamma_Y": (gY, "ang")},
                     {"gamma_YV": (normalise(raw), "ang")}, wrap="+360°" if raw < 0 else "")["gamma_YV"]
    # (7) ν (needed by (8)); (6) α
    if case.model == "additive":
        da = case.d_alpha.radians()
        alpha = chain.step("alpha", "p6", {"gamma_YV": (gYV, "ang"), "d_alpha": (da, "ang")},
                           {"alpha": (normalise(gYV + da), "ang")})["alpha"]
        nu = chain.step("nu", "p7", {"Mz": (Mz, "ang"), "theta": (theta, "ang")}, {"nu": (Mz - theta, "ang")})["nu"]
        dw = case.d_omega.radians()
        omega = chain.step("omega", "p8", {"nu": (nu, "ang"), "d_omega": (dw, "ang")}, {"omega": (nu - dw, "ang")})["omega"]
        kappa = chain.step("kappa", "t7_kappa", {"d_kappa": (case.d_kappa.radians(), "ang")},
                           {"kappa": (case.d_kappa.radians(), "ang")})["kappa"]
    else:
        nu = chain.step("nu", "p7", {"Mz": (Mz, "ang"), "theta": (theta, "ang")}, {"nu": (Mz - theta, "ang")})["nu"]
        a, w, k = tacheometer.rigid_angles(gamma, nu, gY, case)
        got = chain.step("rigid", "rigid", {"gamma": (gamma, "ang"), "nu": (nu, "ang"), "gamma_Y": (gY, "ang")},
                         {"alpha": (a, "ang"), "omega": (w, "ang"), "kappa": (k, "ang")})
        alpha, omega, kappa = got["alpha"], got["omega"], got["kappa"]
    return {"S": S, "plane": coeffs, "l": l, "N": N, "dX": dX, "dY": dY, "rhumb": r, "quarter": q, "gamma_Y": gY,
            "gamma_YV": gYV, "alpha": alpha, "nu": nu, "omega": omega, "kappa": kappa, "ids": ids, "points": pts}


# --- rendering ----------------------------------------------------------------------------

def format_field(cat: Catalogue, rounding: Rounding, name: str, value, kind: str) -> str:
    if kind == "int":
        return str(int(value))
    if kind == "text":
        return str(value)
    if kind == "in":
        return cat.point(exact_decimal(value if isinstance(value, Fraction) else fraction_of(value)))
    places = rounding.decimals(name, kind)
    if kind == "ang":
        return cat.dms(_deg(value), places)
    if kind == "mm":
        return cat.num(value * 1000, places)
    if kind == "sig":   # a value at the rounding level of the working precision is zero
        return "0" if abs(value) < mpmath.mpf(10) ** (-(mp.dps // 2)) else cat.sig(value, places)
    return cat.num(value, places)


def exact_decimal(q: Fraction, limit: int = 12) -> str:
    """A given value as written: the shortest decimal that is exact (at most ``limit`` places)."""
    for places in range(limit + 1):
        text = fraction_text(q, -places)
        if Fraction(text) == q:
            return text
    return fraction_text(q, -limit)


def _unit(cat: Catalogue, kind: str) -> str:
    return {"len": cat.t("unit.m"), "mm": cat.t("unit.mm")}.get(kind, "")


def render_steps(steps: list[Step], cat: Catalogue, rounding: Rounding, printed: dict | None = None,
                 prefix: str = "") -> list[dict]:
    """Steps as language-resolved records: {key, ref, title, formula, substitution, results, paper}."""
    out = []
    for s in steps:
        f = {n: format_field(cat, rounding, n, v, k) for n, (v, k) in s.fields.items()}
        f.update({n + "_": f"({t})" if t.startswith("-") else t for n, t in list(f.items())})
        f.update({k: (cat.quarter(v) if k == "quarter" else v) for k, v in s.extra.items()})
        base = prefix + s.ref
        results = []
        paper = []
        for n in s.results:
            value, kind = s.fields[n]
            results.append({"name": n, "text": f[n], "unit": _unit(cat, kind),
                            "value": _carried_text(value, kind)})
            if printed and n in printed:
                paper.append(_against_printed(cat, n, value, kind, printed[n]))
        if printed and s.key == "gamma_Y" and "quarter" in printed:
            ok = s.extra.get("quarter") == printed["quarter"]
            paper.append({"name": "quarter", "printed": cat.quarter(printed["quarter"]), "same": ok})
        out.append({"key": s.key, "ref": cat.t(f"{base}.ref"), "title": cat.t(f"{base}.title", **f),
                    "formula": cat.t(f"{base}.formula"), "substitution": cat.t(f"{base}.sub", **f),
                    "results": results, "paper": paper})
    return out


def _carried_text(value, kind: str) -> str:
    if kind == "ang":
        return mpmath.nstr(_deg(value), 25)
    if kind in ("int", "text"):
        return str(value)
    if kind == "in":
        return exact_decimal(value)
    return mpmath.nstr(value, 25)


def _against_printed(cat: Catalogue, name: str, value, kind: str, printed: str) -> dict:
    from .angles import parse_dms
    from .numbers import parse_decimal
    from .paper import _places

    places = _places(printed)
    if kind == "ang":
        same = parse_dms(printed) == parse_dms(cat.dms(_deg(value), places).replace(",", "."))
        shown = cat.dms(parse_dms(printed), places)
    elif kind == "sig":
        shown = cat.sig(parse_decimal(printed), 6)
        same = shown == cat.sig(value, 6)
    else:
        same = parse_decimal(printed) == Fraction(fraction_text(fraction_of(value), -places))
        shown = cat.num(parse_decimal(printed), places)
    return {"name": name, "printed": shown, "same": same}


#: a printed figure the paper computed from another printed figure (paper (6): α = γ_(Y−V) + Δα from Table 7's
#: γ_(Y−V)): where both differ from the chain, the first one's difference is carried (paper.py's replay shows it)
CARRIED = {"alpha": "gamma_YV"}


def steps_text(records: list[dict], cat: Catalogue, heading: str) -> str:
    """Numbered steps: title — source, then the formula and substitution lines, then the paper's figures."""
    lines = [heading, ""]
    differed = set()
    for i, r in enumerate(records, 1):
        lines.append(f"{i}. {r['title']} — {r['ref']}")
        lines += ["   " + line for line in f"{r['formula']}\n{r['substitution']}".split("\n") if line]
        for p in r.get("paper", ()):
            verdict = "paper.same" if p["same"] else "paper.differs"
            if p["name"] == "quarter":       # "III четверть" names itself: not "четверть = III четверть"
                lines.append("   " + cat.t(verdict + "_quarter", printed=p["printed"]))
            else:
                lines.append("   " + cat.t(verdict, name=cat.t("sym." + p["name"]), printed=p["printed"]))
            source = CARRIED.get(p["name"])
            if not p["same"] and source in differed:
                lines.append("   " + cat.t("paper.carries", name=cat.t("sym." + p["name"]), source=cat.t("sym." + source)))
            if not p["same"]:
                differed.add(p["name"])
    text = "\n".join(lines)
    return _MINUS.sub("−", text) if cat.lang == "ru" else text


#: an ASCII hyphen used as the sign of a number (``-5,14452``, ``(-0,002732)``): the Russian text writes
#: the minus sign − there, as its formulas do; hyphens inside names (``r_(S-N)``) are left alone
_MINUS = re.compile(r"(?<![\w.,])-(?=\d)")


def certified_render(build: Callable[[], object], digits: int = 40):
    """Build (and render) at ``digits`` and at twice that; the two must agree (``uncertified``)."""
    with working_precision(digits):
        low = build()
    with working_precision(2 * digits):
        high = build()
    if _shown(low) != _shown(high):
        raise EOError("uncertified", "a displayed figure differs between two working precisions: show fewer places")
    return high


def _shown(obj):
    """The displayed parts of rendered steps (carried values are precision-dependent by design)."""
    if isinstance(obj, dict):
        return {k: _shown(v) for k, v in obj.items() if k != "value"}
    if isinstance(obj, (list, tuple)):
        return [_shown(v) for v in obj]
    return obj


def tacheometer_steps(case: tacheometer.TacheometerCase, lang: str = "en", rounding: Rounding = Rounding()) -> dict:
    """The rendered steps of paper (1)–(8) for a case; image 357's printed figures alongside when it is that case."""
    from . import paper

    cat = Catalogue(lang)
    printed = _printed_357() if case == paper.case_357() else None

    def build():
        chain = Chain(rounding)
        tacheometer_chain(case, chain)
        return render_steps(chain.steps, cat, rounding, printed, prefix="tach.")
    records = certified_render(build)
    return {"lang": lang, "round": rounding.mode, "steps": records,
            "text": steps_text(records, cat, cat.t("tach.heading", round=cat.t(f"round.{rounding.mode}")))}


# --- command-line glue (cli.py adds these options and calls :func:`attach`) ----------------

def add_options(p, figure: bool = True, paper_rounding: bool = True) -> None:
    """``--steps``, ``--lang``, ``--round``/``--places``/``--arc-places`` (and ``--figure``)."""
    p.add_argument("--steps", action="store_true", help="print the solution step by step (equation, substitution, result)")
    p.add_argument("--lang", choices=["ru", "en"], default="en", help="language of --steps (default en)")
    p.add_argument("--round", choices=["paper", "none"] if paper_rounding else ["none"], default=None,
                   help="display rounding of --steps: the paper's printed places (carried as a hand computation) or none")
    p.add_argument("--places", type=int, default=None, help="decimals shown and carried for lengths and coefficients")
    p.add_argument("--arc-places", type=int, default=None, help="decimals of a second of arc shown and carried (default 1)")
    if figure:
        p.add_argument("--figure", type=_figure_path, default=None, help="also draw the geometry into this .svg or .png")


def _figure_path(text: str):
    from pathlib import Path

    path = Path(text)
    if path.suffix.lower() not in (".svg", ".png"):
        raise EOError("usage", f"--figure {text}: the file name must end in .svg or .png")
    return path


def rounding_of(args) -> Rounding:
    if args.places is not None and args.round == "paper":
        raise EOError("usage", "--places and --round paper exclude each other")
    if args.places is not None or args.arc_places is not None:
        return Rounding("places", args.places if args.places is not None else 4,
                        args.arc_places if args.arc_places is not None else 1)
    return Rounding(args.round or "none")


def attach(args, data: dict, text: str, build_steps: Callable[[Rounding], dict]) -> tuple[dict, str]:
    """Add the steps (text and JSON) when ``--steps`` is given; refuse rounding options without it."""
    if not args.steps:
        if args.round is not None or args.places is not None or args.arc_places is not None or (
                args.lang != "en" and getattr(args, "figure", None) is None):
            raise EOError("usage", "--lang, --round, --places and --arc-places shape --steps (--lang also --figure); "
                          "give --steps too")
        return data, text
    result = build_steps(rounding_of(args))
    data = {**data, "steps": result["steps"], "lang": result["lang"], "round": result["round"]}
    return data, result["text"]
