"""Space resection: recovery from no guess, noise and σ0, invariances, both methods, every error code."""

from __future__ import annotations

import json
import random
from fractions import Fraction

import mpmath
import pytest
from hypothesis import given, settings, strategies as st
from mpmath import mp

from eo_reference import resection, rotation
from eo_reference._generated import collinearity as C
from eo_reference.errors import EOError
from eo_reference.precision import fraction_of, working_precision

from .conftest import ROOT, run_cli

DIG = 60


def image_of(name, S, ang, f, P, x0=0, y0=0):
    return getattr(C, f"image_from_object_{name.replace('-', '_')}")(*S, *ang, f, x0, y0, *P)


@st.composite
def scenes(draw, name=None):
    """A pose with any heading (aerial) or a near-horizontal terrestrial view, and 4–9 points in front.

    Drawn as integers only; :func:`materialise` turns them into numbers at the caller's precision.
    """
    name = name or draw(st.sampled_from(["lecture-first-system", "wolf-opk", "photo-theodolite"]))
    n = draw(st.integers(4, 9))
    if name == "photo-theodolite":
        ang = (draw(st.integers(0, 359_999)), draw(st.integers(-85_000, 85_000)), draw(st.integers(-20_000, 20_000)))
        S = (draw(st.integers(-5000, 5000)), draw(st.integers(-5000, 5000)), draw(st.integers(0, 3000)))
        depths = [draw(st.integers(15, 40)) for _ in range(n)]
    else:
        ang = (draw(st.integers(-8000, 8000)), draw(st.integers(-8000, 8000)), draw(st.integers(-180_000, 180_000)))
        S = (draw(st.integers(-1000_000, 1000_000)), draw(st.integers(-1000_000, 1000_000)), draw(st.integers(1200_000, 2500_000)))
        depths = [draw(st.integers(1000, 2400)) for _ in range(n)]
    corners = [(-35, -35), (35, -30), (0, 38)]          # a spread triangle in the image: never collinear
    spots = [corners[i] if i < 3 else (draw(st.integers(-38, 38)), draw(st.integers(-38, 38))) for i in range(n)]
    return name, ang, S, depths, spots


def materialise(spec):
    """The scene at the working precision: (name, angles rad, S, f, object points)."""
    name, ang, S, depths, spots = spec
    terrestrial = name == "photo-theodolite"
    f = mpmath.mpf(21) if terrestrial else mpmath.mpf("153.24")
    rad = [mpmath.mpf(a) / 1000 * mp.pi / 180 for a in ang]
    S = [mpmath.mpf(v) / 1000 for v in S]
    R = rotation.matrix_from_angles(name, rad)
    conv = rotation.REGISTRY[name]
    R = [[R[j][i] for j in range(3)] for i in range(3)] if conv["transpose"] else R   # object ← camera
    cam = conv["camera"]
    pts = []
    for depth, (a, b) in zip(depths, spots):
        ray = [mpmath.mpf(0)] * 3
        ray[cam["xi"]], ray[cam["eta"]], ray[cam["depth"]] = a * f / 150, b * f / 150, cam["depth_sign"] * f
        d = [mpmath.fsum(R[i][k] * ray[k] for k in range(3)) for i in range(3)]
        L = mpmath.sqrt(mpmath.fsum(v * v for v in d))
        pts.append([S[i] + depth * d[i] / L for i in range(3)])
    return name, rad, S, f, pts


def case_of(name, rad, S, f, pts, noise=None, rnd=None):
    cps = []
    for i, P in enumerate(pts):
        x, y = image_of(name, S, rad, f, P)
        if noise:
            x += mpmath.mpf(rnd.gauss(0, 1)) * noise
            y += mpmath.mpf(rnd.gauss(0, 1)) * noise
        cps.append(resection.ControlPoint(str(i + 1), (fraction_of(x), fraction_of(y)), tuple(fraction_of(v) for v in P)))
    return resection.ResectionCase(name, fraction_of(f), Fraction(0), Fraction(0), cps)


def _agree(a, b, digits):
    return abs(a - b) <= mpmath.mpf(10) ** (-digits) * max(1, abs(b))


def _angle_agree(a, b, digits):
    return abs(mpmath.sin((a - b) / 2)) <= mpmath.mpf(10) ** (-digits)


@settings(max_examples=12)
@given(scenes())
def test_recovers_the_pose_to_45_digits_from_no_guess(scene):
    with working_precision(DIG):
        name, rad, S, f, pts = materialise(scene)
        out = resection.solve(case_of(name, rad, S, f, pts))
        for k, s in zip("XYZ", S):
            assert _agree(out["position"][k], s, 45), (k, out["position"][k], s)
        got = rotation.matrix_from_angles(name, [out["angles"][a]["rad"] for a in rotation.REGISTRY[name]["angles"]])
        want = rotation.matrix_from_angles(name, rad)
        assert max(abs(got[i][j] - want[i][j]) for i in range(3) for j in range(3)) < mpmath.mpf(10) ** -45


@settings(max_examples=8)
@given(scenes(), st.integers(0, 2**32 - 1))
def test_sigma0_is_consistent_with_the_noise_drawn(scene, seed):
    """With Gaussian noise of σ on x and y, σ0 lies within the 99.9 % chi-square band of its redundancy."""
    with working_precision(30):
        name, rad, S, f, pts = materialise(scene)
        sigma = mpmath.mpf("0.002")
        rnd = random.Random(seed)
        out = resection.solve(case_of(name, rad, S, f, pts, sigma, rnd))
        r = 2 * len(pts) - 6
        ratio2 = (out["sigma0"] / sigma) ** 2          # ~ chi²(r)/r
        lo = mpmath.findroot(lambda q: mpmath.gammainc(r / mpmath.mpf(2), 0, r * q / 2, regularized=True) - mpmath.mpf("0.0005"), 0.2)
        hi = mpmath.findroot(lambda q: mpmath.gammainc(r / mpmath.mpf(2), 0, r * q / 2, regularized=True) - mpmath.mpf("0.9995"), 2.5)
        assert lo <= ratio2 <= hi, (ratio2, lo, hi)


def test_sigma0_uses_the_redundancy_2n_minus_u():
    """σ0² · (2n − u) equals the weighted sum of squared residuals (not divided by 2n, nor by n − u)."""
    data = json.loads((ROOT / "examples/resection-aerial.json").read_text(encoding="utf-8"))
    from eo_reference import casefile
    case = casefile.resection_case(data)
    with working_precision(50):
        out = resection.solve(case)
        vtpv = mpmath.fsum(v["vx"] ** 2 + v["vy"] ** 2 for v in out["residuals"].values())
        assert out["redundancy"] == str(2 * 6 - 6)
        assert abs(out["sigma0"] ** 2 * 6 - vtpv) <= mpmath.mpf(10) ** -45 * vtpv


@settings(max_examples=6)
@given(scenes("lecture-first-system"), st.randoms(use_true_random=False))
def test_invariant_under_point_order(scene, rnd):
    with working_precision(50):
        name, rad, S, f, pts = materialise(scene)
        a = resection.solve(case_of(name, rad, S, f, pts))
        shuffled = list(pts)
        rnd.shuffle(shuffled)
        b = resection.solve(case_of(name, rad, S, f, shuffled))
        for k in "XYZ":
            assert _agree(a["position"][k], b["position"][k], 40)


@settings(max_examples=6)
@given(scenes("lecture-first-system"), st.integers(0, 359), st.tuples(*[st.integers(-10**6, 10**6)] * 3))
def test_equivariant_under_a_rigid_motion_of_the_object_frame(scene, yaw, shift):
    """Turn and shift the object frame: S moves with it, R becomes Q·R, the image is unchanged."""
    with working_precision(50):
        name, rad, S, f, pts = materialise(scene)
        q = yaw * mp.pi / 180
        Q = [[mpmath.cos(q), -mpmath.sin(q), 0], [mpmath.sin(q), mpmath.cos(q), 0], [0, 0, 1]]
        t = [mpmath.mpf(v) / 1000 for v in shift]
        move = lambda P: [mpmath.fsum(Q[i][k] * P[k] for k in range(3)) + t[i] for i in range(3)]  # noqa: E731
        base = case_of(name, rad, S, f, pts)
        moved = resection.ResectionCase(name, base.f, base.x0, base.y0, [
            resection.ControlPoint(p.id, p.image, tuple(fraction_of(v) for v in move([mpmath.mpf(c.numerator) / c.denominator for c in p.object])))
            for p in base.points])
        a, b = resection.solve(base), resection.solve(moved)
        Sa = move([a["position"][k] for k in "XYZ"])
        for i, k in enumerate("XYZ"):
            assert _agree(b["position"][k], Sa[i], 35)
        Ra, Rb = a["rotation_matrix"], b["rotation_matrix"]
        QRa = [[mpmath.fsum(Q[i][k] * Ra[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
        assert max(abs(QRa[i][j] - Rb[i][j]) for i in range(3) for j in range(3)) < mpmath.mpf(10) ** -35


@settings(max_examples=6)
@given(scenes())
def test_separate_determination_agrees_with_gauss_newton_on_error_free_data(scene):
    with working_precision(DIG):
        name, rad, S, f, pts = materialise(scene)
        case = case_of(name, rad, S, f, pts)
        gn, sep = resection.solve(case), resection.solve(case, "separate")
        for k in "XYZ":
            assert _agree(sep["position"][k], gn["position"][k], 40)
        for a in rotation.REGISTRY[name]["angles"]:
            assert _angle_agree(sep["angles"][a]["rad"], gn["angles"][a]["rad"], 40)


def test_three_points_give_every_solution_flagged_ambiguous():
    data = json.loads((ROOT / "examples/resection-aerial.json").read_text(encoding="utf-8"))
    data["points"] = data["points"][:3]
    from eo_reference import casefile
    out = resection.resect_certified(casefile.resection_case(data), digits=40)
    assert out["ambiguous"] is True and len(out["solutions"]) >= 2
    xs = [Fraction(s["position"]["X"]) for s in out["solutions"]]
    assert any(abs(x - 1000) < Fraction(1, 10**6) for x in xs)


def test_interior_orientation_is_recovered_with_nine_unknowns():
    with working_precision(50):
        name, f = "lecture-first-system", mpmath.mpf("153.24")
        rad = [mpmath.mpf("0.03"), mpmath.mpf("-0.02"), mpmath.mpf("0.7")]
        S = [100, 200, 1500]
        pts = [[x, y, z] for x, y, z in ((600, 700, 40), (-400, 650, 130), (-350, -300, 10), (550, -250, 90),
                                          (100, 200, 300), (400, 100, -50), (-200, 500, 200), (0, -450, 60))]
        cps = []
        for i, P in enumerate(pts):
            x, y = image_of(name, S, rad, f, P, mpmath.mpf("0.015"), mpmath.mpf("-0.021"))
            cps.append(resection.ControlPoint(str(i), (fraction_of(x), fraction_of(y)), tuple(Fraction(v) for v in P)))
        case = resection.ResectionCase(name, Fraction("153"), Fraction(0), Fraction(0), cps, interior=True)
        out = resection.solve(case)
        assert _agree(out["interior"]["f"], f, 30) and abs(out["interior"]["x0"] - mpmath.mpf("0.015")) < mpmath.mpf(10) ** -30


def _write(tmp_path, data):
    p = tmp_path / "case.json"
    p.write_text(json.dumps(data), encoding="utf-8")
    return p


def _base():
    return json.loads((ROOT / "examples/resection-aerial.json").read_text(encoding="utf-8"))


def test_example_file_is_what_reference_examples_makes():
    from eo_reference import examples
    assert _base() == examples.aerial_case()


def test_error_codes(tmp_path):
    d = _base()
    d["points"] = d["points"][:2]
    r = run_cli("resect", "--input", str(_write(tmp_path, d)))
    assert r.returncode == 2 and r.stderr.startswith("error: too-few-points: ")
    d = _base()
    d["unknowns"] = "exterior+interior"
    d["points"] = d["points"][:4]
    r = run_cli("resect", "--input", str(_write(tmp_path, d)))
    assert r.returncode == 2 and r.stderr.startswith("error: too-few-points: ")
    d = _base()
    for i, p in enumerate(d["points"]):
        p["object"] = [str(100 * i), str(100 * i), "0"]
    r = run_cli("resect", "--input", str(_write(tmp_path, d)))
    assert r.returncode == 2 and r.stderr.startswith("error: degenerate-geometry: ")
    d = _base()   # a start looking up is replaced by the closed-form start, and the answer says so
    d["initial"] = {"position": ["1000", "2000", "1500"], "angles": ["-178", "1.5", "-80"]}
    r = run_cli("resect", "--input", str(_write(tmp_path, d)), "--json")
    assert r.returncode == 0, r.stderr
    assert [w["code"] for w in json.loads(r.stdout)["warnings"]] == ["start-replaced"]
    d = _base()
    d["convention"] = "sxyz"
    r = run_cli("resect", "--input", str(_write(tmp_path, d)))
    assert r.returncode == 2 and r.stderr.startswith("error: bad-case: ")
    d = _base()
    d["points"][0]["image"] = ["1"]
    r = run_cli("resect", "--input", str(_write(tmp_path, d)))
    assert r.returncode == 2 and "points[0].image" in r.stderr


def test_not_converged_reports_the_history(monkeypatch):
    monkeypatch.setattr(resection, "MAX_ITERATIONS", 1)
    from eo_reference import casefile
    case = casefile.resection_case(_base())
    case = resection.ResectionCase(case.convention, case.f, case.x0, case.y0, case.points,
                                   initial_position=(Fraction(900), Fraction(2100), Fraction(1300)),
                                   initial_angles=tuple(resection.ExactAngle(Fraction(v)) for v in (5, 5, 90)))
    with working_precision(40), pytest.raises(EOError) as e:
        resection.solve(case)
    assert e.value.code == "not-converged" and "corrections" in e.value.message


def test_near_critical_cylinder_warns_ill_conditioned(tmp_path):
    """Three points and a centre 1 mm off the vertical cylinder through their circle: the danger cylinder."""
    with working_precision(60):
        name, f = "lecture-first-system", mpmath.mpf(150)
        # points on the cylinder x² + y² = 500², centre on it too, a vertical image
        angs = [0, 110, 230]
        pts = [[500 * mpmath.cos(a * mp.pi / 180), 500 * mpmath.sin(a * mp.pi / 180), 0] for a in angs]
        radius = mpmath.mpf("500.001")     # a millimetre off the critical cylinder
        S = [radius * mpmath.cos(mp.pi * 300 / 180), radius * mpmath.sin(mp.pi * 300 / 180), mpmath.mpf(1200)]
        rad = [0, 0, 0]
        cps = [{"id": str(i), "image": [mpmath.nstr(v, 55) for v in image_of(name, S, rad, f, P)],
                "object": [mpmath.nstr(v, 55) for v in P]} for i, P in enumerate(pts)]
    d = {"kind": "resection", "convention": name, "camera": {"f": "150"}, "points": cps,
         "initial": {"position": [mpmath.nstr(S[0] + 1, 20), mpmath.nstr(S[1] - 1, 20), "1190"], "angles": ["0.1", "-0.1", "0.2"]}}
    r = run_cli("resect", "--input", str(_write(tmp_path, d)), "--json")
    out = json.loads(r.stdout)
    assert r.returncode == 0, r.stderr
    assert [w["code"] for w in out["warnings"]] == ["ill-conditioned"]


def test_cli_json_keys():
    r = run_cli("resect", "--input", str(ROOT / "examples/resection-aerial.json"), "--json")
    d = json.loads(r.stdout)
    assert set(d) >= {"convention", "method", "position", "angles", "rotation_matrix", "iterations", "converged",
                      "sigma0", "std", "residuals", "condition_number"}
    assert set(d["angles"]) == {"alpha", "omega", "kappa"} and set(d["residuals"]["1"]) == {"vx", "vy"}
