"""Stacked structure matrices equal the wrench systems' grasp maps pose by pose."""
from __future__ import annotations

import numpy as np

from graspcli.cables.structure import structure_matrices
from graspcli.geometry.se3 import planar_rotation, rpy_matrix
from graspcli.wrench.cables import cable_system


def test_spatial_and_planar_columns_match_cable_system():
    rng = np.random.default_rng(11)
    for d in (2, 3):
        anchors = rng.uniform(-2, 2, (7, d))
        att = rng.uniform(-0.2, 0.2, (7, d))
        com = rng.uniform(-0.05, 0.05, d)
        pos = rng.uniform(-0.5, 0.5, (5, d))
        R = np.array([planar_rotation(a) for a in rng.uniform(-1, 1, 5)] if d == 2
                     else [rpy_matrix(r) for r in rng.uniform(-1, 1, (5, 3))])
        A, slack = structure_matrices(anchors, att, pos, R, com)
        assert not slack.any()
        for n in range(5):
            G = cable_system(anchors, att, pos[n], R[n], np.zeros(3 if d == 2 else 6), com).grasp_map
            np.testing.assert_allclose(A[n], G, atol=1e-14)


def test_a_zero_length_cable_marks_its_pose():
    anchors = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])
    att = np.zeros((2, 3))
    A, slack = structure_matrices(anchors, att, np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 0.5]]), np.repeat(np.eye(3)[None], 2, 0), np.zeros(3))
    assert slack.tolist() == [True, False]
    assert np.all(A[0, :, 0] == 0.0)
