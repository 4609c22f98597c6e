"""The batched solver: clarabel's optimum to 1e-7, per-problem status, input order."""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.closure.certificates import verify_farkas_wrench
from graspcli.forces import build_force_program, solve, solve_batch
from graspcli.tol import GFO_CERT_RTOL
from graspcli.wrench.system import WrenchSystem

from gfo_problems import cube_four_point, grasps, relative_gap


@pytest.mark.parametrize("objective", ["min_normal_sum", "min_norm", "analytic_center"])
@pytest.mark.parametrize("model,k", [("point", 3), ("point", 4), ("soft", 4), ("point", 5), ("mixed", 5)])
def test_batched_matches_clarabel(objective, model, k):
    systems = grasps(100 + k, 12, k, model)
    programs = [build_force_program(s, objective) for s in systems]
    batch = solve_batch(programs)
    assert len(batch) == len(programs)
    for prog, sol in zip(programs, batch):
        ref = solve(prog, "clarabel")
        assert sol.status == ref.status == "optimal", sol.message
        if relative_gap(sol.value, ref.value) >= 1e-7:
            # clarabel stopped "AlmostSolved" short of its tolerance: the batched point must then be the better one
            assert sol.value < ref.value and relative_gap(sol.value, ref.value) < 1e-6, (sol.value, ref.value)
        assert sol.value == pytest.approx(prog.value(sol.x), rel=1e-14)
        assert sol.residual <= 1e-9 * max(1.0, np.linalg.norm(prog.system.external_wrench))
        mean_fn = np.mean(sol.x[prog.system.normal_indices])
        if objective == "analytic_center":
            assert sol.extra["min_eigenvalue"] > 0
        else:  # SOCP optima sit on the cone boundary, up to rounding
            assert sol.extra["min_eigenvalue"] > -1e-7 * mean_fn
            assert sol.extra["duality_gap"] <= GFO_CERT_RTOL * sol.value  # part of the certified bound


def test_reference_cube_min_normal_sum_is_mg_over_mu():
    sol = solve_batch([build_force_program(cube_four_point(), "min_normal_sum")])[0]
    assert sol.value == pytest.approx(0.3 * 9.81 / 0.3, rel=1e-7)


def test_per_problem_status_and_order_with_mixed_shapes_and_an_infeasible_problem():
    good = grasps(7, 3, 4, "point")
    cube = cube_four_point()
    # two antipodal point contacts cannot resist a pure moment about the line through them
    twisted = WrenchSystem(cube.contacts[:2], np.array([0, 0, 0, 0.5, 0, 0]), np.zeros(3), cube.torque_length)
    soft = grasps(8, 1, 3, "soft")[0]
    programs = [build_force_program(good[0], "min_normal_sum"), build_force_program(twisted, "min_normal_sum"),
                build_force_program(soft, "min_normal_sum"), build_force_program(good[1], "min_normal_sum"),
                build_force_program(good[2], "min_norm")]
    sols = solve_batch(programs)
    assert [s.status for s in sols] == ["optimal", "infeasible", "optimal", "optimal", "optimal"]
    for prog, sol in zip(programs, sols):
        if sol.ok:
            assert relative_gap(sol.value, solve(prog, "clarabel").value) < 1e-7
    cert = sols[1].certificate
    assert verify_farkas_wrench(twisted, cert).ok
    assert cert @ twisted.external_wrench > 0


def test_unknown_method_and_unsupported_objective_raise():
    from graspcli.errors import SolverError

    prog = build_force_program(cube_four_point(), "min_max_normal")
    with pytest.raises(SolverError):
        solve_batch([prog])
    with pytest.raises(SolverError):
        solve_batch([build_force_program(cube_four_point(), "min_norm")], method="no-such-method")


def test_a_problem_the_kernel_cannot_finish_falls_back_to_clarabel(monkeypatch):
    from graspcli.forces.solvers import batched as batched_

    real = batched_.run

    def stalling(R, Y, todo, status, iters, info, *duals):
        real(R, Y, todo, status, iters, info, *duals)
        status[0] = 3  # pretend the first problem stalled

    monkeypatch.setattr(batched_, "run", stalling)
    programs = [build_force_program(s, "min_normal_sum") for s in grasps(9, 3, 4, "point")]
    sols = solve_batch(programs)
    assert [s.status for s in sols] == ["optimal"] * 3
    assert "clarabel" in sols[0].extra["fallback"] and "fallback" not in sols[1].extra
    assert relative_gap(sols[0].value, solve(programs[0], "clarabel").value) < 1e-12
