"""solve_batch in bounded memory: sub-stacks under the dense budget give the same bits; a program over it alone
(hundreds of contacts) goes to clarabel and says so.

Before, the stacked reduction's (B, nl, n, n) LMI blocks grew with the cube of the contact count: 512 point contacts
took 9.7 GB and 6 minutes through ``graspcli analyze``, and 1024 (the spec limit) failed with a MemoryError.
"""
from __future__ import annotations

import dataclasses
import tracemalloc

import numpy as np
import pytest

import graspcli.forces.stacked as stacked
from graspcli.forces import build_force_program, solve_batch
from graspcli.forces.solvers.exact_cone import solve as clarabel

from conftest import sphere_grasp
from gfo_problems import grasps


def _same(a, b) -> None:
    for f in dataclasses.fields(a):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if isinstance(x, np.ndarray) or isinstance(y, np.ndarray):
            np.testing.assert_array_equal(x, y, err_msg=f.name)
        else:
            assert x == y, f.name


@pytest.mark.parametrize("objective, model", [("min_normal_sum", "point"), ("min_norm", "soft"),
                                              ("analytic_center", "point")])
def test_sub_stacks_give_the_unsplit_stacks_solutions_to_the_bit(monkeypatch, objective, model):
    programs = [build_force_program(s, objective) for s in grasps(11, 23, 4, model)]
    whole = solve_batch(programs)
    monkeypatch.setattr(stacked, "DENSE_BUDGET", 3 * stacked.dense_bytes(programs[0]))  # sub-stacks of three
    calls = []
    real = stacked.solve_reduced
    monkeypatch.setattr(stacked, "solve_reduced", lambda R, m: calls.append(R.size) or real(R, m))
    parts = solve_batch(programs)
    assert max(calls) <= 3 and sum(calls) == len(programs)
    for a, b in zip(whole, parts):
        _same(a, b)


def test_a_program_over_the_budget_is_clarabels_and_says_so(monkeypatch):
    programs = [build_force_program(s, "min_normal_sum") for s in grasps(5, 4, 4, "point")]
    monkeypatch.setattr(stacked, "DENSE_BUDGET", stacked.dense_bytes(programs[0]) - 1)
    monkeypatch.setattr(stacked, "reduce_stacked", lambda *a: pytest.fail("the kernel got a program over the budget"))
    for p, sol in zip(programs, solve_batch(programs)):
        want = clarabel(p)
        assert sol.status == want.status == "optimal" and sol.method == "batched"
        assert sol.value == want.value and np.array_equal(sol.x, want.x)
        assert sol.message.startswith("4 contacts exceed the batched kernel's memory budget; solved by clarabel")
    barrier = build_force_program(grasps(5, 1, 4, "point")[0], "barrier")
    (sol,) = solve_batch([barrier])  # clarabel does not solve the seeds' barrier objective: failed, with the reason
    assert sol.status == "failed" and "memory budget; clarabel could not solve it either" in sol.message


def test_hundreds_of_contacts_take_bounded_memory(rng):
    program = build_force_program(sphere_grasp(rng, 200, "point", 0.5), "min_normal_sum")
    assert stacked.dense_bytes(program) > stacked.DENSE_BUDGET  # 0.9 GiB of dense blocks for this one program
    tracemalloc.start()
    try:
        base = tracemalloc.get_traced_memory()[0]
        (sol,) = solve_batch([program])
        peak = tracemalloc.get_traced_memory()[1] - base
    finally:
        tracemalloc.stop()
    assert peak <= 64 * 2**20, f"traced peak {peak / 2**20:.1f} MiB"
    assert sol.status == "optimal" and sol.residual < 1e-6
    assert sol.message.startswith("200 contacts exceed the batched kernel's memory budget; solved by clarabel")
