"""Grasp maps: the MLS soft-finger box, planar maps, rigid motions, finite differences."""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.contact import Contact
from graspcli.wrench import WrenchSystem
from graspcli.wrench.system import skew

from conftest import random_rotation, sphere_grasp


def test_mls_soft_box_grasp_map_with_the_books_frames():
    """MLS §5.2 example: two soft fingers on a box, contact frames as in the book."""
    r = 0.05
    R1 = np.array([[0, 1, 0], [0, 0, 1], [1, 0, 0]], dtype=float)
    R2 = np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0]], dtype=float)
    c1 = Contact([0, -r, 0], R1[:, 2], "soft", 0.6, 0.01, frame=R1)
    c2 = Contact([0, r, 0], R2[:, 2], "soft", 0.6, 0.01, frame=R2)
    G = WrenchSystem((c1, c2), np.zeros(6), np.zeros(3), r).grasp_map
    book = np.array([
        [0, 1, 0, 0, 1, 0, 0, 0],
        [0, 0, 1, 0, 0, 0, -1, 0],
        [1, 0, 0, 0, 0, 1, 0, 0],
        [-r, 0, 0, 0, 0, r, 0, 0],
        [0, 0, 0, 1, 0, 0, 0, -1],
        [0, r, 0, 0, -r, 0, 0, 0],
    ])
    np.testing.assert_allclose(G, book, atol=1e-15)


def test_default_frame_of_the_first_box_contact_is_the_books():
    c = Contact([0, -0.05, 0], [0, 1, 0], "soft", 0.6, 0.01)
    np.testing.assert_allclose(c.frame, [[0, 1, 0], [0, 0, 1], [1, 0, 0]])


def test_grasp_map_is_the_adjoint_transpose(rng):
    """G_i = Ad^T_{g_oc^{-1}} B_i: wrench of x_i at the contact moved to the reference point."""
    for _ in range(20):
        s = sphere_grasp(rng, 3, "soft")
        c0 = rng.normal(size=3) * 0.01
        s = WrenchSystem(s.contacts, np.zeros(6), c0, 0.05)
        for c, Gi in zip(s.contacts, np.hsplit(s.grasp_map, np.cumsum([cc.dim for cc in s.contacts])[:-1])):
            R, p = c.frame, c.position - c0
            Ad_T = np.block([[R, np.zeros((3, 3))], [skew(p) @ R, R]])
            B = np.zeros((6, 4))
            B[0, 0] = B[1, 1] = B[2, 2] = B[5, 3] = 1.0
            np.testing.assert_allclose(Gi, Ad_T @ B, atol=1e-14)


def test_planar_grasp_map():
    c = Contact([0.1, 0.0], [-1.0, 0.0], "point", 0.5)
    G = WrenchSystem((c,), np.zeros(3), np.zeros(2), 0.1).grasp_map
    # x = [ft, fn]; t = ẑ × n = (0, -1); f = ft·t + fn·n; τ = x fy − y fx
    np.testing.assert_allclose(G, [[0, -1], [-1, 0], [-0.1, 0]], atol=1e-15)


def test_rigid_motion_transforms_wrenches_covariantly(rng):
    for _ in range(10):
        s = sphere_grasp(rng, 4, "point")
        R, t = random_rotation(rng), rng.normal(size=3)
        s2 = s.moved(R, t)
        x = rng.normal(size=s.m)
        w, w2 = s.wrench(x), s2.wrench(x)
        np.testing.assert_allclose(w2[:3], R @ w[:3], atol=1e-12)
        np.testing.assert_allclose(w2[3:], R @ w[3:], atol=1e-12)


def test_torque_reference_point_shift(rng):
    """Moving the reference point by d adds −d × f to the torque (finite difference of c)."""
    s = sphere_grasp(rng, 3, "point")
    x = rng.normal(size=s.m)
    d = rng.normal(size=3) * 1e-3
    s2 = WrenchSystem(s.contacts, s.external_wrench, s.reference_point + d, s.torque_length)
    w, w2 = s.wrench(x), s2.wrench(x)
    np.testing.assert_allclose(w2[3:] - w[3:], -np.cross(d, w[:3]), atol=1e-14)


def test_shapes_and_validation():
    with pytest.raises(ValueError, match="mixes planar"):
        WrenchSystem((Contact([0, 0], [0, 1]), Contact([0, 0, 0], [0, 0, 1])), np.zeros(3), np.zeros(2))
    with pytest.raises(ValueError, match="torque_length"):
        WrenchSystem((Contact([0, 0, 0], [0, 0, 1]),), np.zeros(6), np.zeros(3), 0.0)
    with pytest.raises(ValueError, match="planar meaning"):
        Contact([0, 0], [0, 1], "soft", 0.5, 0.01)


def test_planar_contacts_survive_rigid_motions():
    th = 0.7
    R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    c = Contact([0.1, 0.0], [-1.0, 0.0], "point", 0.5)
    m = c.moved(R, [0.2, -0.1])
    np.testing.assert_allclose(m.normal, R @ c.normal)
    np.testing.assert_allclose(m.frame, R @ c.frame)
