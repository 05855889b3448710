"""The paper's image No. 357: its printed tables, the exact chain, and the replay.

Source: [P], the paper (SOURCES.md): formulas (1)–(8) and Tables 1–7, cited as ``paper (n)``
and ``paper Table n``; the two modes are described in DESIGN.md, "The tacheometer chain and its
two models".

Conventions
-----------
* ``TABLE_*`` (from the leaf module eo_reference.printed, re-exported here) hold the figures
  exactly as the seed prints them (decimal commas, the seed's DMS style), and nothing else;
  they are read through eo_reference.numbers / eo_reference.angles.
* *Exact mode* runs eo_reference.tacheometer on Tables 1 (control points), 3 (offsets),
  5 (calibration) and 6 (readings), with the camera centre derived from the offsets and the
  zenith place Mz = 90° (the paper prints no Mz; ν^357 of Table 7 follows from θ_357 with it).
* *Paper mode* (the replay) recomputes every printed figure the way the paper evidently did:
  each step from the *printed* (rounded) figures of the earlier steps and the paper's own
  formulas, literally (paper (3) with the unnormalised printed A, B, C).  Nothing is tuned
  to hit a number: the only choices are which printed figure feeds which formula, and the
  plane-fit method, which is established by trying every method of eo_reference.plane.
* A printed figure is ``reproduced`` when the replayed value, rounded to the digits the paper
  printed, equals the printed figure exactly; otherwise ``differs``.
"""

from __future__ import annotations

import itertools
from fractions import Fraction
from typing import Any

import mpmath
from mpmath import mp

from . import plane as planes
from . import tacheometer
from ._generated.telescope import camera_offset
from .angles import ExactAngle, angle_value, direction_from_increments, format_dms, normalise, parse_dms
from .numbers import parse_decimal
from .precision import DEFAULT_DIGITS, Certified, certify, decimal_text, fraction_of, fraction_text, to_mpf

# --- the seed's figures, as printed: eo_reference.printed -------------------------------------
from .printed import (  # noqa: E402  (re-exported: paper.TABLE_1 … paper.T7)
    T2, T5, T6, T7, TABLE_1, TABLE_1_S, TABLE_2, TABLE_3, TABLE_4, TABLE_4_CHECK, TABLE_5, TABLE_6, TABLE_7,
    ROUGHNESS_CLAIM, ZENITH_PLACE,
)


def _deg(text: str) -> ExactAngle:
    return ExactAngle(parse_dms(text), "deg")


def case_357() -> tacheometer.TacheometerCase:
    """Image No. 357 as a case: Tables 1, 3, 5, 6 (and Mz = 90°)."""
    return tacheometer.TacheometerCase(
        control_points=[(pid, tuple(parse_decimal(c) for c in xyz)) for pid, xyz in TABLE_1],
        station=(Fraction(0), Fraction(0), Fraction(0)),
        camera_offset=tuple(parse_decimal(c) for c in TABLE_3),
        camera_centre=None,
        horizontal_angle=_deg(T6["gamma"]),
        zenith_distance=_deg(T6["theta"]),
        zenith_place=_deg(ZENITH_PLACE),
        d_alpha=_deg(T5["d_alpha"]),
        d_omega=_deg(T5["d_omega"]),
        d_kappa=_deg(T5["d_kappa"]),
    )


def case_357_json() -> dict:
    """The same case in the case-file format of DESIGN.md (what `solve tacheometer` reads)."""
    dot = lambda t: t.replace(",", ".")  # noqa: E731
    return {
        "kind": "tacheometer",
        "control_points": [{"id": pid, "xyz": [dot(c) for c in xyz]} for pid, xyz in TABLE_1],
        "station": ["0", "0", "0"],
        "camera_offset": [dot(c) for c in TABLE_3],
        "camera_centre": None,
        "horizontal_angle": T6["gamma"], "zenith_distance": T6["theta"], "zenith_place": ZENITH_PLACE,
        "calibration": {k: v for k, v in TABLE_5},
        "model": "additive",
    }


def _v(text: str) -> mpmath.mpf:
    return to_mpf(parse_decimal(text))


def _r(text: str) -> mpmath.mpf:
    return _deg(text).radians()


def _offset_hypotheses() -> list[tuple[str, Any]]:
    """Every frame Table 3 could be given in: 48 signed assignments × 3 ways of turning."""
    names = ("ΔX", "ΔY", "ΔZ")
    out = []
    for perm in itertools.permutations(range(3)):
        for signs in itertools.product((1, -1), repeat=3):
            label = ", ".join(f"{'+' if s > 0 else '−'}{names[p]}" for p, s in zip(perm, signs))
            out.append((label, perm, signs))
    return out


def _replay() -> dict:
    """Paper mode, at the working precision: mpf leaves (certify it)."""
    pts = [[_v(c) for c in xyz] for _, xyz in TABLE_1]
    ids = [pid for pid, _ in TABLE_1]
    gamma, theta = _r(T6["gamma"]), _r(T6["theta"])
    nu = _r(ZENITH_PLACE) - theta                                              # paper (7)
    S7 = [_v(T7[k]) for k in ("X_S", "Y_S", "Z_S")]
    coeffs = [_v(T2[k]) for k in "ABCD"]

    # Table 2: which least-squares method gives the printed coefficients.
    fits = {}
    for method in planes.METHODS:
        p = planes.fit_plane(pts, method, towards=S7)
        fits[method] = dict(zip("ABCD", p.coefficients))

    # Camera centre: Table 3 offsets under every frame hypothesis, rounded as printed.
    offset = [_v(c) for c in TABLE_3]
    frames = []
    for label, perm, signs in _offset_hypotheses():
        o = [signs[i] * offset[perm[i]] for i in range(3)]  # components along (up, axis, sight)
        for turning, value in (("telescope (γ, ν)", camera_offset(gamma, nu, *o)),
                               ("horizontal circle (γ) only", camera_offset(gamma, 0, *o)),
                               ("not turned", [o[2], o[1], o[0]])):
            match = all(decimal_text(value[i], -6) == decimal_text(S7[i], -6) for i in range(3))
            if match:
                frames.append(f"({label}) along (up, trunnion axis, sight), turned with the {turning}")
    S_derived = camera_offset(gamma, nu, *offset)

    # Table 4 and its check, from the printed plane and the printed S.
    l = planes.signed_distance(coeffs, S7)                                      # paper (2)
    N = planes.foot_paper(coeffs, S7)                                           # paper (3)
    N_from_T1_S = planes.foot_paper(coeffs, [_v(c) for c in TABLE_1_S])
    N4 = [_v(c) for c in TABLE_4]
    check = planes.plane_value(coeffs, N4)                                      # paper (1)

    # Table 7 from the printed figures of Tables 4 and 7.
    dX, dY = N4[0] - S7[0], N4[1] - S7[1]
    direction = direction_from_increments(_v(T7["dX"]), _v(T7["dY"]))          # paper (4)
    rhumb_printed = _r(T7["rhumb"])
    gamma_Y = {"III": mp.pi + rhumb_printed}[direction.quarter]                 # quarter rule
    gamma_YV = normalise(gamma - _r(T7["gamma_Y"]))                            # paper (5)
    alpha = normalise(_r(T7["gamma_YV"]) + _r(T5["d_alpha"]))                  # paper (6)
    alpha_from_replayed = normalise(gamma_YV + _r(T5["d_alpha"]))
    omega = _r(T7["nu"]) - _r(T5["d_omega"])                                   # paper (8)
    res = planes.residuals(coeffs, pts)
    return {
        "fits": fits,
        "frames": frames,
        "S_derived": dict(zip("XYZ", S_derived)),
        "S_T1_nadir": dict(zip("XYZ", N_from_T1_S)),
        "check": check,
        "alpha_from_replayed_gamma_YV": angle_value(alpha_from_replayed),
        "norm2": coeffs[0] ** 2 + coeffs[1] ** 2 + coeffs[2] ** 2,
        "rms_residual": mpmath.sqrt(mpmath.fsum(r * r for r in res) / len(res)),
        "chain": tacheometer.chain_result(
            coeffs, "printed (paper Table 2)", dict(zip(ids, res)), S7, N, l, (dX, dY), direction, gamma_Y,
            {"gamma_YV": gamma_YV, "alpha": alpha, "nu": nu, "omega": omega, "kappa": _r(T5["d_kappa"])}),
    }


def _exact() -> dict:
    result = tacheometer.solve(case_357())
    N = [result["nadir"][k] for k in "XYZ"]
    coeffs = [result["plane"][k] for k in "ABCD"]
    result_extra = {"nadir_on_plane": planes.plane_value(coeffs, N)}
    p = result["plane"]
    result_extra["rms_residual"] = mpmath.sqrt(mpmath.fsum(r * r for r in p["residuals"].values()) / len(p["residuals"]))
    return {"chain": result, **result_extra}


def _rigid() -> dict:
    import dataclasses

    return tacheometer.solve(dataclasses.replace(case_357(), model="rigid"))


def compute(digits: int = DEFAULT_DIGITS) -> dict:
    """Exact chain, rigid-model chain and replay, certified: {exact, rigid, replay, printed}."""
    exact = certify(_exact, digits)
    replay = certify(_replay, digits)
    rigid = certify(_rigid, digits)
    return {"exact": exact, "rigid": rigid, "replay": replay, "printed": figures(exact, replay)}


# --- printed figures against replay and exact ----------------------------------------------

def _places(text: str) -> int:
    """Decimals printed (of the number, or of the seconds of a DMS figure)."""
    t = text.replace('"', "").replace(",", ".")
    t = t.split("e")[0]
    tail = t.split("'")[-1]
    return len(tail.split(".")[1]) if "." in tail else 0


def _len_text(c: Certified, places: int) -> str:
    return decimal_text(c.value, -places)


def _ang_text(a: dict, places: int) -> str:
    return format_dms(a["deg"].value, places, normalise=True)


def _show(text: str) -> str:
    """A printed DMS figure in the ASCII style, with the digits the paper printed."""
    return format_dms(parse_dms(text), _places(text))


def _same_length(printed: str, replayed: str) -> bool:
    return parse_decimal(printed) == parse_decimal(replayed)


def _same_angle(printed: str, replayed: str) -> bool:
    return parse_dms(printed) == parse_dms(replayed)


def _seconds(a: Certified) -> Fraction:
    return fraction_of(a.value) * 3600


def figures(exact: dict, replay: dict) -> list[dict]:
    """Every printed figure: {ref, quantity, printed, replayed, exact, verdict, explanation}."""
    ex, rp = exact["chain"], replay["chain"]
    rows: list[dict] = []

    def add(ref, quantity, printed, replayed, exact_text, same, explanation):
        rows.append({
            "ref": ref, "quantity": quantity, "printed": printed, "replayed": replayed, "exact": exact_text,
            "verdict": "reproduced" if same else "differs", "explanation": explanation,
        })

    # Table 2 and the plane-fit method.
    matching = [m for m, f in replay["fits"].items()
                if all(_same_length(T2[k], _len_text(f[k], _places(T2[k]))) for k in "ABCD")]
    others = ", ".join(
        f"{m} gives A = {_len_text(replay['fits'][m]['A'], 7)}" for m in planes.ALTERNATIVE_METHODS if m not in matching)
    for k in "ABCD":
        pl = _places(T2[k])
        rep = _len_text(replay["fits"]["orthogonal"][k], pl)
        add(f"paper Table 2 {k}", f"plane coefficient {k}", T2[k].replace(",", "."), rep, _len_text(ex["plane"][k], pl + 6),
            _same_length(T2[k], rep),
            f"orthogonal (total) least squares of Table 1's five points, rounded to the printed digits; "
            f"methods reproducing all of Table 2: {', '.join(matching) or 'none'}; {others}")
    # The roughness claim.
    worst_id = max(rp["plane"]["residuals"], key=lambda i: abs(rp["plane"]["residuals"][i].value))
    over = [i for i, r in rp["plane"]["residuals"].items() if abs(fraction_of(r.value)) > parse_decimal(ROUGHNESS_CLAIM)]
    mx = _len_text(rp["plane"]["max_abs_residual"], 5)
    add("paper text after Table 2", "largest discrepancy of a control point from the plane (m)",
        "≤ 0.005", mx, _len_text(ex["plane"]["max_abs_residual"], 8),
        fraction_of(rp["plane"]["max_abs_residual"].value) <= parse_decimal(ROUGHNESS_CLAIM),
        f"the signed distances (the paper's eq. (2)) of Table 1's points from the printed plane: point {worst_id} lies "
        f"{_len_text(rp['plane']['residuals'][worst_id], 5)} m off, {len(over)} of {len(TABLE_1)} points exceed 5 mm "
        f"({', '.join(over)}); even the root mean square of the {len(TABLE_1)} distances (divided by {len(TABLE_1)}, "
        f"not by the redundancy) is {_len_text(replay['rms_residual'], 5)} m: the claim does not hold")
    # Table 1's S and Table 7's S from Table 3.
    frames = replay["frames"]
    for row, texts, pl in (("Table 1 S", TABLE_1_S, 4), ("Table 7", tuple(T7[k] for k in ("X_S", "Y_S", "Z_S")), 6)):
        for axis, printed in zip("XYZ", texts):
            rep = _len_text(replay["S_derived"][axis], pl)
            add(f"paper {row} {axis}_S", f"camera centre {axis}_S (m)", printed.replace(",", "."), rep,
                _len_text(ex["camera_centre"][axis], pl + 6), _same_length(printed, rep),
                "station + Table 3's offsets turned with the telescope at Table 6's readings; of 144 frame "
                f"hypotheses the one(s) reproducing Table 7: {'; '.join(frames) or 'none'}")
    # Table 4 and its check.
    for axis, printed in zip("XYZ", TABLE_4):
        rep = _len_text(rp["nadir"][axis], 5)
        alt = _len_text(replay["S_T1_nadir"][axis], 5)
        add(f"paper Table 4 {axis}_N", f"nadir projection {axis}_N (m)", printed.replace(",", "."), rep,
            _len_text(ex["nadir"][axis], 11), _same_length(printed, rep),
            f"(2) and (3) with the printed Table 2 and Table 7's six-decimal S (Table 1's four-decimal S would give {alt})")
    check_rep = replay["check"]
    check_text = mpmath.nstr(check_rep.value, 6, min_fixed=1, max_fixed=0)
    add("paper text after Table 4", "Table 4 substituted into (1)", "3.02254e-7", check_text,
        f"0 (|·| < 1e{exact['nadir_on_plane'].place})", _same_length(TABLE_4_CHECK, decimal_text(check_rep.value, -12)),
        "A·X_N + B·Y_N + C·Z_N + D with the printed Table 2 and Table 4, unnormalised: it measures only the "
        "rounding of N to 1e-5 m; the exact foot lies on the exact plane to the working precision")
    # Table 7 increments, direction, angles.
    for key, axis in (("dY", "dY"), ("dX", "dX")):
        pl = _places(T7[key])
        rep = _len_text(rp["increments"][axis], pl)
        add(f"paper Table 7 Δ{axis[1]}^(S−N)", f"increment {axis} S → N (m)", T7[key].replace(",", "."), rep,
            _len_text(ex["increments"][axis], pl + 6), _same_length(T7[key], rep), "printed Table 4 minus Table 7's printed S")
    exact_rhumb_s = _seconds(ex["rhumb"]["deg"])
    replay_rhumb_s = _seconds(rp["rhumb"]["deg"])
    add("paper Table 7 r_(S−N)", "rhumb of S → N (quarter)", f"{T7['rhumb']} ({T7['quarter']})",
        f"{_ang_text(rp['rhumb'], 3)} ({rp['quarter']})", f"{_ang_text(ex['rhumb'], 6)} ({ex['quarter']})",
        _same_angle(T7["rhumb"], _ang_text(rp["rhumb"], 3)) and rp["quarter"] == T7["quarter"],
        f"(4) from the printed increments; the exact rhumb differs by "
        f"{seconds_text(replay_rhumb_s - exact_rhumb_s)}\" because Table 4 rounds N to 1e-5 m "
        "(1e-5 m across 5 m of ΔX moves the rhumb by about 0.4\")")
    add("paper Table 7 γ_Y", "direction angle of the Y axis", T7["gamma_Y"], _ang_text(rp["gamma_Y"], 3),
        _ang_text(ex["gamma_Y"], 6), _same_angle(T7["gamma_Y"], _ang_text(rp["gamma_Y"], 3)),
        "180° + the printed rhumb (III quarter)")
    rep_yv = _ang_text(rp["gamma_YV"], 3)
    slip = parse_dms(T7["gamma_YV"]) * 3600 - _seconds(rp["gamma_YV"]["deg"])
    add("paper Table 7 γ_(Y−V)", "horizontal angle from Y to the line of sight", _show(T7["gamma_YV"]),
        rep_yv, _ang_text(ex["gamma_YV"], 6), _same_angle(T7["gamma_YV"], rep_yv),
        f"(5) γ_357 − γ_Y from the printed figures; the printed value is {seconds_text(slip)}\" larger, far beyond the "
        "±0.0005\" rounding of the printed γ_Y: an arithmetic slip in the paper")
    rep_a = _ang_text(rp["alpha"], 2)
    add("paper Table 7 α", "direction angle of the optical axis", _show(T7["alpha"]),
        rep_a, _ang_text(ex["alpha"], 6), _same_angle(_show(T7["alpha"]), rep_a),
        f"(6) printed γ_(Y−V) + Δα; the slip is carried: from the replayed γ_(Y−V) it would be "
        f"{_ang_text(replay['alpha_from_replayed_gamma_YV'], 2)}, the exact chain gives {_ang_text(ex['alpha'], 2)}")
    rep_nu = _ang_text(rp["nu"], 1)
    add("paper Table 7 ν", "vertical angle of the line of sight", _show(T7["nu"]), rep_nu,
        _ang_text(ex["nu"], 6), _same_angle(_show(T7["nu"]), rep_nu),
        "(7) Mz − θ_357 with Mz = 90° (the paper prints no Mz; 90° is the value ν + θ of the printed figures)")
    rep_o = _ang_text(rp["omega"], 1)
    add("paper Table 7 ω", "tilt of the optical axis", _show(T7["omega"]), rep_o,
        _ang_text(ex["omega"], 6), _same_angle(_show(T7["omega"]), rep_o), "(8) printed ν − Δω")
    rep_k = _ang_text(rp["kappa"], 1)
    add("paper Table 7 κ", "roll of the image", _show(T7["kappa"]), rep_k, _ang_text(ex["kappa"], 6),
        _same_angle(_show(T7["kappa"]), rep_k), "κ = Δκ of Table 5")
    return rows


def seconds_text(seconds: Fraction) -> str:
    """Seconds of arc to three decimals, exact rounding, signed."""
    return fraction_text(seconds, -3)
