"""Interval enclosures: every published closed-form value lies within the enclosure (an independent proof)."""

from __future__ import annotations

from fractions import Fraction

import pytest
from hypothesis import given, strategies as st

from eo_reference import enclosure, paper, rotation, tacheometer
from eo_reference.angles import ExactAngle
from eo_reference.output import render
from eo_reference.precision import certify, to_mpf

angles = st.lists(st.integers(-180_000_000, 180_000_000), min_size=3, max_size=3)


@pytest.mark.parametrize("name", sorted(rotation.REGISTRY))
@given(angles)
def test_published_rotation_matrix_lies_in_its_enclosure(name, milli):
    exact = [ExactAngle(Fraction(m, 10**6)) for m in milli]
    published = render(certify(lambda: [list(r) for r in rotation.matrix_from_angles(name, [a.radians() for a in exact])], 30))
    box = enclosure.rotation_matrix(name, exact)
    for i in range(3):
        for j in range(3):
            assert enclosure.contains(box[i][j], published[i][j]), (name, i, j)
            lo, hi = enclosure.endpoints(box[i][j])
            assert hi - lo < Fraction(1, 10**100)


def test_camera_centre_of_image_357_lies_in_its_enclosure():
    case = paper.case_357()
    published = render(certify(lambda: tacheometer.solve(case), 50))["camera_centre"]
    box = enclosure.camera_offset(case.horizontal_angle, (case.zenith_place, case.zenith_distance), case.camera_offset)
    for k, b in zip("XYZ", box):
        assert enclosure.contains(b, published[k])


@given(st.integers(-5000, 5000), st.integers(-5000, 5000), st.integers(-180000, 180000),
       st.integers(-600, 600), st.integers(-600, 600))
def test_published_image_coordinates_lie_in_their_enclosure(a, b, k, dx, dy):
    from eo_reference._generated import collinearity as C
    ang = [ExactAngle(Fraction(v, 1000)) for v in (a, b, k)]
    pos, f, x0, y0 = [Fraction(10), Fraction(-20), Fraction(1500)], Fraction("153.24"), Fraction(1, 100), Fraction(-2, 100)
    P = [Fraction(10 + dx), Fraction(-20 + dy), Fraction(35)]
    published = render(certify(lambda: list(C.image_from_object_lecture_first_system(
        *(to_mpf(q) for q in pos), *(e.radians() for e in ang), to_mpf(f), to_mpf(x0), to_mpf(y0),
        *(to_mpf(q) for q in P))), 30))
    box = enclosure.image_from_object("lecture-first-system", pos, ang, f, x0, y0, P)
    assert all(enclosure.contains(bx, p) for bx, p in zip(box, published))
