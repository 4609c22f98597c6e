"""Geometric measures on contact positions and normals."""
from __future__ import annotations

import numpy as np
import pytest
from quality_cases import cube4, equator, planar_antipodal

from graspcli.contact.models import Contact
from graspcli.quality import geometric as geo
from graspcli.wrench.system import WrenchSystem


def test_equator():
    for n in (3, 4, 6):
        s = equator(n, radius=0.04)
        # regular n-gon of circumradius r: area ½ n r² sin(2π/n)
        assert geo.contact_area(s) == pytest.approx(0.5 * n * 0.04**2 * np.sin(2 * np.pi / n), rel=1e-12)
        assert geo.centroid_distance(s) == pytest.approx(0.0, abs=1e-15)
        assert geo.max_normal_angle(s) == pytest.approx(0.0, abs=1e-7)


def test_triangle_and_offsets():
    P = np.array([[0.0, 0, 0], [0.03, 0, 0], [0, 0.04, 0]])
    cs = [Contact(p, np.array([0, 0, 1.0])) for p in P]
    s = WrenchSystem(cs, np.zeros(6), np.array([0.0, 0.0, 0.01]), 0.05)
    assert geo.contact_area(s) == pytest.approx(0.5 * 0.03 * 0.04, rel=1e-12)
    c = P.mean(axis=0)
    assert geo.centroid_distance(s) == pytest.approx(np.linalg.norm(c - [0, 0, 0.01]), rel=1e-12)
    # every normal is perpendicular to the in-plane line to the centroid
    assert geo.max_normal_angle(s) == pytest.approx(np.pi / 2, rel=1e-12)


def test_cube_and_planar():
    s = cube4()
    # contacts at heights ±0.01: the angle to the centroid is atan(0.01/0.03)
    assert geo.max_normal_angle(s) == pytest.approx(np.arctan(0.01 / 0.03), rel=1e-12)
    assert geo.contact_area(s) == pytest.approx(0.0018, rel=1e-9)
    p = planar_antipodal(0.5)
    assert geo.contact_area(p) == 0.0  # two contacts span no polygon
    assert geo.max_normal_angle(p) == pytest.approx(0.0, abs=1e-15)
