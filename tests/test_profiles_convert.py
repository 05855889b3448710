"""Profiles as data, representations (double cover, π boundary), and `convert` between every pair."""

from __future__ import annotations

import itertools
import json
import random
from fractions import Fraction

import mpmath
import pytest

from eo_reference import convert as cv
from eo_reference import representations as rep
from eo_reference.errors import EOError
from eo_reference.precision import working_precision
from eo_reference.profiles import ProfileError, profiles, validate

PROFILES = list(profiles())
REQUIRED_NAMES = {"wolf-opk", "pix4d-opk", "pix4d-calibrated", "metashape-ypr", "metashape-opk", "opencv-rvec", "colmap",
                  "opensfm", "patb-opk", "aircraft-ypr-ned", "aircraft-ypr-enu", "chinese-phi-omega-kappa",
                  "lecture-first-system", "lecture-second-system", "photo-theodolite"}


def test_every_required_profile_is_shipped_with_a_source():
    assert REQUIRED_NAMES <= set(PROFILES)
    for p in profiles().values():
        assert p["sources"] and all(s["title"] for s in p["sources"])
        assert p["camera_axes"] and p["world_axes"]


def test_a_profile_without_sources_or_with_a_reflection_is_refused():
    good = dict(profiles()["colmap"])
    with pytest.raises(ProfileError):
        validate({**good, "sources": []})
    with pytest.raises(ProfileError):
        validate({**good, "camera_from_photogrammetric": [[1, 0, 0], [0, 1, 0], [0, 0, -1]]})


def _rx(t):
    c, s = mpmath.cos(t), mpmath.sin(t)
    return ((1, 0, 0), (0, c, -s), (0, s, c))


def _ry(t):
    c, s = mpmath.cos(t), mpmath.sin(t)
    return ((c, 0, s), (0, 1, 0), (-s, 0, c))


def _rz(t):
    c, s = mpmath.cos(t), mpmath.sin(t)
    return ((c, -s, 0), (s, c, 0), (0, 0, 1))


def test_metashape_ypr_reproduces_the_matrix_printed_on_the_agisoft_forum():
    # Agisoft forum topic 12200: Metashape.Utils.ypr2mat((30, 91, 0)) printed by a user of Metashape
    printed = [[0.8660254037844387, -0.008726203218641737, -0.4999238475781956],
               [-0.49999999999999994, -0.01511422733185856, -0.8658935039207541],
               [0.0, 0.9998476951563913, -0.017452406437283477]]
    with working_precision(30):
        M = cv.published_matrix(profiles()["metashape-ypr"], cv.parse_rotation(profiles()["metashape-ypr"], ["30", "91", "0"]))
        assert max(abs(M[i][j] - mpmath.mpf(printed[i][j])) for i in range(3) for j in range(3)) < 1e-15


def _pose(p, rng):
    kind = p["representation"]
    if kind == "euler":
        rot = [f"{rng.uniform(-170, 170):.6f}", f"{rng.uniform(-80, 80):.6f}", f"{rng.uniform(-170, 170):.6f}"]
        if p["unit"] == "gon":
            rot = [str(float(v) * 400 / 360)[:12] for v in rot]
        if p["unit"] == "rad":
            rot = [str(float(v) / 57.3)[:12] for v in rot]
    elif kind == "rotation-vector":
        rot = [f"{rng.uniform(-1, 1):.6f}" for _ in range(3)]
    elif kind == "quaternion":
        # an exactly unit quaternion: (1, a, b, c)/|·| with a Pythagorean norm: 1² + 2² + 2² + 4² = 5²
        rot = ["0.2", "0.4", "0.4", "0.8"] if p["quaternion"] == "hamilton-wxyz" else ["0.4", "0.4", "0.8", "0.2"]
    else:
        rot = ["0.36", "0.48", "-0.8", "-0.8", "0.6", "0", "0.48", "0.64", "0.6"]
    return rot, [f"{rng.uniform(-500, 500):.4f}" for _ in range(3)]


def _matrix_of(p, pose) -> list:
    """The published matrix from a converted pose's certified output (reading back through the profile)."""
    kind = p["representation"]
    if kind == "euler":
        return [a["deg"].text for a in pose["solutions"][0]]
    if kind == "rotation-vector":
        return [v.text for v in pose["rotation_vector"]]
    if kind == "quaternion":
        return [v.text for v in pose["quaternion"]]
    return [v.text for row in pose["matrix"] for v in row]


@pytest.mark.slow
@pytest.mark.parametrize("src", PROFILES)
def test_round_trip_every_pair_to_30_certified_digits(src):
    _round_trip_from(src)


@pytest.mark.parametrize("src", ["pix4d-opk", "colmap", "pix4d-calibrated"])
def test_round_trip_from_three_representations_ci(src):
    _round_trip_from(src)


def _round_trip_from(src):
    rng = random.Random(src)
    rot, pos = _pose(profiles()[src], rng)
    for dst in PROFILES:
        there = cv.convert(src, dst, rot, pos, digits=40)
        back_rot = _matrix_of(profiles()[dst], there["pose"])
        back = cv.convert(dst, src, back_rot, [v.text for v in there["pose"]["position"]],
                          unit="deg" if profiles()[dst]["representation"] == "euler" else None, digits=40)
        direct = cv.convert(src, src, rot, pos, digits=40)
        for a, b in zip(itertools.chain.from_iterable(back["pose"]["matrix"]), itertools.chain.from_iterable(direct["pose"]["matrix"])):
            assert abs(a.value - b.value) < mpmath.mpf(10) ** -30, (src, dst)
            assert a.digits >= 30 or a.text.strip("-0.") == "" or abs(a.value) < 1e-10
        for a, b in zip(back["pose"]["position"], direct["pose"]["position"]):
            assert abs(a.value - b.value) < mpmath.mpf(10) ** -25, (src, dst)


def test_pix4d_pose_matches_opencv_and_colmap_formulas_written_from_their_docs():
    np = pytest.importorskip("numpy")
    Rotation = pytest.importorskip("scipy.spatial.transform").Rotation
    omega, phi, kappa = 12.5, -7.25, 131.0
    T = np.array([1200.5, -340.25, 812.0])
    # Pix4D (article 202559089): R = Rx(ω)Ry(φ)Rz(κ), X' = Rᵀ(X − T), camera x right, y up, z back
    w, p, k = np.radians([omega, phi, kappa])
    Rx = np.array([[1, 0, 0], [0, np.cos(w), -np.sin(w)], [0, np.sin(w), np.cos(w)]])
    Ry = np.array([[np.cos(p), 0, np.sin(p)], [0, 1, 0], [-np.sin(p), 0, np.cos(p)]])
    Rz = np.array([[np.cos(k), -np.sin(k), 0], [np.sin(k), np.cos(k), 0], [0, 0, 1]])
    R = Rx @ Ry @ Rz
    # OpenCV / COLMAP: X_cam = R_cv X + t, x right, y down, z forward => R_cv = diag(1, −1, −1)·Rᵀ, t = −R_cv·T
    R_cv = np.diag([1, -1, -1]) @ R.T
    t = -R_cv @ T
    rvec = Rotation.from_matrix(R_cv).as_rotvec()
    qx, qy, qz, qw = Rotation.from_matrix(R_cv).as_quat()
    q = np.array([qw, qx, qy, qz]) * (1 if qw >= 0 else -1)
    args = ([str(omega), str(phi), str(kappa)], [str(v) for v in T])
    ocv = cv.convert("pix4d-opk", "opencv-rvec", *args)["pose"]
    col = cv.convert("pix4d-opk", "colmap", *args)["pose"]
    assert np.allclose([float(v.value) for v in ocv["rotation_vector"]], rvec, atol=1e-12)
    assert np.allclose([float(v.value) for v in ocv["position"]], t, atol=1e-9)
    assert np.allclose([float(v.value) for v in col["quaternion"]], q, atol=1e-12)
    assert np.allclose([float(v.value) for v in col["position"]], t, atol=1e-9)
    cv2 = pytest.importorskip("cv2")
    R_back, _ = cv2.Rodrigues(np.array([float(v.value) for v in ocv["rotation_vector"]]))
    assert np.allclose(R_back, R_cv, atol=1e-12)


def test_double_cover_and_half_turn():
    with working_precision(40):
        s = 1 / mpmath.sqrt(2)
        half = rep.matrix_from_axis_angle((s, s, 0), mpmath.pi)   # a half turn about (1, 1, 0)/√2
        q = rep.quaternion_from_matrix(half)
        assert abs(q[0]) < 1e-35 and q[1] > 0
        r, is_half = rep.rotation_vector_from_matrix(half)
        assert is_half and abs(mpmath.sqrt(sum(v * v for v in r)) - mpmath.pi) < 1e-35
        minus = rep.matrix_from_rotation_vector([-v for v in r])
        assert max(abs(minus[i][j] - half[i][j]) for i in range(3) for j in range(3)) < 1e-35
        for sign in (1, -1):
            qq = [sign * v for v in (mpmath.mpf("0.2"), mpmath.mpf("0.4"), mpmath.mpf("0.4"), mpmath.mpf("0.8"))]
            R = rep.matrix_from_quaternion(qq)
            back = rep.quaternion_from_matrix(R)
            assert back[0] > 0 and max(abs(a - b) for a, b in zip(back, [abs(v) for v in qq])) < 1e-35
        # JPL: the same four numbers stand for the transposed (inverse) rotation
        Rh = rep.matrix_from_quaternion([mpmath.mpf(v) for v in ("0.4", "0.4", "0.8", "0.2")], "hamilton-xyzw")
        Rj = rep.matrix_from_quaternion([mpmath.mpf(v) for v in ("0.4", "0.4", "0.8", "0.2")], "jpl-xyzw")
        assert max(abs(Rh[i][j] - Rj[j][i]) for i in range(3) for j in range(3)) < 1e-35
        ident = rep.all_representations(((1, 0, 0), (0, 1, 0), (0, 0, 1)))
        assert ident["axis"] is None and ident["angle"] == 0


def test_bad_input_is_refused_with_codes():
    with pytest.raises(EOError) as e:
        cv.convert("colmap", "wolf-opk", ["1", "1", "0", "0"], ["0", "0", "0"])
    assert e.value.code == "not-rotation"
    with pytest.raises(EOError) as e:
        cv.convert("nosuch", "wolf-opk", ["1", "1", "0"], ["0", "0", "0"])
    assert e.value.code == "unknown-convention"
    with pytest.raises(EOError) as e:
        cv.convert("wolf-opk", "colmap", ["1", "1"], ["0", "0", "0"])
    assert e.value.code == "usage"


def test_cli_convert_json_and_explain(capsys):
    from eo_reference.cli import main

    assert main(["convert", "--from", "pix4d-opk", "--to", "colmap", "--rotation", "1", "-2", "30",
                 "--position", "10", "20", "30", "--json", "--explain"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["pose"]["quaternion_order"] == "hamilton-wxyz" and len(out["chain"]) == 6
    assert main(["convert", "--from", "pix4d-opk", "--to", "colmap", "--rotation", "1", "x", "30",
                 "--position", "10", "20", "30"]) == 2


def test_rounded_matrix_gives_both_polar_and_naive_angles_labelled(capsys):
    from eo_reference.cli import main

    # wolf-opk matrix of (2°, −1.5°, 100°), rounded to 4 decimals, as printed test suites give it
    with working_precision(30):
        from eo_reference import rotation
        M = rotation.matrix_from_angles("wolf-opk", [mpmath.radians(v) for v in (2, -1.5, 100)])
        rounded = [mpmath.nstr(mpmath.mpf(round(float(v), 4)), 6) for row in M for v in row]
    assert main(["rotation", "--convention", "wolf-opk", "--matrix", *rounded, "--tolerance", "1e-3", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert "polar" in out["method"] and "per-element" in out["naive_method"]
    assert float(out["orthogonality_defect"]) > 1e-6
    # the naive φ is asin of M31 as given (Wolf: m31 = sin φ), computed here directly
    naive_phi = float(mpmath.degrees(mpmath.asin(mpmath.mpf(rounded[6]))))
    assert abs(float(out["naive"]["phi"]["deg"]) - naive_phi) < 1e-12
    polar_phi = float(out["angles"]["phi"]["deg"])
    assert 1e-6 < abs(polar_phi - naive_phi) < 1e-2


def test_cli_lists_the_profiles(capsys):
    from eo_reference.cli import main

    assert main(["conventions", "profiles", "--json"]) == 0
    names = {p["name"] for p in json.loads(capsys.readouterr().out)}
    assert REQUIRED_NAMES <= names


def test_cli_audit_numeric_matrix_names_the_composition(capsys):
    from eo_reference.cli import main

    with working_precision(30):
        from eo_reference import rotation
        M = rotation.matrix_from_angles("pix4d-opk", [mpmath.radians(v) for v in (10, -20, 35)])
        entries = [mpmath.nstr(v, 25) for row in M for v in row]
    assert main(["audit", "--matrix", *entries, "--angle-values", "10", "-20", "35", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    spellings = [x for e in out["explanations"] for x in [e, *e["same_matrix"]]]     # one entry per distinct matrix
    assert any(e["convention"] == "pix4d-opk" and e["changes"] == 0 for e in spellings)


def test_convert_to_a_gon_profile_gives_gon_beside_degrees(capsys):
    """Regression (review finding 6): `convert --to patb-opk` (a gon profile) printed only degrees, so a
    PATB file written from it got degrees where PATB wants gon.  The target's own unit is now given,
    labelled, beside the degrees; checked against gon = deg × 400/360 computed here from the inputs."""
    from eo_reference.cli import main

    args = ["convert", "--from", "wolf-opk", "--to", "patb-opk", "--rotation", "12.5", "-7.25", "131",
            "--position", "1200.5", "-340.25", "812"]
    assert main(args + ["--json"]) == 0
    pose = json.loads(capsys.readouterr().out)["pose"]
    assert pose["unit"] == "gon"
    # patb-opk is pix4d-opk's matrix (= wolf-opk's here) in gon: the same angles, times 400/360
    for got, deg in zip(pose["solutions_in_unit"][0], ("12.5", "-7.25", "131")):
        assert abs(Fraction(got) - Fraction(deg) * Fraction(400, 360)) < Fraction(1, 10**40)     # exact, not at 15 digits
    assert pose["solutions"][0][0]["deg"].startswith("12.5000")          # the degrees are still there
    assert main(args) == 0
    text = capsys.readouterr().out
    assert "solution (gon, the profile's unit): omega = 13.8888" in text and " gon," in text
    assert "(degrees): omega = 12.5000" in text and "°" in text


def test_convert_to_a_degree_profile_names_its_unit_and_prints_degrees_only(capsys):
    from eo_reference.cli import main

    assert main(["convert", "--from", "patb-opk", "--to", "wolf-opk", "--rotation", "100", "0", "0",
                 "--position", "0", "0", "0", "--json"]) == 0
    pose = json.loads(capsys.readouterr().out)["pose"]
    assert pose["unit"] == "deg" and pose["solutions_in_unit"][0][0] == pose["solutions"][0][0]["deg"]
    assert pose["solutions"][0][0]["deg"].startswith("90.000")        # 100 gon read as gon: 90°
    assert main(["convert", "--from", "patb-opk", "--to", "wolf-opk", "--rotation", "100", "0", "0",
                 "--position", "0", "0", "0"]) == 0
    assert "gon" not in capsys.readouterr().out


def test_gon_angles_never_fail_where_the_degrees_were_certified():
    """×10/9 can move the two precisions' disagreement into the next decade (9.5e-31 → 1.06e-30) while the value stays
    in its own: the gon value then publishes one digit fewer than the degrees, it does not raise `uncertified`."""
    from eo_reference import convert
    from eo_reference.precision import MIN_CERTIFIED_DIGITS, certify_leaf, working_precision

    with working_precision(140):
        high = mpmath.mpf(5) + mpmath.mpf(1) / 7
        low = high + mpmath.mpf("9.5e-31")
        deg = certify_leaf(low, high, 50, "angle")
    assert deg.digits == MIN_CERTIFIED_DIGITS
    gon = convert._in_unit({"deg": deg, "rad": deg}, "gon", 50)
    assert gon.digits == MIN_CERTIFIED_DIGITS - 1
    assert abs(Fraction(gon.text) - Fraction(deg.text) * Fraction(10, 9)) < Fraction(1, 10**27)
