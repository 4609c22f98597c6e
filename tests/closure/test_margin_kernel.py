"""The margin programs in the batched SOCP kernel: the reduction is exact, the optimum is clarabel's."""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.closure.certificates import verify_internal_force, verify_separating_wrench
from graspcli.closure.force_closure import margin_program, separation_program
from graspcli.closure.margin_kernel import AXIS_IN_RANGE, SOLVED, reduced_margins, solve_margins
from graspcli.conic import solve_conic
from graspcli.contact.cones import cone_depth
from graspcli.tol import CLOSURE_MARGIN_TOL

from conftest import full_rank_grasps


SHAPES = [("point", 4, False), ("soft", 3, False), ("frictionless", 8, False), ("point", 3, True)]


@pytest.mark.parametrize("model,k,planar", SHAPES)
def test_reduction_is_exact(model, k, planar):
    rng = np.random.default_rng(11)
    systems = full_rank_grasps(rng, model, k, 8, planar)
    x0, V, D, solvable = reduced_margins(systems)
    assert solvable.all()
    Z0, NL, S0, NR = D[0], D[1], D[5], D[6]
    for b, s in enumerate(systems):
        E = np.vstack((s.torque_scaled_grasp_map, s.axis))
        target = np.zeros(s.p + 1)
        target[-1] = s.k
        assert np.allclose(E @ x0[b], target, atol=1e-12 * s.k)
        assert np.allclose(E @ V[b], 0.0, atol=1e-12)
        assert np.allclose(V[b].T @ V[b], np.eye(V.shape[2]), atol=1e-12)
        # at y = (w, t) the blocks are the margin rows of x = x0 + V w: their depths are the cone depths of x − t a
        w, t = rng.normal(size=V.shape[2]), rng.normal()
        y = np.append(w, t)
        x = x0[b] + V[b] @ w
        depths = [zb[0] - np.linalg.norm(zb[1:]) for zb in Z0[b] + NL[b] @ y] + list(S0[b] + NR[b] @ y)
        got_sorted = sorted(depths)
        want_sorted = sorted(cone_depth(c, xi - t * np.eye(c.dim)[c.normal_index])
                             for c, xi in zip(s.contacts, s.blocks(x)))
        assert np.allclose(got_sorted, want_sorted, atol=1e-10)


@pytest.mark.parametrize("model,k,planar", SHAPES)
def test_kernel_margin_is_clarabels(model, k, planar):
    rng = np.random.default_rng(12)
    systems = full_rank_grasps(rng, model, k, 40, planar)
    sol = solve_margins(systems)
    assert np.all(sol.status == SOLVED)
    for b, s in enumerate(systems):
        ref = solve_conic(margin_program(s))
        assert ref.status == "solved"
        # clarabel is asked for 1e-9 (SOLVER_TOL); the kernel certifies ~1e-12
        assert sol.t[b] == pytest.approx(ref.z[s.m], abs=1e-8)
        chk = verify_internal_force(s, sol.x[b])
        assert chk.residual <= 1e-12
        assert np.mean(sol.x[b][s.normal_indices]) == pytest.approx(1.0, abs=1e-12)
        if sol.t[b] > 0:  # the internal force keeps the depth the kernel claims, to its certified accuracy
            assert chk.ok and chk.value == pytest.approx(sol.t[b], abs=1e-9)


def test_too_few_force_coordinates_have_no_margin_program():
    rng = np.random.default_rng(13)
    systems = full_rank_grasps(rng, "frictionless", 6, 3)  # m = p = 6: the only internal force is 0
    sol = solve_margins(systems)
    assert np.all(sol.status == AXIS_IN_RANGE)


@pytest.mark.parametrize("model,k,planar", SHAPES)
def test_separating_wrench_of_the_dual_is_the_separation_programs(model, k, planar):
    """A grasp that is not force closure: the kernel's dual point gives the separation program's direction."""
    rng = np.random.default_rng(14)
    systems = full_rank_grasps(rng, model, k, 60, planar)
    sol = solve_margins(systems)
    open_ = [b for b in range(len(systems)) if sol.status[b] == SOLVED and sol.t[b] <= CLOSURE_MARGIN_TOL]
    assert len(open_) >= 10
    for b in range(len(systems)):
        if b not in open_:
            assert not np.any(sol.separating[b])
    for b in open_:
        s = systems[b]
        v = s.row_scale * sol.separating[b]
        v /= np.linalg.norm(v)
        assert verify_separating_wrench(s, v).ok
        ref = solve_conic(separation_program(s))
        assert ref.status == "solved"
        w = s.row_scale * ref.z[: s.p]
        w /= np.linalg.norm(w)
        # the same ray: unique for these grasps, and both solvers stop within their tolerances of it
        assert np.max(np.abs(v - w)) <= 1e-4


def test_separating_direction_has_the_dual_normalisation():
    """Σ a_iᵀ(S G_i)ᵀu = 1 − t* (stationarity in t, and s = −t*/k by duality): u points the separation program's way."""
    rng = np.random.default_rng(15)
    for model in ("point", "soft"):
        systems = full_rank_grasps(rng, model, 4, 60)
        sol = solve_margins(systems)
        open_ = [b for b in range(len(systems)) if sol.status[b] == SOLVED and sol.t[b] <= CLOSURE_MARGIN_TOL]
        assert open_
        for b in open_:
            s = systems[b]
            total = s.axis @ s.torque_scaled_grasp_map.T @ sol.separating[b]
            assert total == pytest.approx(1.0 - sol.t[b], rel=1e-8)


@pytest.mark.slow
@pytest.mark.parametrize("model,k,planar", SHAPES + [("point", 4, False), ("soft", 4, False)])
def test_separating_wrenches_of_many_grasps_are_the_separation_programs(monkeypatch, model, k, planar):
    """2,000 random full-rank grasps per shape: every grasp that is not force closure is refuted by a verified
    wrench; with curved cones the kernel's dual's (clarabel's separation program is never needed), within 1e-4 of
    clarabel's, and with polyhedral ones clarabel's own."""
    import importlib

    from graspcli.closure.stack import force_closure_stack

    fc = importlib.import_module("graspcli.closure.force_closure")
    needed = []
    real = fc.separation_verdict
    monkeypatch.setattr(fc, "separation_verdict", lambda *a, **kw: needed.append(a[0]) or real(*a, **kw))
    rng = np.random.default_rng(16)
    systems = full_rank_grasps(rng, model, k, 2000, planar)
    results = force_closure_stack(systems)
    open_ = [(s, r) for s, r in zip(systems, results) if not r.force_closure]
    curved = fc.curved_cones(systems[0])
    assert len(open_) >= 20 and len(needed) == (0 if curved else len(open_))
    for s, r in open_:
        assert r.verified and verify_separating_wrench(s, r.separating_wrench).ok
        ref = solve_conic(separation_program(s))
        if ref.status != "solved":  # clarabel could not: the dual's wrench refutes the grasp, and says so
            assert "margin kernel's dual point" in r.message
            continue
        w = s.row_scale * ref.z[: s.p]
        w /= np.linalg.norm(w)
        if curved:
            assert np.max(np.abs(r.separating_wrench - w)) <= 1e-4
        else:  # polyhedral cones keep clarabel's program: its wrench, bit for bit
            np.testing.assert_array_equal(r.separating_wrench, w)
