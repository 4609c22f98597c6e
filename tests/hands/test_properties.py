"""MLS Table 5.4 grasp properties, with the textbook's two-SCARA-finger box (MLS §5.4)."""
from __future__ import annotations

import numpy as np
import pytest
import yaml

from graspcli import systems
from graspcli.hands.jacobian import hand_jacobian
from graspcli.hands.properties import canonical_basis, grasp_properties
from graspcli.spec import load_spec
from graspcli.systems.hand_grasp import place_hand
from graspcli.systems.contacts import wrench_system

from hand_helpers import SPECS, fd_point_motion
from quality_cases import random_rotation

B, R_HALF, L1, L2 = 0.12, 0.03, 0.05, 0.04  # MLS symbols b, r, l1, l2 for hands/mls-scara.yaml


@pytest.fixture(scope="module")
def scara():
    spec = load_spec(SPECS / "mls-scara-box.yaml")
    system = wrench_system(spec, spec.contacts)
    hg = place_hand(spec.hand_grasp, system)
    report = systems.run(spec, command="analyze").report
    return spec, system, hg, report


def test_scara_box_is_force_closure_but_not_manipulable(scara):
    _, system, _, report = scara
    g = report["grasps"][0]
    props = g["grasp_properties"]
    assert g["force_closure"] is True and g["certificate"]["verified"]
    assert props["force_closure"] is True
    m = props["manipulable"]
    assert m["value"] is False and m["rank_J_h"] == 6 and m["rank_G"] == 6
    # the evidence: rotating the box about the line of contacts (ω_y) needs a
    # fingertip rotation about each contact normal that no SCARA finger has
    v = np.array(m["unfollowable_twist"])
    assert np.allclose(v, [0, 0, 0, 0, 1, 0], atol=1e-9)
    Jh = np.array(props["hand_jacobian"]["matrix"])
    need = system.grasp_map.T @ v
    theta_dot, *_ = np.linalg.lstsq(Jh, need, rcond=None)
    assert np.linalg.norm(Jh @ theta_dot - need) == pytest.approx(np.linalg.norm(need), rel=1e-9)


def test_scara_grasp_map_and_hand_jacobian_are_the_textbook_matrices(scara):
    _, system, hg, _ = scara
    r = R_HALF
    G_mls_1 = np.array([[0, 1, 0, 0], [0, 0, 1, 0], [1, 0, 0, 0], [-r, 0, 0, 0], [0, 0, 0, 1], [0, r, 0, 0]])
    assert np.allclose(system.grasp_map[:, :4], G_mls_1, atol=1e-15)  # same contact frame as MLS for n = +y
    Jh = hand_jacobian(system, hg.jacobians)
    t1, t2, _, _ = hg.placements[0].theta
    c1, s1, c12, s12 = np.cos(t1), np.sin(t1), np.cos(t1 + t2), np.sin(t1 + t2)
    J11 = np.array([
        [0, 0, 0, 1],
        [-B + r, -B + r + L1 * c1, -B + r + L1 * c1 + L2 * c12, 0],
        [0, L1 * s1, L1 * s1 + L2 * s12, 0],
        [0, 0, 0, 0],
    ])
    assert np.allclose(Jh[:4, :4], J11, atol=1e-12)
    assert np.allclose(Jh[:4, 4:], 0) and np.allclose(Jh[4:, :4], 0)  # block diagonal


def test_scara_internal_forces_motions_and_structural_forces(scara):
    _, system, _, report = scara
    props = report["grasps"][0]["grasp_properties"]
    Jh = np.array(props["hand_jacobian"]["matrix"])
    f = props["internal_forces"]
    # squeezing, and opposite torsional moments: MLS's N(G) for two soft fingers
    assert f["dimension"] == 2 and f["interior"] and f["margin"] > 0
    assert np.allclose(np.array(f["basis"]), [[0, 0, 1, 0, 0, 0, 1, 0], [0, 0, 0, 1, 0, 0, 0, 1]], atol=1e-12)
    assert np.linalg.norm(system.grasp_map @ np.array(f["internal_force"])) < 1e-9
    mo = props["internal_motions"]
    N = np.array(mo["basis"]).T
    assert mo["dimension"] == 2 and np.abs(Jh @ N).max() < 1e-12
    # one self-motion per finger, of its three revolute joints only
    assert np.allclose(N[[3, 4, 5, 6, 7], 0], 0) and np.allclose(N[[0, 1, 2, 3, 7], 1], 0)
    s = props["structural_forces"]
    assert s["dimension"] == 1 and np.allclose(s["basis"][0], [0, 0, 0, 0, 1, 0])
    x = np.linalg.pinv(system.grasp_map) @ np.array(s["basis"][0])
    assert np.abs(Jh.T @ x).max() < 1e-12  # resisted by torsion alone: no joint torque


def test_hand_jacobian_is_the_fundamental_grasp_constraint(scara):
    """J_h θ̇ = W_iᵀ[v_c; ω] with v_c, ω of the finger's contact point by finite differences."""
    spec, system, hg, _ = scara
    Jh = hand_jacobian(system, hg.jacobians)
    R = spec.hand_grasp.object_pose[:3, :3]
    col = 0
    for pl in hg.placements:
        c = system.contacts[pl.contact]
        p_palm = R @ c.position + spec.hand_grasp.object_pose[:3, 3]
        V, W = fd_point_motion(pl.finger.chain, np.asarray(pl.theta), p_palm)
        o = system.offsets[pl.contact]
        rows = np.vstack((c.frame.T @ (R.T @ V), (c.normal @ (R.T @ W))[None, :]))
        assert np.allclose(Jh[o : o + c.dim, col : col + pl.finger.chain.n], rows, atol=1e-8)
        col += pl.finger.chain.n


def test_square_full_rank_hand_jacobian_is_manipulable(tmp_path):
    """Three point fingers with three joints each: J_h is 9 × 9 and invertible."""
    raw = yaml.safe_load((SPECS / "three-finger-cylinder.yaml").read_text())
    for c in raw["contacts"]:
        c["model"] = "point"
    raw["hand"] = str(SPECS.parent / "hands" / "three-finger.yaml")
    p = tmp_path / "point.yaml"
    p.write_text(yaml.safe_dump(raw))
    report = systems.run(load_spec(p), command="analyze").report
    props = report["grasps"][0]["grasp_properties"]
    assert props["hand_jacobian"]["shape"] == [9, 9] and props["hand_jacobian"]["rank"] == 9
    assert props["manipulable"]["value"] is True and props["manipulable"]["residual"] < 1e-10
    assert props["internal_motions"]["dimension"] == 0 and props["structural_forces"]["dimension"] == 0


def test_properties_on_random_jacobians_obey_the_dimension_counts():
    rng = np.random.default_rng(4)
    spec = load_spec(SPECS / "mls-scara-box.yaml")
    system = wrench_system(spec, spec.contacts)
    for n in (3, 6, 8, 12):
        Jh = rng.normal(size=(system.m, n)) * 0.05
        p = grasp_properties(system, Jh)
        rank = min(system.m, n)
        assert p.jh_rank == rank
        assert p.internal_motions.shape[1] == n - rank
        assert p.internal_forces.shape[1] == system.m - p.g_rank
        # R(Gᵀ) (dim 6) fits in R(J_h) only when J_h spans everything here
        assert p.manipulable == (rank == system.m)


def test_canonical_basis_depends_only_on_the_subspace():
    rng = np.random.default_rng(9)
    B = rng.normal(size=(7, 3))
    M = rng.normal(size=(3, 3))
    assert np.allclose(canonical_basis(B), canonical_basis(B @ M), atol=1e-10)


def test_canonical_basis_breaks_ties_by_row_order_not_by_rounding():
    """Every row of span{(1,1,0), (0,1,1)} has the same weight (2/3 on the projector's diagonal): a pivoted QR
    picked the pivot rows by rounding, and so by the basis the subspace came in and the machine's BLAS kernels
    (two machines reported two bases of one subspace). The first rows that span it are the pivots."""
    rng = np.random.default_rng(4)
    B = np.array([[1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    want = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 1.0]])  # identity on rows 0 and 1
    for _ in range(40):
        M = np.linalg.qr(rng.normal(size=(2, 2)))[0] * rng.uniform(0.5, 2.0)
        assert np.allclose(canonical_basis(B @ M), want, atol=1e-12)


def test_an_unfollowable_twist_of_a_tied_subspace_is_its_canonical_one():
    """Two equally unfollowable twists (rotations about x and y of a grasp symmetric about z) span a plane; the
    reported twist is that plane's first canonical vector, whatever basis the SVD returns for it."""
    from graspcli.hands.properties import canonical_direction

    rng = np.random.default_rng(5)
    plane = np.zeros((6, 2))
    plane[3, 0] = plane[4, 1] = 1.0
    for _ in range(20):
        M = np.linalg.qr(rng.normal(size=(2, 2)))[0]
        v = canonical_direction(canonical_basis(plane @ M)[:, 0])
        assert np.allclose(v, [0, 0, 0, 1, 0, 0], atol=1e-12)
    assert np.allclose(canonical_direction(np.array([-0.6, 0.8 + 1e-16, 0.0])), [0.6, -0.8, 0.0])  # not the largest's sign


def test_a_hand_that_only_squeezes_holds_every_wrench_structurally(scara):
    # A jaw whose one joint moves the two fingertips along the squeeze (J_h ⊂ N(G)): its torque makes only
    # internal force, so every object wrench F is held by G⁺F with no joint torque, and the structural
    # forces are all of R⁶. Ĵᵀ times the basis of R(Ĝᵀ) is zero but for rounding; its rank was cut on its
    # own rounding-sized σmax, which made a 5-dimensional subspace of that noise (another on each BLAS).
    _, system, _, _ = scara
    squeeze = np.array([[0, 0, 1.0, 0, 0, 0, 1.0, 0]]).T
    rng = np.random.default_rng(0)
    for i in range(4):
        moved = system if i == 0 else system.moved(random_rotation(rng), rng.normal(size=3) * 0.1)
        assert np.abs(squeeze.T @ np.linalg.pinv(moved.grasp_map) @ rng.normal(size=(6, 5))).max() < 1e-12
        props = grasp_properties(moved, squeeze)
        assert props.structural_forces.shape == (6, 6)
        assert np.allclose(props.structural_forces, np.eye(6))
