"""run_many: the reports of run, spec by spec, from one stacked pass."""
from __future__ import annotations

from pathlib import Path

import pytest

from graspcli.report.jsonfmt import dumps_json
from graspcli.spec import load_spec
from graspcli.systems import grasp

SPECS = Path(__file__).resolve().parents[2] / "specs"


def _explicit_specs():
    out = []
    for f in sorted(SPECS.glob("*.yaml")):
        s = load_spec(f)
        if s.system == "grasp" and s.contacts is not None:
            out.append(s)
    return out


@pytest.mark.parametrize("command", ["analyze", "optimize"])
def test_run_many_equals_run(command):
    specs = _explicit_specs()
    assert len(specs) >= 3
    seeds = [None, 3] + [None] * (len(specs) - 2)
    many = grasp.run_many(specs, command=command, seeds=seeds)
    for spec, seed, got in zip(specs, seeds, many):
        want = grasp.run(spec, command=command, seed=seed)
        assert dumps_json(got.report) == dumps_json(want.report), spec.name
        assert got.profile == want.profile


def test_run_many_refuses_other_specs():
    sampled = load_spec(next(f for f in sorted((SPECS / "sampling").glob("*.yaml"))))
    with pytest.raises(ValueError, match="explicit contacts"):
        grasp.run_many([sampled])
    with pytest.raises(ValueError, match="seeds"):
        grasp.run_many(_explicit_specs()[:2], seeds=[1])


def test_solve_stack_batched_equals_single_solves():
    """A stacked force method solves the stack in one call with each grasp's single-solve answer."""
    import numpy as np

    from graspcli.contact.models import Contact
    from graspcli.forces import build_force_program, solve
    from graspcli.systems.contacts import solve_stack
    from graspcli.wrench.system import WrenchSystem

    rng = np.random.default_rng(2)
    programs = []
    for _ in range(12):
        p = rng.normal(size=(4, 3))
        p /= np.linalg.norm(p, axis=1)[:, None]
        cs = tuple(Contact(q, -q + 0.3 * rng.normal(size=3), "point", 0.8) for q in p)
        system = WrenchSystem(cs, np.array([0, 0, -9.81, 0, 0, 0]), np.zeros(3), 1.0)
        programs.append(build_force_program(system, "min_normal_sum"))
    stacked = solve_stack(programs, "batched")
    for program, got in zip(programs, stacked):
        want = solve(program, "batched")
        assert got.status == want.status
        assert got.value == want.value
        assert (got.x is None and want.x is None) or np.array_equal(got.x, want.x)
    assert any(s.status == "optimal" for s in stacked)


def _legged_specs():
    return [s for s in (load_spec(f) for f in sorted(SPECS.glob("*.yaml"))) if s.system == "legged"]


@pytest.mark.parametrize("command", ["analyze", "optimize"])
def test_legged_run_many_equals_run(command):
    from graspcli.systems import legged

    specs = _legged_specs()
    assert len(specs) >= 3
    many = legged.run_many(specs, command=command)
    for spec, got in zip(specs, many):
        assert dumps_json(got.report) == dumps_json(legged.run(spec, command=command).report), spec.name


def test_legged_stances_reach_the_batched_solver_as_one_stack(monkeypatch):
    from graspcli.systems import contacts, legged

    specs = [s for s in _legged_specs() if s.forces.method is None]
    assert len(specs) >= 2
    calls = []
    real = contacts.solve_batch
    monkeypatch.setattr(contacts, "solve_batch", lambda programs, method=None: calls.append(len(programs)) or real(programs, method))
    legged.run_many(specs, command="optimize")
    from graspcli.forces.methods import default_method

    batched = sum(default_method(legged.stance_program(s, legged.stance_system(s))) == "batched" for s in specs)
    assert batched >= 2 and calls == [batched]  # one call for every stance the batched solver takes
