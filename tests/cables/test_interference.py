"""Cable interference: segment distances against dense sampling and known cases; fcl collisions."""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.cables.interference import Body, cable_body_hits, cable_cable_clearance, cable_pairs, segment_distances


def sampled_distance(p0, p1, q0, q1, n=2001):
    s = np.linspace(0.0, 1.0, n)
    X = p0 + s[:, None] * (p1 - p0)
    Y = q0 + s[:, None] * (q1 - q0)
    # the closest point on segment q of each sampled point of p, in closed form per point
    v = q1 - q0
    t = np.clip(((X - q0) @ v) / max(v @ v, 1e-300), 0.0, 1.0)
    return float(np.min(np.linalg.norm(X - (q0 + t[:, None] * v), axis=1))), Y


@pytest.mark.parametrize("d", [2, 3])
def test_segment_distance_matches_dense_sampling(d):
    rng = np.random.default_rng(d)
    P = rng.normal(size=(300, 4, d))
    dist = segment_distances(P[:, 0], P[:, 1], P[:, 2], P[:, 3])
    for k in range(300):
        ref, _ = sampled_distance(*P[k])
        # the sampled minimum is an upper bound within the sampling step
        assert dist[k] <= ref + 1e-12
        assert ref - dist[k] <= np.linalg.norm(P[k, 1] - P[k, 0]) / 2000 + 1e-12


def test_segment_distance_known_cases():
    z = np.zeros(3)
    ex, ey, ez = np.eye(3)
    # skew lines at unit height, closest points interior
    assert segment_distances(-ex, ex, ez - ey, ez + ey) == pytest.approx(1.0)
    # parallel overlapping and parallel disjoint
    assert segment_distances(z, ex, ey, ey + 2 * ex) == pytest.approx(1.0)
    assert segment_distances(z, ex, 3 * ex + ey, 4 * ex + ey) == pytest.approx(np.hypot(2.0, 1.0))
    # crossing segments, and a degenerate (point) segment
    assert segment_distances(-ex, ex, -ey, ey) == pytest.approx(0.0, abs=1e-15)
    assert segment_distances(z, z, 2 * ey, 2 * ey + ex) == pytest.approx(2.0)
    # end point to interior
    assert segment_distances(z, ex, 2 * ex - ey, 2 * ex + ey) == pytest.approx(1.0)


def test_pairs_sharing_an_anchor_or_attachment_are_not_tested():
    anchors = np.array([[0, 0, 2], [0, 0, 2], [1, 0, 2]], dtype=float)
    att = np.array([[0, 0, 0], [0.1, 0, 0], [0.1, 0, 0]])
    # 0 and 1 share an anchor, 1 and 2 an attachment point: only (0, 2) is tested
    assert cable_pairs(anchors, att).tolist() == [[0, 2]]


def test_clearance_is_distance_minus_diameter():
    for gap, diameter in ((0.005, 0.01), (0.05, 0.01), (0.02, 0.0)):
        # two crossing cables in the planes y = gap and y = 0: their centre lines are gap apart
        anchors = np.array([[-1.0, gap, 1.0], [1.0, 0.0, 1.0]])
        att = np.array([[[1.0, gap, -1.0], [-1.0, 0.0, -1.0]]])
        cc = cable_cable_clearance(anchors, att, cable_pairs(anchors, att[0]), diameter)
        assert cc.clearance[0] == pytest.approx(gap - diameter, rel=1e-12)
        assert cc.pair.tolist() == [[0, 1]]
    none = cable_cable_clearance(anchors, att, np.zeros((0, 2), dtype=int), 0.01)
    assert none.clearance.tolist() == [np.inf] and none.pair.tolist() == [[-1, -1]]


def test_cable_body_hits_against_a_box_obstacle_and_the_platform():
    import fcl

    anchors = np.array([[0.0, 0.0, 2.0], [2.0, 0.0, 0.1]])
    attach = np.array([[0.0, 0.0, 0.1], [0.1, 0.0, 0.0]])  # top centre and +x side of a 0.2 m cube platform
    positions = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    R_flip = np.diag([-1.0, -1.0, 1.0])  # turned half a turn about z: the +x side faces -x, its cable crosses the cube
    rotations = np.array([np.eye(3), R_flip])
    world = positions[:, None, :] + np.einsum("nij,kj->nki", rotations, attach)
    crate = Body(fcl.Box(0.2, 0.2, 0.2), np.eye(3), np.array([0.0, 0.0, 1.0]), "crate")  # on cable 0's path
    cube = Body(fcl.Box(0.2, 0.2, 0.2), np.eye(3), np.zeros(3), "platform")
    hits = cable_body_hits(anchors, world, positions, rotations, 0.01, [crate], cube, exit_length=1e-6)
    assert hits[:, 0, 0].tolist() == [True, True]     # cable 0 runs through the crate
    assert hits[:, 1, 0].tolist() == [False, False]
    assert hits[:, 0, 1].tolist() == [False, False]   # cable 0 leaves the top face upwards
    assert hits[:, 1, 1].tolist() == [False, True]    # turned, cable 1 runs back across the cube
    # a cable passing the crate 6 mm off its side meets it only with a diameter over 12 mm
    near = np.array([[[0.106, 0.0, 0.0]]])
    far_anchor = np.array([[0.106, 0.0, 2.0]])
    for diameter, expect in ((0.01, False), (0.014, True)):
        got = cable_body_hits(far_anchor, near, np.zeros((1, 3)), np.eye(3)[None], diameter, [crate])
        assert bool(got[0, 0, 0]) is expect
