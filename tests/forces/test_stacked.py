"""The stacked driver end to end: vectorised stacking and solutions, clarabel's optimum to 1e-7, fallbacks that say so."""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.contact.models import Contact
from graspcli.forces import build_force_program, solve_batch
from graspcli.forces.lmi.model import build_lmi_model, stack_lmi_models
from graspcli.forces.lmi.reduction import stack_models
from graspcli.forces.solvers.exact_cone import solve as clarabel
from graspcli.wrench.system import WrenchSystem

from gfo_problems import grasps

#: The agreement promised with clarabel (README, issue 16): relative, on every problem.
AGREEMENT_RTOL = 1e-7


def _mixed_system(rng: np.random.Generator) -> WrenchSystem:
    d = rng.normal(size=(3, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    cs = (Contact(0.05 * d[0], -d[0], "soft", float(rng.uniform(0.4, 0.9)), float(rng.uniform(0.002, 0.01))),
          Contact(0.05 * d[1], -d[1], "point", float(rng.uniform(0.4, 0.9))),
          Contact(0.05 * d[2], -d[2], "frictionless"))
    return WrenchSystem(cs, rng.normal(size=6), np.zeros(3), 0.05)


@pytest.mark.parametrize("objective", ["min_normal_sum", "analytic_center", "barrier"])
def test_stacked_models_equal_the_programs_models_entry_for_entry(objective):
    rng = np.random.default_rng(3)
    programs = []
    for _ in range(7):
        sysm = _mixed_system(rng)
        A = rng.normal(size=(2, sysm.m))
        kw = dict(fn_max=[np.inf, 5.0 + rng.uniform(), 9.0], fn_min=[0.1 * rng.uniform(), 0.0, 0.2],
                  ineq_A=A, ineq_b=rng.uniform(1, 2, size=2), ineq_labels=("tau0", "tau1"))
        if objective == "analytic_center":
            kw["C"] = np.diag(rng.uniform(0.5, 2.0, size=5 + 2))
        if objective == "barrier":
            kw.update(Wp=np.diag(rng.uniform(0.5, 2.0, size=7)), Wb=rng.uniform(0.5, 2.0), ineq_band=[np.inf, 0.3])
        programs.append(build_force_program(sysm, objective, **kw))
    arrays, limit_row, nu = stack_lmi_models(programs)
    models = [build_lmi_model(p) for p in programs]
    for key in ("TL", "AR", "BR", "WL", "WR", "LL", "LR", "band"):
        np.testing.assert_array_equal(arrays[key], np.stack([getattr(m, key) for m in models]), err_msg=key)
    np.testing.assert_array_equal(limit_row, models[0].limit_row)
    assert nu == models[0].nu


def test_stacked_systems_are_the_systems_maps():
    programs = [build_force_program(s, "min_norm") for s in grasps(5, 6, 4, "soft")]
    arrays, _ = stack_models(programs)
    for b, p in enumerate(programs):
        np.testing.assert_array_equal(arrays["G"][b], p.system.torque_scaled_grasp_map)
        np.testing.assert_array_equal(arrays["tgt"][b], p.system.row_scale * p.target)
        np.testing.assert_array_equal(arrays["grasp_map"][b], p.system.grasp_map)


def test_vectorised_solutions_carry_each_programs_own_value_and_residual():
    programs = [build_force_program(s, obj) for s in grasps(6, 10, 4, "point") for obj in ("min_normal_sum", "min_norm")]
    for p, s in zip(programs, solve_batch(programs)):
        assert s.ok, s.message
        assert s.value == pytest.approx(p.value(s.x), rel=1e-14, abs=1e-14)
        assert s.residual == pytest.approx(p.system.residual(s.x), rel=1e-6, abs=1e-13)
        assert s.extra["min_eigenvalue"] > -1e-7 * s.value


def agreement(programs) -> tuple[float, int]:
    """(largest relative difference from clarabel's optimum, problems handed to clarabel); asserts every fallback says so."""
    worst, handed = 0.0, 0
    for p, s in zip(programs, solve_batch(programs)):
        ref = clarabel(p)
        assert s.status == ref.status == "optimal", (s.status, ref.status, s.message)
        if "fallback" in s.extra:
            handed += 1
            assert s.extra["fallback"].endswith("solved by clarabel") and "solved by clarabel" in s.message
        worst = max(worst, abs(s.value - ref.value) / abs(ref.value))
    return worst, handed


@pytest.mark.parametrize("model", ["point", "soft"])
def test_solve_batch_agrees_with_clarabel_on_every_problem(model):
    # min_norm on soft contacts: tests/e2e/test_reliability_numbers.py
    worst, handed = agreement([build_force_program(s, "min_normal_sum") for s in grasps(2026, 120, 4, model)])
    assert worst <= AGREEMENT_RTOL
    assert handed <= 0.02 * 120  # the kernel certifies nearly all of them itself


def test_a_handed_over_problem_says_so_in_its_message(monkeypatch):
    from graspcli.forces.solvers import batched as batched_

    real = batched_.run

    def stalling(R, Y, todo, status, iters, info, *duals):
        real(R, Y, todo, status, iters, info, *duals)
        status[1] = 3  # pretend the second problem stalled

    monkeypatch.setattr(batched_, "run", stalling)
    programs = [build_force_program(s, "min_norm") for s in grasps(4, 3, 4, "soft")]
    sols = solve_batch(programs)
    assert [s.status for s in sols] == ["optimal"] * 3
    assert sols[1].message.startswith("batched kernel stalled") and sols[1].message.endswith("solved by clarabel")
    assert not sols[0].message and "fallback" not in sols[2].extra


@pytest.mark.slow
@pytest.mark.parametrize("model", ["point", "soft"])
def test_solve_batch_agrees_with_clarabel_on_10000_problems(model):
    """The issue's acceptance check (≈ 10 minutes per model on one core): every one of 10,000 random problems."""
    worst, handed = agreement([build_force_program(s, "min_normal_sum") for s in grasps(16, 10000, 4, model)])
    assert worst <= AGREEMENT_RTOL
    assert handed <= 0.01 * 10000


def test_the_default_method_solves_what_the_kernel_cannot_take_with_clarabel():
    """No method named: a soft-linear contact or a force-norm bound goes to clarabel, as a spec naming no method
    does (it used to fail for want of the default); ``method="batched"`` named still says it cannot."""
    rng = np.random.default_rng(21)
    take = [build_force_program(s, "min_normal_sum") for s in grasps(21, 4, 3, "point")]
    linear = []
    for _ in range(4):
        d = rng.normal(size=(3, 3))
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        cs = tuple(Contact(0.05 * v, -v, "soft-linear", 0.7, 0.01) for v in d)
        linear.append(build_force_program(WrenchSystem(cs, 0.5 * rng.normal(size=6), np.zeros(3), 0.05), "min_norm"))
    bounded = [build_force_program(s, "min_normal_sum", force_max=np.full(s.k, 50.0)) for s in grasps(22, 3, 4, "soft")]
    programs = take[:2] + linear + bounded + take[2:]
    got = solve_batch(programs)
    for p, sol in zip(linear + bounded, got[2:9]):
        ref = clarabel(p)
        assert sol.method == "clarabel" and sol.status == ref.status
        if ref.x is not None:
            np.testing.assert_array_equal(sol.x, ref.x)
    alone = solve_batch(take)
    for a, b in zip(alone, got[:2] + got[9:]):  # the kernel's programs keep their answers, bit for bit
        assert a.method == b.method == "batched"
        np.testing.assert_array_equal(a.x, b.x)
    named = solve_batch(linear + bounded, "batched")
    assert all(s.status == "failed" and s.message for s in named)
