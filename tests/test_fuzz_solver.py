"""Fuzz of the resection *solvers* (issue 9): valid geometry, hostile everything else.

The mutation fuzz (tests/test_fuzz_inputs.py) has most inputs refused before any solver runs.
Here every input is a well-formed case whose true pose is known: Hypothesis draws a pose, a camera
(f from 10^-6 to 10^6, a field of view from telephoto to ultra-wide, an offset principal point), a
configuration of control points in front of it (a cloud, a tilted plane, a near line, points on the
danger cylinder through the centre), a scale and an offset of the object (up to the stated limits),
weights (uniform at 10^±300, one point at 10^±12 of the rest, random) and a start (none, the truth,
near it, 10^6 away, on a control point, turned by 180°, mirrored through the points, behind them).
The control points are built in the camera frame and carried into the object by the drawn pose,
their image coordinates projected there by the pinhole model written out below — not by the
reference's collinearity code — and written to 15 significant digits (a measurement's rounding) or
to 40 (exact to the working precision), so the least-squares optimum is the drawn pose to about
10^-15 (or 10^-40) times the configuration's conditioning, whatever the weights and the start.

A run must end in one of:

* exit 0 with the drawn pose (centre within 10^-9 of the scene's size, rotation matrix entries
  within 10^-9, f, x0, y0 too when solved for); or, for a configuration drawn near-degenerate,
  exit 0 with an ``ill-conditioned`` warning and a pose that fits the data (σ0 at most 10^-12 of
  the image extent) — a warned answer;
* exit 2 with ``uncertified`` (the two precisions agree on too few digits — of a residual of exact
  data, say — and the message says to raise ``--digits``: honest, counted);
* exit 2 with ``out-of-range`` when the drawn case breaks a stated limit (docs/limits.md, checked
  here from the thresholds' definitions), or with ``degenerate-geometry`` / ``not-converged`` for a
  configuration drawn near-degenerate (near a line, on or near the danger cylinder, a telephoto
  view, interior orientation from a plane).

Anything else — ``internal``, an unknown code, a hang past 60 s, a refusal of a well-posed case, a
pose other than the drawn one without a warning (a *silent acceptance*) — fails the run.  Each
input's trip through the solver is counted (``reached solver``: Gauss–Newton iterated at least
once; ``reached separate``: the equal-angle iteration ran).

CI tier: a few inputs per method (about a second each); slow tier (``-m slow``): SOLVER_N per
method (default 10,000; ``EO_FUZZ_SOLVER_N`` overrides), figures into docs/fuzz-results.json.
Every defect's message carries the case JSON, and ``EO_FUZZ_DEFECTS=path.jsonl`` appends every defect
there (one JSON object a line: entry, info, case, argv, exit, stdout, stderr, message) — a defect can
always be replayed, also one of a run that was not derandomized.
"""

from __future__ import annotations

import collections
import json
import os
import time
from fractions import Fraction

import mpmath
import pytest
from hypothesis import HealthCheck, Phase, assume, given, settings
from hypothesis import strategies as st

from eo_reference import resection, rotation
from eo_reference.precision import to_mpf

from . import fuzz_inputs as fz

SOLVER_N = int(os.environ.get("EO_FUZZ_SOLVER_N", "10000"))
CI_N = 3
METHODS = {"resect (solver)": [], "resect --method separate (solver)": ["--method", "separate"]}
TOL = Fraction(1, 10**9)          # the drawn pose, relative to the scene (centre) or absolute (matrix entries)
FIT = Fraction(1, 10**12)         # a warned answer must fit the data: σ0 at most this of the image extent
DIGITS = 60                       # the truth and the data are computed at this precision, written to 40 digits
_SETTINGS = dict(deadline=None, database=None, suppress_health_check=list(HealthCheck), phases=(Phase.explicit, Phase.generate))

STATS: dict[str, collections.Counter] = collections.defaultdict(collections.Counter)


def _dec(x, digits: int = 40) -> str:
    """``digits`` significant digits as plain decimal text."""
    with mpmath.workdps(DIGITS):
        x = to_mpf(x) if isinstance(x, Fraction) else mpmath.mpf(x)
        return mpmath.nstr(x, digits, min_fixed=-mpmath.inf, max_fixed=mpmath.inf) if x else "0"


def _q(text: str) -> Fraction:
    return Fraction(text)


def _general_position(image, r) -> bool:
    """No two image points closer than 10⁻³ of the field, and a triangle of them with an area of at least
    10⁻⁴ of the field's square: a cloud or a plane drawn otherwise (Hypothesis' simplest draw puts every
    point on the axis) does not determine the pose, and its refusal would not be a false one."""
    n = len(image)
    close = min(mpmath.hypot(image[i][0] - image[j][0], image[i][1] - image[j][1]) for i in range(n) for j in range(i))
    area = max(abs((image[j][0] - image[i][0]) * (image[k][1] - image[i][1])
                   - (image[k][0] - image[i][0]) * (image[j][1] - image[i][1])) / 2
               for i in range(n) for j in range(i) for k in range(j))
    return close >= r / 1000 and area >= r * r / 10**4


def _num(draw, lo: int, hi: int, den: int = 1000) -> Fraction:
    return Fraction(draw(st.integers(lo * den, hi * den)), den)


@st.composite
def solver_case(draw, method: str):
    """(case dict, truth, hard, info): a valid resection case whose least-squares pose is ``truth``."""
    conv_name = draw(st.sampled_from(["lecture-first-system", "wolf-opk", "photo-theodolite"]))
    conv = rotation.convention(conv_name)
    cam = conv["camera"]
    kind = draw(st.sampled_from(["cloud"] * 4 + ["plane"] * 3 + ["near-line", "cylinder"]))
    hard = kind in ("near-line", "cylinder")
    n = draw(st.sampled_from([4, 4, 5, 5, 6])) if kind != "cylinder" else draw(st.sampled_from([4, 5]))
    ratio = draw(st.sampled_from([Fraction(1, 1000), Fraction(1, 20), Fraction(3, 10), Fraction(7, 10), Fraction(3, 2),
                                  Fraction(10)]))
    hard |= ratio in (Fraction(1, 1000), Fraction(10))
    interior = method == "gauss-newton" and n >= 5 and draw(st.integers(0, 7)) == 0
    hard |= interior and kind != "cloud"
    with mpmath.workdps(DIGITS):
        m = to_mpf
        r = m(ratio)
        pts = []          # camera frame: (lateral A, lateral B, forward distance d > 0), d about 1
        if kind == "cloud":
            relief = m(draw(st.sampled_from([Fraction(1, 20), Fraction(3, 10), Fraction(6, 10)])))
            for _ in range(n):
                d = 1 + relief * m(_num(draw, -1, 1))
                pts.append((r * d * m(_num(draw, -1, 1)), r * d * m(_num(draw, -1, 1)), d))
        elif kind == "plane":     # d = 1 + ta·A + tb·B, |ta·A| and |tb·B| at most 0.4
            ta, tb = (m(_num(draw, -2, 2, 10)) / 5 / r for _ in range(2))
            for _ in range(n):
                A, B = r * m(_num(draw, -1, 1)), r * m(_num(draw, -1, 1))
                pts.append((A, B, 1 + ta * A + tb * B))
        elif kind == "near-line":
            eps = m(draw(st.sampled_from([Fraction(1, 100), Fraction(1, 10**5), Fraction(1, 10**9)])))
            for _ in range(n):
                t = m(_num(draw, -1, 1))
                pts.append((r * t + eps * r * m(_num(draw, -1, 1)), r * t / 2 + eps * r * m(_num(draw, -1, 1)),
                            1 + t / 4 + eps * m(_num(draw, -1, 1))))
        else:   # the danger cylinder: a circle in the (A, d) plane at height B = h, the centre on its cylinder ± eps
            eps = m(draw(st.sampled_from([Fraction(0), Fraction(1, 10**9), Fraction(1, 10**4), Fraction(1, 100)])))
            rho, h = mpmath.mpf(1) / 2, r * m(_num(draw, -1, 1)) / 2
            for k in range(n):
                theta = mpmath.radians(10 + mpmath.mpf(160) * k / (n - 1) + m(_num(draw, -3, 3)))
                pts.append((rho * mpmath.cos(theta), h, rho * (1 + eps) + rho * mpmath.sin(theta)))
        if kind in ("cloud", "plane"):      # well-posed by construction: the images in general position
            assume(_general_position([(A / d, B / d) for A, B, d in pts], r))
        scale = Fraction(10) ** draw(st.sampled_from([-6, -3, 0, 0, 0, 2, 3, 6, 9]))
        offset = Fraction(10) ** draw(st.sampled_from([0, 0, 3, 6, 9, 12])) * scale
        S = [offset * _num(draw, -1, 1) + scale * _num(draw, -5, 5) for _ in range(3)]
        angles = [_num(draw, -180, 180, 10), _num(draw, -85, 85, 10), _num(draw, -180, 180, 10)]
        published = rotation.matrix_from_angles(conv_name, [mpmath.radians(m(a)) for a in angles])
        R = [[published[j][i] for j in range(3)] for i in range(3)] if conv["transpose"] else published   # object ← camera
        f = Fraction(draw(st.sampled_from([15324, 3500, 100])), 100) * Fraction(10) ** draw(st.sampled_from([-6, -3, 0, 0, 3, 6]))
        x0, y0 = (f * ratio * draw(st.sampled_from([Fraction(0), Fraction(0), Fraction(1, 100), Fraction(-3, 100)]))
                  for _ in range(2))
        # image coordinates to 15 digits (a measurement's rounding: residuals, σ0 and standard deviations then
        # have digits to certify) or to 40 (data exact to the working precision: those are rounding noise)
        image_digits = draw(st.sampled_from([15, 15, 15, 40]))
        points = []
        for k, (A, B, d) in enumerate(pts):
            c = [mpmath.mpf(0)] * 3
            c[cam["xi"]], c[cam["eta"]], c[cam["depth"]] = A, B, cam["depth_sign"] * d
            P = [m(S[i]) + m(scale) * mpmath.fsum(R[i][j] * c[j] for j in range(3)) for i in range(3)]
            x, y = m(x0) + m(f) * A / d, m(y0) + m(f) * B / d          # the pinhole: image ray ∝ (x − x0, y − y0, ±f)
            points.append({"id": f"p{k}", "image": [_dec(x, image_digits), _dec(y, image_digits)], "object": [_dec(v) for v in P]})
        weights = draw(st.sampled_from(["none", "none", "uniform", "one", "random"]))
        if weights == "uniform":
            w = draw(st.sampled_from(["1e-300", "1e-12", "1e12", "1e300"]))
            for p in points:
                p["weight"] = w
        elif weights == "one":
            points[draw(st.integers(0, n - 1))]["weight"] = draw(st.sampled_from(["1e12", "1e-12", "1e6"]))
        elif weights == "random":
            for p in points:
                p["weight"] = _dec(_num(draw, 1, 100) / 10)
        case = {"kind": "resection", "convention": conv_name,
                "camera": {"f": _dec(f), "x0": _dec(x0), "y0": _dec(y0)}, "points": points}
        if interior:
            case["unknowns"] = "exterior+interior"
        start = draw(st.sampled_from(["none", "none", "truth", "near", "far", "on-point", "turned", "mirrored", "zero",
                                      "behind"]))
        centroid = [sum(_q(p["object"][i]) for p in points) / n for i in range(3)]
        size = max(mpmath.sqrt(m(sum((_q(p["object"][i]) - S[i]) ** 2 for i in range(3)))) for p in points)
        pos, ang = list(S), list(angles)
        if start == "near":
            pos = [v + Fraction(mpmath.nstr(size, 20)) * _num(draw, -1, 1) / 10 for v in S]
            ang = [a + _num(draw, -5, 5) for a in angles]
        elif start == "far":
            pos = [v + Fraction(mpmath.nstr(size, 20)) * 10**6 * _num(draw, -1, 1) for v in S]
        elif start == "on-point":
            pos = [_q(v) for v in points[draw(st.integers(0, n - 1))]["object"]]
        elif start == "turned":
            ang[draw(st.integers(0, 2))] += 180
        elif start == "mirrored":
            pos = [2 * c - v for c, v in zip(centroid, S)]
        elif start == "zero":
            ang = [0, 0, 0]
        elif start == "behind":
            pos = [2 * c - v for c, v in zip(centroid, S)]
            ang = [a + 180 for a in angles]
        if start != "none":
            case["initial"] = {"position": [_dec(v) for v in pos], "angles": [_dec(a) for a in ang]}
        truth = {"S": [Fraction(v) for v in S], "R": [[Fraction(mpmath.nstr(v, 50)) for v in row] for row in published],
                 "interior": (f, x0, y0), "size": Fraction(mpmath.nstr(size, 20)),
                 "extent": max(max(abs(_q(p["image"][0]) - x0), abs(_q(p["image"][1]) - y0)) for p in points)}
    info = dict(kind=kind, start=start, weights=weights, ratio=str(ratio), interior=interior, image_digits=image_digits)
    return case, truth, hard, info


def breaks_a_limit(case: dict) -> bool:
    """Whether the case breaks a stated limit (docs/limits.md), from the thresholds' definitions."""
    f, x0, y0 = (Fraction(case["camera"][k]) for k in ("f", "x0", "y0"))
    pts = case["points"]
    extent = max(max(abs(Fraction(p["image"][0]) - x0), abs(Fraction(p["image"][1]) - y0)) for p in pts)
    w = [Fraction(p.get("weight", "1")) for p in pts]
    obj = [[Fraction(v) for v in p["object"]] for p in pts]
    big = max(abs(v) for P in obj for v in P)
    c = [sum(P[i] for P in obj) / len(obj) for i in range(3)]
    spread2 = max(sum((P[i] - c[i]) ** 2 for i in range(3)) for P in obj)
    return (extent > resection.FOCAL_RATIO * f or extent * resection.PARALLEL_RATIO < f
            or max(w) > resection.WEIGHT_RATIO * min(w) or big > resection.OBJECT_MAX
            or spread2 < resection.OBJECT_SPREAD_MIN ** 2 or big ** 2 > resection.OBJECT_OFFSET_RATIO ** 2 * spread2)


def is_drawn_pose(out: dict, truth: dict, tol: Fraction = TOL) -> bool:
    S = [Fraction(out["position"][k]) for k in "XYZ"]
    R = [[Fraction(v) for v in row] for row in out["rotation_matrix"]]
    ok = (max(abs(a - b) for a, b in zip(S, truth["S"])) <= tol * truth["size"]
          and max(abs(R[i][j] - truth["R"][i][j]) for i in range(3) for j in range(3)) <= tol)
    if "interior" in out:
        f = truth["interior"][0]
        ok &= all(abs(Fraction(out["interior"][k]) - v) <= tol * f for k, v in zip(("f", "x0", "y0"), truth["interior"]))
    return ok


class _Counting:
    """Counts calls of resection.gauss_newton and resection.separate during one run."""

    def __init__(self):
        self.calls = collections.Counter()

    def __enter__(self):
        self.saved = resection.gauss_newton, resection.separate

        def gn(*a, **k):
            self.calls["gauss-newton"] += 1
            return self.saved[0](*a, **k)

        def sep(*a, **k):
            self.calls["separate"] += 1
            return self.saved[1](*a, **k)

        resection.gauss_newton, resection.separate = gn, sep
        return self

    def __exit__(self, *exc):
        resection.gauss_newton, resection.separate = self.saved


def check(entry: str, drawn, folder) -> None:
    """Judge one run; every defect's message carries the case JSON, and with ``EO_FUZZ_DEFECTS=path.jsonl``
    every defect is appended there as one JSON object (entry, info, case, argv, exit, stdout, stderr, message)."""
    case, _, _, info = drawn
    try:
        _check(entry, drawn, folder)
    except fz.Defect as exc:
        message = str(exc)
        record = {"entry": entry, "info": info, "case": case, "argv": None, "exit": None, "stdout": None,
                  "stderr": None, **exc.details, "message": message}
        if os.environ.get("EO_FUZZ_DEFECTS"):
            with open(os.environ["EO_FUZZ_DEFECTS"], "a", encoding="utf-8") as log:
                log.write(json.dumps(record, ensure_ascii=False) + "\n")
        case_text = json.dumps(case)
        if case_text[:3000] in message:
            raise
        raise fz.Defect(f"{message}\n{case_text}", **exc.details) from None


def _check(entry: str, drawn, folder) -> None:
    case, truth, hard, info = drawn
    path = folder / "case.json"
    path.write_text(json.dumps(case), encoding="utf-8")
    argv = ["resect", *METHODS[entry], "--input", str(path), "--json", "--digits", fz.DIGITS]
    s = STATS[entry]
    with _Counting() as counted:
        outcome, code, stdout = fz.run_full(argv, folder)
    s["inputs"] += 1
    s[outcome] += 1
    if os.environ.get("EO_FUZZ_PROGRESS") and s["inputs"] % 50 == 0:      # a long run's progress, to a file
        with open(os.environ["EO_FUZZ_PROGRESS"], "a", encoding="utf-8") as log:
            log.write(json.dumps({"entry": entry, "at": time.strftime("%H:%M:%S"), **s}) + "\n")
    s["hard"] += hard
    s["reached solver"] += counted.calls["gauss-newton"] > 0
    s["reached separate"] += counted.calls["separate"] > 0
    if outcome == "refusal":
        s[f"code:{code}"] += 1
        if code == "out-of-range" and breaks_a_limit(case):
            return
        if hard and code in ("degenerate-geometry", "not-converged", "out-of-range"):
            return
        if code == "uncertified":     # too few digits agree between the two precisions: honest, says "raise --digits"
            s["uncertified: " + json.loads(stdout)["error"]["message"].split(":")[0].split(".")[0]] += 1
            return
        if code == "not-converged" and "raise --digits" in json.loads(stdout)["error"]["message"]:
            # the normal matrix singular at the working precision though the design has full rank: honest only
            # if twice the digits solve it, to the drawn pose
            more = [*argv[:-1], str(2 * int(fz.DIGITS))]
            again, _, stdout2 = fz.run_full(more, folder)
            if again == "success" and is_drawn_pose(json.loads(stdout2), truth):
                s["not-converged: solved at twice the digits"] += 1
                return
        s["false refusal"] += 1
        raise fz.Defect(f"a well-posed case refused ({code}): {info}\n{json.dumps(case)[:3000]}")
    out = json.loads(stdout)
    if is_drawn_pose(out, truth):
        s["drawn pose"] += 1
        s["start replaced"] += any(w["code"] == "start-replaced" for w in out["warnings"])
        return
    warned = any(w["code"] == "ill-conditioned" for w in out["warnings"])
    if hard and warned and out.get("sigma0") is not None and Fraction(out["sigma0"]) <= FIT * truth["extent"]:
        s["warned exact fit"] += 1
        return
    if hard and warned and is_drawn_pose(out, truth, 100 * Fraction(out["condition_number"]) / 10 ** info["image_digits"]):
        s["warned, within the conditioning"] += 1      # the data's rounding times the condition number
        return
    s["silent acceptance"] += 1
    raise fz.Defect(f"exit 0 with a pose that is not the drawn one: {info}\nposition {out['position']}, "
                    f"warnings {out['warnings']}\n{json.dumps(case)[:3000]}")


def _tier(entry: str, examples: int, folder, derandomize: bool, defects: list | None = None) -> None:
    """``defects``: a list to collect the defects in (the run goes on) instead of failing at the first."""
    method = "separate" if "separate" in entry else "gauss-newton"

    @settings(max_examples=examples, derandomize=derandomize, **_SETTINGS)
    @given(solver_case(method))
    def inner(drawn):
        try:
            check(entry, drawn, folder)
        except fz.Defect as exc:
            if defects is None:
                raise
            text = str(exc)
            STATS[entry]["internal"] += text.startswith("exit 3")
            STATS[entry]["hang"] += text.startswith("hang")
            defects.append(text[:8000])

    inner()


@pytest.mark.parametrize("entry", METHODS)
def test_fuzz_solver_ci(entry, tmp_path):
    _tier(entry, CI_N, tmp_path, derandomize=True)
    assert STATS[entry]["reached solver"] >= 1


@pytest.mark.slow
@pytest.mark.parametrize("entry", METHODS)
def test_fuzz_solver_slow(entry, tmp_path):
    STATS.pop(entry, None)
    start = time.monotonic()
    defects: list[str] = []
    _tier(entry, SOLVER_N, tmp_path, derandomize=False, defects=defects)
    got = dict(STATS[entry])
    for key in ("internal", "hang", "silent acceptance", "false refusal"):
        got.setdefault(key, 0)
    got["defects"] = len(defects)
    got["seconds"] = round(time.monotonic() - start)
    fz.merge_figures("fuzz-results.json", entry, got)
    assert not defects, "\n\n".join(defects[:5])
    assert got["inputs"] >= SOLVER_N


@pytest.mark.parametrize("method,shift,scale", [("gauss-newton", 10**12, 1), ("separate", 10**12, 1),
                                                ("gauss-newton", 5 * 10**8, Fraction(1, 10**6))])
def test_a_distant_origin_is_not_coincidence(tmp_path, method, shift, scale):
    """Found by this fuzz: object coordinates far from the origin against their spread (offset ratio 10^9 and
    5·10^14, inside the stated 10^15) were refused as "the control points coincide" — by the coincidence test at
    the working precision (a relative test on squared lengths against 10^(−dps/2) instead of 10^(−dps)), and by the
    same test repeated on the 25-digit copy of the case that computes the closed-form start.  The case scaled and
    shifted solves to the base pose scaled and shifted (an independent route: the base case's own solve)."""
    from eo_reference import examples

    base = examples.aerial_case()
    moved = dict(base, points=[dict(p, object=[_dec(Fraction(v) * scale + shift) for v in p["object"]])
                               for p in base["points"]])
    got = {}
    for name, case in (("base", base), ("moved", moved)):
        path = tmp_path / f"{name}.json"
        path.write_text(json.dumps(case), encoding="utf-8")
        outcome, code, stdout = fz.run_full(["resect", "--method", method, "--input", str(path), "--json",
                                             "--digits", fz.DIGITS], tmp_path)
        assert outcome == "success", (name, code, stdout[:300])
        got[name] = json.loads(stdout)
    for k in "XYZ":
        moved_back = (Fraction(got["moved"]["position"][k]) - shift) / scale
        assert abs(moved_back - Fraction(got["base"]["position"][k])) < Fraction(1, 10**4)
    for a, b in zip(got["moved"]["rotation_matrix"], got["base"]["rotation_matrix"]):
        assert max(abs(Fraction(x) - Fraction(y)) for x, y in zip(a, b)) < Fraction(1, 10**9)


def test_an_angle_on_the_cut_is_certified():
    """Found by this fuzz: κ = 180° solved from data exact to 40 digits is −π + 10⁻³¹ at 80 working digits and
    +π at 40 (there the cut's snap of 10^(−dps/2) moves it); certify compared them as numbers and refused the
    pose as ``uncertified``.  The two runs' angles are now compared on the circle."""
    from mpmath import mp

    from eo_reference.angles import angle_value
    from eo_reference.precision import certify

    def compute():
        return {"kappa": angle_value(mp.pi if mp.dps < 60 else -mp.pi + mpmath.mpf(10) ** -31)}

    kappa = certify(compute, 30)["kappa"]
    assert abs(Fraction(kappa["deg"].text)) == 180 and kappa["rad"].text.startswith("-3.14159265358979323846")
    with pytest.raises(Exception, match="uncertified|digits"):      # a real disagreement is still refused
        certify(lambda: {"kappa": angle_value(mpmath.mpf(1) if mp.dps < 60 else mpmath.mpf(2))}, 30)


#: found by this fuzz: f, x0, y0 solved from a plane of points (rank 8 < 9) converged, then the covariance's
#: inverse of the singular normal matrix raised ZeroDivisionError — `internal`
PLANE_WITH_INTERIOR = {
    "kind": "resection", "convention": "lecture-first-system", "unknowns": "exterior+interior",
    "camera": {"f": "0.000035", "x0": "0.000000525", "y0": "0.000000525"},
    "points": [{"id": f"p{i}", "image": im, "object": ob} for i, (im, ob) in enumerate([
        (["0.00001940989208633093525179856115107913669065", "-0.000001316276978417266187050359712230215827338"],
         ["65.29336836276368318032420227335033739894", "-15.32624391985615984755203668226430389055",
          "-49.86913274193316898851388030441973284507"]),
        (["-0.000000690326703973589919078867909336124642699", "0.00005336529147711260517734208301461411489996"],
         ["128.4005460652453513657597195971850358265", "116.6645475992808032396739394387318832196",
          "-133.8412734350173396392918562956515746412"]),
        (["-0.00001042129778586850683713644638245628889547", "0.00001513858536895135684348672791160408111426"],
         ["37.97681487129203790517567896287416865031", "79.11458511766397612930996984082233980192",
          "-76.05028764490606616640516767719173286087"]),
        (["-0.00002114501338688085676037483266398929049531", "-0.000046856191432396251673360107095046854083"],
         ["-85.83440183212152365702959406806875497306", "15.02240657219974238257929918298514471355",
          "8.308956683837780565628652080733192820985"]),
        (["0.00003292275660115147905499305141949573158626", "0.00001194672920389120508239031169346833432599"],
         ["128.8048573115403005709381170338292392631", "-32.43403477957303773410169127210164835477",
          "-72.52242405709559171410953263334024442098"])])],
    "initial": {"position": ["24653784.6946242699066", "-38870025.3834951992688", "157100052.7124597637114"],
                "angles": ["18.3", "-29.1", "-53.0"]},
}


def test_interior_orientation_from_a_plane_is_degenerate_not_internal(tmp_path):
    """The five points lie on a plane (built so by the fuzz: d = 1 + ta·A + tb·B in the camera frame), where
    f, x0, y0 and the pose are not separable: the answer is the rank of the design at the solution."""
    path = tmp_path / "case.json"
    path.write_text(json.dumps(PLANE_WITH_INTERIOR), encoding="utf-8")
    outcome, code, stdout = fz.run_full(["resect", "--input", str(path), "--json", "--digits", fz.DIGITS], tmp_path)
    assert (outcome, code) == ("refusal", "degenerate-geometry")
    # proved by the rank of the design (at the closed-form start, or at the solution when the start passes)
    assert "the design matrix has rank 8 < 9 at the" in json.loads(stdout)["error"]["message"]
    obj = [[Fraction(v) for v in p["object"]] for p in PLANE_WITH_INTERIOR["points"]]     # the points are coplanar
    a, b, c = ([x - y for x, y in zip(obj[k], obj[0])] for k in (1, 2, 3))
    normal = [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    assert abs(sum(n * x for n, x in zip(normal, c))) < Fraction(1, 10**30) * sum(abs(n) for n in normal) * 100


#: found by this fuzz: a start mirrored through the points and turned by 180° (the points in front of it) that
#: Gauss–Newton refines to the best fit, from which the equal-angle iteration of the separate method meets a
#: singular matrix — refused as degenerate-geometry although the points determine the pose
MIRRORED_START = json.loads(r'''{"kind": "resection", "convention": "photo-theodolite", "camera": {"f": "0.001", "x0": "0", "y0": "-0.000045"}, "points": [{"id": "p0", "image": ["-0.000423833574683008", "0.000104666231059937"], "object": ["-4.061857676709460251966094744356768702063", "-0.1223488041776927306834585765770446413253", "-1.978612224096325979006288694812924541171"], "weight": "1e-12"}, {"id": "p1", "image": ["0", "-0.000288065340794718"], "object": ["-4.707083372996889904353493193029799668894", "-0.1562627191794265758405422814056494341823", "-1.944487030768569417600154273990465920732"], "weight": "1e-12"}, {"id": "p2", "image": ["-0.000388066722147845", "-0.00034758349314325"], "object": ["-4.450791789376101371624679273919386386924", "0.131926607716808967031866204984966352574", "-2.182137241010940228370156896646743278871"], "weight": "1e-12"}, {"id": "p3", "image": ["0.000190875820292781", "-0.0000733947501261989"], "object": ["-4.693611790135050321450882943149902837453", "-0.3763106137386260803145685521132883137985", "-1.765122812053520213531229160486834262632"], "weight": "1e-12"}, {"id": "p4", "image": ["-0.000571560385482879", "-0.000298742054541726"], "object": ["-4.245102683101453850350051128632373122397", "0.2429976028396214654370079404912996344303", "-2.27480047861013551940921445600726168104"], "weight": "1e-12"}], "initial": {"position": ["-4.128378924927582279898080513235292287092", "-0.3079991706157259817478781058478865609207", "-3.073063914615796543166817392777691873778"], "angles": ["338.1", "121.7", "205.9"]}}''')


def test_separate_from_a_mirrored_start_falls_back_to_the_closed_form_start(tmp_path):
    got = {}
    for name, case in (("mirrored start", MIRRORED_START), ("no start", dict(MIRRORED_START, initial=None))):
        path = tmp_path / f"{name}.json"
        path.write_text(json.dumps(case), encoding="utf-8")
        outcome, code, stdout = fz.run_full(["resect", "--method", "separate", "--input", str(path), "--json",
                                             "--digits", fz.DIGITS], tmp_path)
        assert outcome == "success", (name, code, stdout[:400])
        got[name] = json.loads(stdout)
    assert any(w["code"] == "start-replaced" and "equal-angle" in w["message"] for w in got["mirrored start"]["warnings"])
    for k in "XYZ":
        assert abs(Fraction(got["mirrored start"]["position"][k]) - Fraction(got["no start"]["position"][k])) < Fraction(1, 10**12)


#: found by this fuzz's slow tier (16 of 10,000 inputs, all of this kind): interior orientation unknown, five
#: points (redundancy 1), a start turned by 180°: Gauss–Newton reached an exact fit with f = −153.24 and the
#: angles turned — the mirror solution, published without a warning
MIRROR_F_CASE = json.loads('{"kind": "resection", "convention": "wolf-opk", "camera": {"f": "153.24", "x0": "0.45972", "y0": "0"}, "points": [{"id": "p0", "image": ["4.36734", "12.688272"], "object": ["2.859936915723715249101905220974811939236", "0.1207712679967212944184212245160803127518", "-0.5752805787387526913348679474423277183226"]}, {"id": "p1", "image": ["37.834956", "-12.734244"], "object": ["2.864076270550491054398412333504974962843", "-0.09636404270626124291694372125187820529258", "-0.4174860056998311816279855778867430324091"]}, {"id": "p2", "image": ["24.640992", "26.066124"], "object": ["2.79708276187493668191972026403591654417", "0.1534561296469306396139800687704271331059", "-0.4379550144444565114066459588796013672186"]}, {"id": "p3", "image": ["14.113404", "38.662452"], "object": ["2.802710584449828095176798199166565088814", "0.2587702791987680372800274887390597481927", "-0.4738262509322832787582519138898555635047"]}, {"id": "p4", "image": ["-8.642736", "0.551664"], "object": ["2.860698187770483860740404098012634773225", "0.06231733876992839335485415116477533548059", "-0.6789317789958645016095445502736814604598"]}], "unknowns": "exterior+interior", "initial": {"position": ["1.939", "-0.216", "-0.783"], "angles": ["301.4", "-71.7", "105.9"]}}')


def test_a_solution_with_negative_principal_distance_is_not_published(tmp_path):
    path = tmp_path / "case.json"
    path.write_text(json.dumps(MIRROR_F_CASE), encoding="utf-8")
    outcome, code, stdout = fz.run_full(["resect", "--input", str(path), "--json", "--digits", fz.DIGITS], tmp_path)
    assert outcome == "success", (outcome, code)
    out = json.loads(stdout)
    assert Fraction(out["interior"]["f"]) > 0
    assert abs(Fraction(out["interior"]["f"]) - Fraction(MIRROR_F_CASE["camera"]["f"])) < Fraction(1, 10**4)
    assert [w["code"] for w in out["warnings"]] == ["start-replaced"]
    assert "principal distance" in out["warnings"][0]["message"]


#: found by this fuzz's slow tier (2 of 9,999 separate inputs): points on a tilted plane seen in a narrow field
#: of view (image extent 0.027·f), refused as not-converged by the separate method although Gauss–Newton solves
#: it.  The corrections of the equal-angle iteration (9.1) stall at ~10^(11−dps) of the centre, a hundred times
#: the fixed threshold 10^(8−dps)·(1 + |S|): the pair cosines hold the geometry in their last digits.  (Its
#: uniform weights 1e-300, f = 0.00015324 and the mirrored start play no part: (9.1) is unweighted, its rays are
#: unit vectors, the start is replaced.)  The drawn pose: S = (−244, −621, −84), angles (−180°, −31°, −49.5°).
NARROW_PLANE = json.loads(r'''{"kind": "resection", "convention": "photo-theodolite", "camera": {"f": "0.00015324", "x0": "-0.00000022986", "y0": "0"}, "points": [{"id": "p0", "image": ["-0.000000200512673510035", "0.0000040792783821051"], "object": ["-265.2691754533468968123989874968670281728", "-1525.377463001632087778775912822297915105", "-606.5190608870324550745596802221764193005"], "weight": "1e-300"}, {"id": "p1", "image": ["-0.00000160736699161007", "-0.000000573961246504195"], "object": ["-235.3034451940282310803083841937877515869", "-1481.466304412886908624392369840490397649", "-595.8775355537062135218913684627690187316"], "weight": "1e-300"}, {"id": "p2", "image": ["-0.000000847259324298086", "0.0000024844743893441"], "object": ["-254.0035702249502544962514946937007474491", "-1511.127895109449060996238603153411719942", "-602.5082188652134944613981223689013217101"], "weight": "1e-300"}, {"id": "p3", "image": ["-0.00000112050698167945", "0.000000175084449389977"], "object": ["-241.0751957777084611929018070098431244561", "-1486.431777990476690570478123889690198334", "-597.9429331788730129098131576238925141872"], "weight": "1e-300"}], "initial": {"position": ["-253.8256933250169217909303366970993258324", "-2381.201720257222373984942504852945115515", "-1117.423874242412587983831164338869636965"], "angles": ["-180.0", "-31.0", "-49.5"]}}''')


def _separate_of(case: dict, dps: int, extra: int = 0):
    """The (9.1) corrections from the case's Gauss–Newton start at ``dps``, ``extra`` steps past convergence,
    with the rounding floor and the fixed threshold at the last one."""
    from eo_reference.casefile import resection_case
    from eo_reference.precision import working_precision

    with working_precision(dps):
        prob = resection._Problem(resection_case(case))
        start, p, *_ = resection._refine(prob)
        out = resection.separate(prob, start, p)
        S = [mpmath.mpf(out["position"][k]) for k in "XYZ"]
        rays, steps = prob.bearings(), []
        for _ in range(extra):
            N, g = resection.q9_normal(prob.P, rays, S)
            delta = mpmath.lu_solve(mpmath.matrix(N), mpmath.matrix(g))
            steps.append(max(abs(d) for d in delta))
            floor = resection.separate_floor(prob.P, S, mpmath.matrix(N))
            S = [S[i] + delta[i] for i in range(3)]
        fixed = mpmath.mpf(10) ** (8 - dps) * (1 + max(abs(v) for v in S))
        return out, steps, (floor if extra else None), fixed


def test_separate_converges_at_the_rounding_floor_of_a_narrow_view(tmp_path):
    path = tmp_path / "case.json"
    path.write_text(json.dumps(NARROW_PLANE), encoding="utf-8")
    outcome, code, stdout = fz.run_full(["resect", "--method", "separate", "--input", str(path), "--json",
                                         "--digits", fz.DIGITS], tmp_path)
    assert outcome == "success", (code, stdout[:400])
    out = json.loads(stdout)
    for k, t in zip("XYZ", (-244, -621, -84)):      # the drawn pose, to 10^-9 of the scene (size about 1000)
        assert abs(Fraction(out["position"][k]) - t) < Fraction(1000, 10**9)
    drawn = rotation.matrix_from_angles("photo-theodolite", [mpmath.radians(a) for a in (-180, -31, Fraction(-99, 2))])
    assert max(abs(Fraction(v) - Fraction(mpmath.nstr(w, 40))) for row, wrow in zip(out["rotation_matrix"], drawn)
               for v, w in zip(row, wrow)) < Fraction(1, 10**9)
    assert int(out["iterations"]) < 10


def test_the_rounding_floor_bounds_the_stalled_corrections():
    """The cause, shown: past convergence the (9.1) corrections of NARROW_PLANE stay above the fixed threshold
    (so it could stop only by luck) and below the rounding floor :func:`resection.separate_floor`."""
    _, steps, floor, fixed = _separate_of(NARROW_PLANE, 40, extra=6)
    assert max(steps) <= floor
    assert sum(s > fixed for s in steps) >= 4


def test_the_floor_rule_stops_only_in_the_noise_and_below_half_the_digits():
    """:func:`resection.separate_converged` on made-up corrections at 40 digits, scale 10^3."""
    with mpmath.workdps(40):
        e = lambda k: mpmath.mpf(10) ** k      # noqa: E731
        scale = e(3)
        assert resection.separate_converged([e(-20), e(-30)], [e(-26), e(-26)], scale)        # the fixed threshold
        assert resection.separate_converged([e(-28), e(-28)], [e(-26), e(-26)], scale)        # twice in the noise
        assert not resection.separate_converged([e(-28)], [None, e(-26)], scale)              # the first step
        assert not resection.separate_converged([e(-20), e(-28)], [e(-26), e(-26)], scale)    # once only
        assert not resection.separate_converged([e(-28), e(-25)], [e(-26), e(-26)], scale)   # above the floor
        assert not resection.separate_converged([e(-18), e(-18)], [e(-16), e(-16)], scale)   # a floor too coarse
        assert not resection.separate_converged([e(-18), e(-28)], [e(-16), e(-26)], scale)   # the first one
        assert not resection.separate_converged([e(-10), e(-28)], [None, e(-26)], scale)     # not computed


def test_every_defect_carries_its_case_and_is_logged(tmp_path, monkeypatch):
    """A defect of kind ``exit 3`` (here: an exception without a message, planted in the solver) names the
    exception, carries the case JSON in its message, and is appended to EO_FUZZ_DEFECTS with argv, exit, stdout."""
    def planted(*args, **kwargs):
        raise ZeroDivisionError()

    log = tmp_path / "defects.jsonl"
    monkeypatch.setenv("EO_FUZZ_DEFECTS", str(log))
    monkeypatch.setattr(resection, "resect_certified", planted)
    folder = tmp_path / "run"
    folder.mkdir()
    drawn = (NARROW_PLANE, {}, False, {"kind": "plane"})
    with pytest.raises(fz.Defect) as caught:
        check("resect --method separate (solver)", drawn, folder)
    assert str(caught.value).startswith("exit 3") and json.dumps(NARROW_PLANE) in str(caught.value)
    records = [json.loads(line) for line in log.read_text(encoding="utf-8").splitlines()]
    assert len(records) == 1 and records[0]["case"] == NARROW_PLANE and records[0]["exit"] == 3
    assert records[0]["argv"][:3] == ["resect", "--method", "separate"]
    error = json.loads(records[0]["stdout"])["error"]
    assert error["code"] == "internal"
    assert error["message"].startswith("ZeroDivisionError (an exception without a message)")


def test_the_equal_angle_iteration_on_a_control_point_is_refused_not_divided_by():
    """An audit of the separate path for exceptions (the slow tier's one `internal` left no input): a centre on
    a control point made q9_normal divide by |P_a − S| = 0 (ZeroDivisionError, whose text is empty).  It is now
    ``not-converged`` naming the point, from which :func:`resection.solve` falls back to the closed-form start."""
    from eo_reference.casefile import resection_case
    from eo_reference.errors import EOError
    from eo_reference.precision import working_precision

    with working_precision(40):
        prob = resection._Problem(resection_case(NARROW_PLANE))
        on_point = [to_mpf(v) for v in prob.case.points[2].object] + [mpmath.mpf(0)] * 3
        with pytest.raises(EOError, match="reached control point 'p2'") as caught:
            resection.separate(prob, on_point, on_point)
        assert caught.value.code == "not-converged"



#: found by the audit of the separate path: the camera on the sphere over b and c (Thales), S = (0, 0, 10),
#: angles 0, f = 1: the image angle between b and c is 90° as is the object angle at a, so the leading coefficient
#: of Grunert's quartic for the triple (a, b, c), A₄ = (a² − b² − c²)² − 4b²c²·cos²α = 4b²c²(cos²A − cos²α), is
#: exactly 0 and mpmath.polyroots divided by it — `internal` (ZeroDivisionError, an empty text) from both methods
THALES = {"kind": "resection", "convention": "wolf-opk", "camera": {"f": "1", "x0": "0", "y0": "0"},
          "points": [{"id": "a", "image": ["0", "1"], "object": ["0", "5", "5"]},
                     {"id": "b", "image": ["1", "0"], "object": ["5", "0", "5"]},
                     {"id": "c", "image": ["-1", "0"], "object": ["-5", "0", "5"]},
                     {"id": "d", "image": ["0.3", "-0.2"], "object": ["1.8", "-1.2", "4"]}]}


@pytest.mark.parametrize("method", ["separate", "gauss-newton"])
def test_a_vanishing_leading_coefficient_of_the_p3p_quartic_is_a_cubic(tmp_path, method):
    from eo_reference._generated import resection as closed
    from eo_reference.casefile import resection_case
    from eo_reference.precision import working_precision

    with working_precision(25):       # the cause: the quartic of (a, b, c) at the start's precision
        prob = resection._Problem(resection_case(THALES))
        j = prob.bearings()
        d2 = lambda u, v: sum((x - y) ** 2 for x, y in zip(prob.P[u], prob.P[v]))     # noqa: E731
        assert closed.p3p_quartic(d2(1, 2), d2(0, 2), d2(0, 1), resection._dot(j[1], j[2]), resection._dot(j[0], j[2]),
                                  resection._dot(j[0], j[1]))[0] == 0
    path = tmp_path / "case.json"
    path.write_text(json.dumps(THALES), encoding="utf-8")
    outcome, code, stdout = fz.run_full(["resect", "--method", method, "--input", str(path), "--json",
                                         "--digits", fz.DIGITS], tmp_path)
    assert outcome == "success", (code, stdout[:300])
    out = json.loads(stdout)          # the pose the case was built from (each image ray ∝ (x, y, −f), R = I)
    assert [Fraction(out["position"][k]) for k in "XYZ"] == [0, 0, 10]
    assert all(abs(Fraction(v) - (i == k)) < Fraction(1, 10**30) for i, row in enumerate(out["rotation_matrix"])
               for k, v in enumerate(row))


@pytest.mark.parametrize("method", ["separate", "gauss-newton"])
def test_a_start_with_a_point_in_its_principal_plane_is_replaced_not_divided_by(tmp_path, method):
    """Found by the same audit: a start whose principal plane contains a control point (THALES from (1, 1, 5),
    angles 0: the points a, b, c at depth 0) made the start check divide by that depth — `internal`
    (ZeroDivisionError, an empty text).  The start is now replaced, with a warning that names the point."""
    path = tmp_path / "case.json"
    path.write_text(json.dumps(dict(THALES, initial={"position": ["1", "1", "5"], "angles": ["0", "0", "0"]})),
                    encoding="utf-8")
    outcome, code, stdout = fz.run_full(["resect", "--method", method, "--input", str(path), "--json",
                                         "--digits", fz.DIGITS], tmp_path)
    assert outcome == "success", (code, stdout[:300])
    out = json.loads(stdout)
    assert [Fraction(out["position"][k]) for k in "XYZ"] == [0, 0, 10]
    assert [w["code"] for w in out["warnings"]] == ["start-replaced"] and "principal plane" in out["warnings"][0]["message"]


#: found by the slow tier (a telephoto plane from exact data, started behind the points): the best closed-form
#: start lay in the basin of the plane's mirror-tilt pose, which Gauss–Newton refined to σ0 = 6.6e-9
RIVAL_MINIMUM_CASE = {"kind": "resection", "convention": "wolf-opk", "camera": {"f": "1000.0", "x0": "0.01", "y0": "0.01"}, "points": [{"id": "p0", "image": ["-0.03", "0.507"], "object": ["386001031999.2568025352224970236553640307", "-1000004818748.297197522582041898105333859", "164999297243.6599596076309528677141235528"]}, {"id": "p1", "image": ["-0.004", "0.545"], "object": ["386001032023.3548104893010674444982831278", "-1000004818756.1115679067851678809958098", "164999297282.107607495943380059244208973"]}, {"id": "p2", "image": ["-0.511", "-0.16"], "object": ["386001031568.0404617630339997671272297581", "-1000004818588.999310640557559460574236584", "164999296561.8046592058774309656727544543"]}, {"id": "p3", "image": ["0.974", "-0.208"], "object": ["386001032044.9260461000729975158465261687", "-1000004819943.134505565398430097156878383", "164999296944.4624871898141256166380498472"]}], "initial": {"position": ["386001882817.7890604438152808755637015426", "-1000004661018.271290817661599668416129313", "164998796016.0173567496329447546345684136"], "angles": ["197.5", "121.7", "129.5"]}}


def test_the_least_of_the_rival_minima_is_published(tmp_path):
    """Exact data fit exactly (σ0 at rounding level) at the drawn pose; the rival minimum reached from the
    best P3P start fits to σ0 = 6.6e-9 and must not be published (resection._least_of_rival_minima)."""
    path = tmp_path / "case.json"
    path.write_text(json.dumps(RIVAL_MINIMUM_CASE), encoding="utf-8")
    outcome, code, stdout = fz.run_full(["resect", "--input", str(path), "--json", "--digits", "30"], tmp_path)
    assert outcome == "success", code
    out = json.loads(stdout)
    assert Fraction(out["sigma0"]) < Fraction(1, 10**20)
    # the images, reprojected by this test's own pinhole model from the published pose, fit to 1e-20 of the field
    assert _reprojects(RIVAL_MINIMUM_CASE, out, Fraction(1, 10**20))


def _reprojects(case: dict, out: dict, tol: Fraction) -> bool:
    """Whether the published pose reprojects every image point within ``tol``, by the generator's pinhole
    model inverted (c = Rᵀ(P − S) in the camera frame), not the reference's collinearity code."""
    conv = rotation.convention(case["convention"])
    cam = conv["camera"]
    published = [[Fraction(v) for v in row] for row in out["rotation_matrix"]]
    R = [[published[j][i] for j in range(3)] for i in range(3)] if conv["transpose"] else published   # object ← camera
    S = [Fraction(out["position"][k]) for k in "XYZ"]
    f, x0, y0 = (Fraction(case["camera"][k]) for k in ("f", "x0", "y0"))
    for p in case["points"]:
        d = [Fraction(v) - s for v, s in zip(p["object"], S)]
        c = [sum(R[i][j] * d[i] for i in range(3)) for j in range(3)]
        depth = cam["depth_sign"] * c[cam["depth"]]
        x, y = x0 + f * c[cam["xi"]] / depth, y0 + f * c[cam["eta"]] / depth
        if abs(x - Fraction(p["image"][0])) >= tol or abs(y - Fraction(p["image"][1])) >= tol:
            return False
    return True


#: found by the slow tier: uniform weights 1e-300, exact data, a start behind the points.  The user start's
#: minimum (vᵀPv = 4.6e-310) was kept because the comparison with the closed-form start had an absolute floor
#: of 10^(−dps); the closed-form start reaches the drawn pose (vᵀPv = 7e-382)
TINY_WEIGHTS_CASE = {"kind": "resection", "convention": "lecture-first-system", "camera": {"f": "0.001", "x0": "-0.0000015", "y0": "0"}, "points": [{"id": "p0", "image": ["-0.00000455", "0.0000384"], "object": ["0.0005998536896938609875072232452778638927845", "-0.0005842363918599540513359398763369127572102", "-0.0002389284482774632541151593330779666412729"], "weight": "1e-300"}, {"id": "p1", "image": ["0.00000645", "0.000005"], "object": ["0.0005998037837388263792027822512729276961727", "-0.000584123670027251786212396726154003401911", "-0.0002390104014143177773042189838740593090191"], "weight": "1e-300"}, {"id": "p2", "image": ["-0.00004045", "-0.0000099"], "object": ["0.000599768516476152861524528942555151884928", "-0.0005841571983239873141279898505565487667192", "-0.0002389878908054990754025782339704309712718"], "weight": "1e-300"}, {"id": "p3", "image": ["0.00001935", "-0.00002865"], "object": ["0.0005997819652862535625566631885179244842717", "-0.0005840888996467881677965387188553188976409", "-0.0002390665030589600716464252090492963719423"], "weight": "1e-300"}], "initial": {"position": ["0.0005994909775975468953955988138119339790784", "-0.0005833370799289906597364325859513919117406", "-0.000239362621778120089234190879985876646753"], "angles": ["220.2", "239.6", "190.0"]}}


def test_a_user_start_minimum_is_compared_in_the_unit_of_the_weights(tmp_path):
    path = tmp_path / "case.json"
    path.write_text(json.dumps(TINY_WEIGHTS_CASE), encoding="utf-8")
    outcome, code, stdout = fz.run_full(["resect", "--input", str(path), "--json", "--digits", "30"], tmp_path)
    assert outcome == "success", code
    out = json.loads(stdout)
    assert _reprojects(TINY_WEIGHTS_CASE, out, Fraction(1, 10**25)) and "start-replaced" in [w["code"] for w in out["warnings"]]


def _data(name: str) -> list:
    with open(os.path.join(os.path.dirname(__file__), "data", name), encoding="utf-8") as f:
        return [json.loads(line) for line in f]


@pytest.mark.parametrize("entry", _data("local_minima.jsonl"), ids=lambda e: e["info"]["kind"] + "-" + e["info"]["start"])
def test_hard_configurations_reach_the_exact_fit_not_a_local_minimum(entry):
    """Finding 12 of the solver fuzz: exact data (images to 15 or 40 digits) of hard configurations, published
    at a local minimum 10¹³–10⁵⁰ above the exact fit.  The fit reached must be at the level of the images'
    rounding: every closed-form route that was missing (the user start compared with the closed-form start,
    not its minimum; the first triple's poses only; a pose lost as a near-double root at 25 digits; a double
    root split into a complex pair) now leads there."""
    from eo_reference.casefile import resection_case

    case = resection_case(entry["case"])
    digits = entry["info"]["image_digits"]
    with mpmath.workdps(40):
        out = resection.solve(case, full=False)
        prob = resection._Problem(case)
        behind, vtpv = prob.cost([to_mpf(v) for v in out[resection.POSE_KEY].value])
        # the images' rounding to `digits` significant digits leaves vᵀPv ≈ Σw·(extent·10^−digits)² at the drawn
        # pose; allowed: 10^(digits/2) above that (the local minima were 10^13 and more above the exact fit)
        floor = mpmath.fsum(prob.w) * prob.extent() ** 2 * mpmath.mpf(10) ** (-(3 * digits) // 2)
    assert behind == 0 and vtpv <= floor, (entry["why"], vtpv, floor)


@pytest.mark.parametrize("entry", _data("separate_rounding_ties.jsonl"), ids=lambda e: e["info"]["start"])
def test_an_exact_fit_is_not_traded_for_a_rounding_tie(entry):
    """Found by the separate solver fuzz after the every-start search (finding 13): at 40 digits the solution's
    vᵀPv (1e-64) lies far below the rounding floor 10^(−dps)·Σw·extent² (3e-22), and another P3P pose reached
    the same pose with a vᵀPv 5 times lower by rounding alone; taking it swapped the (9.1) start for that pose
    (vᵀPv 9e4 at the start), from which the equal-angle iteration diverged to 1e120: `not-converged` for a
    well-posed case.  Both routes must give the same solution, and (9.1) must converge to it."""
    from eo_reference.casefile import resection_case

    case = resection_case(entry["case"])
    with mpmath.workdps(40):
        out = resection.solve(case, "separate", full=False)
        prob = resection._Problem(case)
        assert not resection._better_fit(prob, mpmath.mpf(0), prob.cost([to_mpf(v) for v in out[resection.POSE_KEY].value])[1])
        scale = 1 + max(abs(to_mpf(_q(c))) for c in entry["case"]["points"][0]["object"])
        assert out["difference_from_gauss_newton"]["position"] <= mpmath.mpf(10) ** -20 * scale


def test_better_fit_needs_both_the_relative_and_the_floor_margin():
    """Independent of any solve: the rule's two margins (10⁻⁶ relative, the floor in vᵀPv's unit)."""
    from eo_reference.casefile import resection_case

    case = resection_case(_data("separate_rounding_ties.jsonl")[1]["case"])
    with mpmath.workdps(40):
        prob = resection._Problem(case)
        floor = mpmath.mpf(10) ** -60 * mpmath.fsum(prob.w) * prob.extent() ** 2   # 10^(−3·dps/2) at 40 digits
        assert not resection._better_fit(prob, floor / 10, floor / 2)              # both below the floor: a tie
        assert resection._better_fit(prob, floor, 3 * floor)                       # apart by more than the floor
        assert not resection._better_fit(prob, 1000 * floor * (1 - mpmath.mpf(10) ** -7), 1000 * floor)  # < 10⁻⁶ relative
