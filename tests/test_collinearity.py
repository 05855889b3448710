"""Collinearity and its Jacobians, per camera convention, against independent routes."""

from __future__ import annotations

import mpmath
import pytest
from hypothesis import given, strategies as st
from mpmath import mp

from eo_reference._generated import collinearity as C
from eo_reference import rotation
from eo_reference.precision import working_precision

CAMERAS = C.CAMERA_CONVENTIONS


def fn(kind, name):
    return getattr(C, f"{kind}_{name.replace('-', '_')}")


@st.composite
def poses(draw, name):
    """A pose and an object point in front of the camera (aerial: below S; terrestrial: ahead)."""
    r = lambda lo, hi: mpmath.mpf(draw(st.integers(lo, hi)))  # noqa: E731
    if name == "photo-theodolite":
        ang = [r(-180000, 180000) / 1000, r(-60000, 60000) / 1000, r(-10000, 10000) / 1000]
        S = [r(-5000, 5000) / 1000, r(-5000, 5000) / 1000, r(0, 3000) / 1000]
        # a point about 20 m along the optical axis, offset sideways
        R = rotation.matrix_from_angles(name, [a * mp.pi / 180 for a in ang])
        d = [R[i][1] for i in range(3)]
        off = [r(-5000, 5000) / 1000 * R[i][0] + r(-5000, 5000) / 1000 * R[i][2] for i in range(3)]
        P = [S[i] + 20 * d[i] + off[i] for i in range(3)]
        f = mpmath.mpf(21)
    else:
        ang = [r(-5000, 5000) / 1000, r(-5000, 5000) / 1000, r(-180000, 180000) / 1000]
        S = [r(-1000, 1000), r(-1000, 1000), r(1200, 2000)]
        P = [S[0] + r(-600, 600), S[1] + r(-600, 600), r(0, 200)]
        f = mpmath.mpf("153.24")
    return [a * mp.pi / 180 for a in ang], S, P, f


def args(ang, S, P, f):
    """Collinearity arguments; the principal point is made at the working precision of the caller."""
    return (*S, *ang, f, mpmath.mpf("0.02"), mpmath.mpf("-0.03"), *P)


@pytest.mark.parametrize("name", CAMERAS)
@given(data=st.data())
def test_jacobian_equals_numerical_differentiation_at_60_digits(name, data):
    with working_precision(60):
        ang, S, P, f = data.draw(poses(name))
        a = list(args(ang, S, P, f))
        J = fn("image_D_params", name)(*a)
        forward = fn("image_from_object", name)
        for k in range(12):
            for r in range(2):
                def g(t, k=k, r=r):
                    b = list(a)
                    b[k] = t
                    return forward(*b)[r]
                numeric = mpmath.diff(g, a[k])
                assert abs(J[r][k] - numeric) <= mpmath.mpf(10) ** -40 * max(1, abs(numeric)), (name, r, k)


@pytest.mark.parametrize("name", CAMERAS)
@given(data=st.data())
def test_image_to_object_on_the_plane_returns_the_point(name, data):
    with working_precision(50):
        ang, S, P, f = data.draw(poses(name))
        x, y = fn("image_from_object", name)(*args(ang, S, P, f))
        k = rotation.REGISTRY[name]["camera"]["plane_axis"]
        back = fn("object_from_image", name)(*S, *ang, f, mpmath.mpf("0.02"), mpmath.mpf("-0.03"), x, y, P[k])
        assert max(abs(a - b) for a, b in zip(back, P)) < mpmath.mpf(10) ** -40


@given(data=st.data())
def test_lecture_forward_by_the_textbook_formula_with_minus_f(data):
    """x − x0 = −f(a1ΔX + b1ΔY + c1ΔZ)/(a3ΔX + b3ΔY + c3ΔZ), written here from A's direction cosines."""
    with working_precision(50):
        ang, S, P, f = data.draw(poses("lecture-first-system"))
        A = rotation.matrix_from_angles("lecture-first-system", ang)
        d = [P[i] - S[i] for i in range(3)]
        den = sum(A[i][2] * d[i] for i in range(3))
        x = mpmath.mpf("0.02") - f * sum(A[i][0] * d[i] for i in range(3)) / den
        y = mpmath.mpf("-0.03") - f * sum(A[i][1] * d[i] for i in range(3)) / den
        gx, gy = fn("image_from_object", "lecture-first-system")(*args(ang, S, P, f))
        assert abs(gx - x) < mpmath.mpf(10) ** -40 and abs(gy - y) < mpmath.mpf(10) ** -40


def test_the_same_physical_pose_in_two_conventions_gives_the_same_image():
    """wolf-opk's M is the transpose of an object ← image rotation: feed it the lecture's matrix via its angles."""
    with working_precision(50):
        ang = [mpmath.mpf("0.03"), mpmath.mpf("-0.02"), mpmath.mpf("1.2")]
        A = rotation.matrix_from_angles("lecture-first-system", ang)          # object ← image
        Mt = [[A[j][i] for j in range(3)] for i in range(3)]                  # image ← object
        wolf = rotation.angles_from_matrix("wolf-opk", Mt).solutions[0]
        S, P, f = [10, 20, 1500], [300, -200, 50], mpmath.mpf(150)
        a = fn("image_from_object", "lecture-first-system")(*args(ang, S, P, f))
        b = fn("image_from_object", "wolf-opk")(*args(list(wolf), S, P, f))
        assert max(abs(u - v) for u, v in zip(a, b)) < mpmath.mpf(10) ** -40


def test_horizontal_image_of_an_untilted_image_is_itself():
    with working_precision(40):
        for name in CAMERAS:
            x, y = fn("horizontal_from_tilted", name)(0, 0, 0, mpmath.mpf(21), mpmath.mpf("1.5"), mpmath.mpf("-2.5"))
            assert abs(x - mpmath.mpf("1.5")) < mpmath.mpf(10) ** -35 and abs(y + mpmath.mpf("2.5")) < mpmath.mpf(10) ** -35
