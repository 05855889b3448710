"""Rotation conventions: matrices by an independent construction, angles back, gimbal lock, CLI."""

from __future__ import annotations

import json

import mpmath
import pytest
from hypothesis import assume, given, strategies as st
from mpmath import mp

from eo_reference import rotation
from eo_reference.errors import EOError
from eo_reference.precision import working_precision

from .conftest import run_cli

TOL = mpmath.mpf(10) ** -45


def axis_rotation(axis: str, t):
    """Written out here, independently of derivations/: the right-handed active rotation about an axis."""
    c, s = mpmath.cos(t), mpmath.sin(t)
    if axis == "x":
        return mpmath.matrix([[1, 0, 0], [0, c, -s], [0, s, c]])
    if axis == "y":
        return mpmath.matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    return mpmath.matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def independent(name: str, a, b, c):
    conv = rotation.REGISTRY[name]
    angles = [sg * t for sg, t in zip(conv["signs"], (a, b, c))]
    R = [axis_rotation(ax, t) for ax, t in zip(conv["axes"], angles)]
    M = R[0] * R[1] * R[2] if conv["frame"] == "rotating" else R[2] * R[1] * R[0]
    return M.T if conv["transpose"] else M


def maxdiff(A, B):
    return max(abs(A[i][j] - B[i, j]) for i in range(3) for j in range(3))


angle = st.integers(-179_999, 180_000).map(lambda k: mpmath.mpf(k) / 1000 * mp.pi / 180)


@pytest.mark.parametrize("name", sorted(rotation.REGISTRY))
@given(angle, angle, angle)
def test_matrix_equals_an_independent_composition(name, a, b, c):
    with working_precision(50):
        a, b, c = +a, +b, +c
        assert maxdiff(rotation.matrix_from_angles(name, [a, b, c]), independent(name, a, b, c)) < TOL


def test_lecture_matrix_equals_the_printed_direction_cosines():
    """lecture Q2 a1…c3, typed here from the seed, against the generated lecture-first-system."""
    with working_precision(50):
        al, om, ka = mpmath.mpf("0.3"), mpmath.mpf("-0.2"), mpmath.mpf("1.1")
        ca, sa, cw, sw, ck, sk = (mpmath.cos(al), mpmath.sin(al), mpmath.cos(om), mpmath.sin(om),
                                  mpmath.cos(ka), mpmath.sin(ka))
        printed = [[ca * ck + sa * sw * sk, -ca * sk + sa * sw * ck, sa * cw],
                   [cw * sk, cw * ck, -sw],
                   [-sa * ck + ca * sw * sk, sa * sk + ca * sw * ck, ca * cw]]
        A = rotation.matrix_from_angles("lecture-first-system", [al, om, ka])
        assert max(abs(A[i][j] - printed[i][j]) for i in range(3) for j in range(3)) < TOL
        # and the lecture's Q9 angle formulas read them back
        assert abs(mpmath.atan2(A[0][2], A[2][2]) - al) < TOL
        assert abs(mpmath.asin(-A[1][2]) - om) < TOL
        assert abs(mpmath.atan2(A[1][0], A[1][1]) - ka) < TOL


def test_wolf_opk_matches_the_textbook_m11_m33():
    """Wolf & Dewitt's m11 = cos φ cos κ, m12 = sin ω sin φ cos κ + cos ω sin κ, m33 = cos ω cos φ (image ← object)."""
    with working_precision(50):
        w, p, k = mpmath.mpf("0.1"), mpmath.mpf("0.2"), mpmath.mpf("0.3")
        M = rotation.matrix_from_angles("wolf-opk", [w, p, k])
        c, s = mpmath.cos, mpmath.sin
        assert abs(M[0][0] - c(p) * c(k)) < TOL
        assert abs(M[0][1] - (s(w) * s(p) * c(k) + c(w) * s(k))) < TOL
        assert abs(M[2][2] - c(w) * c(p)) < TOL
        assert abs(M[2][0] - s(p)) < TOL


def _wrap_diff(a, b):
    d = (a - b) % (2 * mp.pi)
    return min(d, 2 * mp.pi - d)


@pytest.mark.parametrize("name", sorted(rotation.REGISTRY))
@given(angle, angle, angle)
def test_angles_from_matrix_finds_the_angles(name, a, b, c):
    with working_precision(50):
        a, b, c = +a, +b, +c
        M = rotation.matrix_from_angles(name, [a, b, c])
        proper = rotation.REGISTRY[name]["extraction"]["proper"]
        g = abs(mpmath.sin(b)) if proper else abs(mpmath.cos(b))
        assume(g > mpmath.mpf("1e-6"))
        sol = rotation.angles_from_matrix(name, M)
        assert sol.gimbal_lock is None and len(sol.solutions) == 2
        for s in sol.solutions:   # every solution reproduces the matrix
            assert maxdiff(rotation.matrix_from_angles(name, s), mpmath.matrix(M)) < mpmath.mpf(10) ** -40
        assert any(max(_wrap_diff(x, y) for x, y in zip(s, (a, b, c))) < mpmath.mpf(10) ** -40 for s in sol.solutions)


@pytest.mark.parametrize("name", sorted(rotation.REGISTRY))
@pytest.mark.parametrize("pole", [0, 1])
def test_gimbal_lock_is_reported_with_the_determined_combination(name, pole):
    with working_precision(50):
        proper = rotation.REGISTRY[name]["extraction"]["proper"]
        b = (0 if pole == 0 else mp.pi) if proper else (mp.pi / 2 if pole == 0 else -mp.pi / 2)
        a, c = mpmath.mpf("0.7"), mpmath.mpf("-0.4")
        M = rotation.matrix_from_angles(name, [a, mpmath.mpf(b), c])
        sol = rotation.angles_from_matrix(name, M)
        assert sol.gimbal_lock is not None and len(sol.solutions) == 1
        assert maxdiff(rotation.matrix_from_angles(name, sol.solutions[0]), mpmath.matrix(M)) < mpmath.mpf(10) ** -40
        sign = 1 if "+" in sol.gimbal_lock else -1
        assert _wrap_diff(sol.solutions[0][0], a + sign * c) < mpmath.mpf(10) ** -40


def test_transforms3d_agrees_on_every_euler_sequence():
    import transforms3d.euler as t3d   # a test dependency (the test extra): this cross-check never skips
    import numpy as np
    with working_precision(30):
        for name in rotation.REGISTRY:
            if name in ("lecture-first-system", "wolf-opk", "photo-theodolite"):
                continue
            ours = rotation.matrix_from_angles(name, [mpmath.mpf("0.1"), mpmath.mpf("-0.7"), mpmath.mpf("2.1")])
            theirs = t3d.euler2mat(0.1, -0.7, 2.1, name)
            assert np.allclose(np.array([[float(v) for v in row] for row in ours]), theirs, atol=1e-14), name


def test_nearest_rotation_refuses_non_rotations():
    with working_precision(30):
        with pytest.raises(EOError) as e:
            rotation.nearest_rotation([[1, 0, 0], [0, 1, 0], [0, 0, -1]], mpmath.mpf("1e-9"))
        assert e.value.code == "not-rotation"
        with pytest.raises(EOError) as e:
            rotation.nearest_rotation([[1, "0.01", 0], [0, 1, 0], [0, 0, 1]], mpmath.mpf("1e-9"))
        assert e.value.code == "not-rotation"


def test_cli_angles_to_matrix_and_back():
    r = run_cli("rotation", "--convention", "lecture-first-system", "--angles", "10", "-20", "30", "--json")
    d = json.loads(r.stdout)
    assert set(d) >= {"convention", "angles", "matrix"} and set(d["angles"]) == {"alpha", "omega", "kappa"}
    entries = [v for row in d["matrix"] for v in row]
    back = json.loads(run_cli("rotation", "--convention", "lecture-first-system", "--matrix", *entries, "--json").stdout)
    assert back["angles"]["omega"]["deg"].startswith("-20.0000000000000000000000000000")
    assert len(back["solutions"]) == 2


def test_cli_dms_with_leading_minus_is_an_angle_not_an_option():
    r = run_cli("rotation", "--convention", "photo-theodolite", "--angles", "342°41'46.16\"", "-16°38'31.8\"",
                "0 13 59.7", "--unit", "dms", "--json")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["angles"]["omega"]["dms"].startswith("-16°38'31.8")


@pytest.mark.parametrize("args,code", [
    (["--convention", "nope", "--angles", "1", "2", "3"], "unknown-convention"),
    (["--convention", "rzyx", "--angles", "1", "2"], "usage"),
    (["--convention", "rzyx", "--matrix", "1", "0", "0", "0", "1", "0", "0", "0", "-1"], "not-rotation"),
    (["--convention", "rzyx", "--matrix", "1", "0", "0", "0", "1", "0", "0", "0"], "usage"),
    (["--convention", "rzyx", "--angles", "1", "x", "3"], "number-syntax"),   # deg is a decimal, not DMS
])
def test_cli_rotation_errors(args, code):
    r = run_cli("rotation", *args)
    assert r.returncode == 2 and r.stderr.startswith(f"error: {code}: "), r.stderr


def test_identify_names_the_convention_of_foreign_pairs(tmp_path):
    """Pairs made here by hand composition (as another program would) for szyx; identify must name it."""
    pairs = []
    with working_precision(40):
        for a, b, c in ((10, 20, 30), (-50, 5, 170), (120, -80, -10)):
            r = [mpmath.mpf(v) * mp.pi / 180 for v in (a, b, c)]
            M = axis_rotation("x", r[2]) * axis_rotation("y", r[1]) * axis_rotation("z", r[0])
            pairs.append({"angles": [str(a), str(b), str(c)],
                          "matrix": [[mpmath.nstr(M[i, j], 20) for j in range(3)] for i in range(3)]})
    path = tmp_path / "pairs.json"
    path.write_text(json.dumps({"unit": "deg", "tolerance": "1e-15", "pairs": pairs}), encoding="utf-8")
    r = run_cli("conventions", "identify", "--input", str(path), "--json")
    assert r.returncode == 0, r.stderr
    matches = {(m["convention"], m["variant"]) for m in json.loads(r.stdout)["matches"]}
    assert matches == {("szyx", "as published")}


def test_conventions_list_has_the_required_names():
    d = json.loads(run_cli("conventions", "--json").stdout)
    names = {c["name"] for c in d}
    assert {"lecture-first-system", "wolf-opk", "photo-theodolite"} <= names and len(names) == 27


def test_wrap_in_range_is_the_formula():
    """rotation._wrap returns an angle of [−3, 3] unchanged: the reduction formula gives it bit for bit there."""
    import random

    def formula(a):
        two_pi = 2 * mp.pi
        r = a - two_pi * mpmath.floor((a + mp.pi) / two_pi)
        if r <= -mp.pi + mpmath.mpf(10) ** (-(mp.dps // 2)):
            r += two_pi
        return r
    rng = random.Random(3)
    for dps in (15, 30, 60, 120):
        with mp.workdps(dps):
            for _ in range(400):
                a = mpmath.mpf(rng.uniform(-3, 3)) + mpmath.mpf(rng.random()) * mpmath.mpf(10) ** -rng.randint(0, dps)
                a = max(min(a, mpmath.mpf(3)), mpmath.mpf(-3))
                assert rotation._wrap(a) == formula(a)
            for a in (mpmath.mpf(3), mpmath.mpf(-3), mpmath.mpf(0), mpmath.mpf(10) ** -dps):
                assert rotation._wrap(a) == formula(a)
            for a in (mp.pi, -mp.pi, mpmath.mpf(4), mpmath.mpf(-7)):      # outside: the formula itself
                assert -mp.pi < rotation._wrap(a) <= mp.pi
