"""The force-method table: what each method solves, how it runs, and how a wrong name is answered."""
from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pytest

from graspcli.errors import SolverError
from graspcli.forces import DEFAULT_METHOD, METHODS
from graspcli.forces.methods import lookup, methods_for
from graspcli.forces.program import OBJECTIVES

FORCES = Path(__file__).resolve().parents[2] / "graspcli" / "forces"


def test_every_objective_has_a_default_that_solves_it():
    for objective in OBJECTIVES:
        name = DEFAULT_METHOD[objective]
        assert objective in METHODS[name].objectives
        assert lookup(name, objective).name == name


def test_each_method_either_solves_one_program_or_names_a_kernel():
    for m in METHODS.values():
        assert (m.solve is None) == m.stacked, m.name
        if m.stacked:
            assert m.kernel.startswith("graspcli.forces.solvers.")


def test_unknown_method_is_answered_with_the_methods_that_solve_the_objective():
    with pytest.raises(SolverError, match=r"unknown force method 'nope'.*min_norm.*clarabel, batched"):
        lookup("nope", "min_norm")


def test_unsupported_objective_lists_the_able_methods():
    with pytest.raises(SolverError, match=r"does not solve objective 'barrier'.*newton"):
        lookup("clarabel", "barrier")
    with pytest.raises(SolverError, match=r"has no stacked kernel.*stacked methods available.*batched"):
        lookup("clarabel", "min_norm", stacked=True)
    assert methods_for("barrier", stacked=True) == ["newton", "interior_point", "dikin", "gradient_flow", "batched"]


def _imports(path: Path) -> set[str]:
    """Every module a file imports, at top level or inside functions."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module:
            out.add(node.module)
            out.update(f"{node.module}.{a.name}" for a in node.names)
        elif isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
    return out


@pytest.mark.parametrize("path", sorted((FORCES / "solvers").glob("*.py")), ids=lambda p: p.name)
def test_backends_are_leaves(path):
    imported = _imports(path)
    for up in ("graspcli.forces.stacked", "graspcli.forces.dispatch", "graspcli.forces.methods", "graspcli.systems"):
        assert not any(m == up or m.startswith(up + ".") for m in imported), (path.name, up)


def _four_point(model: str = "point"):
    from gfo_problems import grasps

    return grasps(17, 1, 4, model)[0]


def test_the_socp_objectives_default_to_batched_where_its_kernel_takes_the_program():
    from dataclasses import replace

    from graspcli.forces import build_force_program
    from graspcli.forces.methods import default_method

    sysm = _four_point()
    for objective in ("min_normal_sum", "min_norm"):
        assert default_method(build_force_program(sysm, objective)) == "batched"
        # a hand's fingertip force bound is an affine Lorentz block the kernel does not carry
        assert default_method(build_force_program(sysm, objective, force_max=50.0)) == "clarabel"
        assert default_method(build_force_program(sysm, objective, force_max=np.inf)) == "batched"
        linear = replace(sysm, contacts=tuple(replace(c, model=type(c.model)("soft-linear")) for c in sysm.contacts))
        assert default_method(build_force_program(linear, objective)) == "clarabel"  # a polyhedral cone: no LMI block
    assert default_method(build_force_program(sysm, "min_max_normal")) == "clarabel"
    assert default_method(build_force_program(sysm, "analytic_center")) == "newton"


def test_no_program_fails_for_want_of_its_default():
    from dataclasses import replace

    from graspcli.forces import build_force_program, solve

    sysm = _four_point("soft")
    linear = replace(sysm, contacts=tuple(replace(c, model=type(c.model)("soft-linear")) for c in sysm.contacts))
    for s, kw in ((sysm, {"force_max": 80.0}), (linear, {})):
        sol = solve(build_force_program(s, "min_normal_sum", **kw))
        assert sol.status == "optimal" and sol.method == "clarabel", sol.message
