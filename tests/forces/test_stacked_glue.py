"""The stacked driver's Python around its kernels: shape groups, gathered systems, solutions built in bulk."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from graspcli.forces import build_force_program, solve_batch
from graspcli.forces.lmi.model import stack_lmi_models
from graspcli.forces.lmi.reduction import shape_groups, shape_key, stack_models
from graspcli.forces.solution import ForceSolution, optimal_solutions

from gfo_problems import grasps


def _mixed_programs() -> list:
    """Programs of several shapes, interleaved: objectives, contact models, bound patterns."""
    point, soft = grasps(7, 6, 4, "point"), grasps(8, 4, 4, "soft")
    out = []
    for i, s in enumerate(point):
        fn_max = [np.inf, 4.0, np.inf, np.inf] if i % 3 == 0 else ([np.inf] * 4 if i % 3 == 1 else [5.0] * 4)
        out.append(build_force_program(s, "min_normal_sum", fn_max=fn_max, fn_min=0.1 if i % 2 else 0.0))
        out.append(build_force_program(s, "min_norm"))
    out.extend(build_force_program(s, "min_normal_sum", fn_max=[np.inf, 4.0, np.inf, np.inf]) for s in soft)
    return out


def test_shape_groups_are_the_partition_by_shape_key_in_order_of_first_appearance():
    programs = _mixed_programs()
    expected: dict[tuple, list[int]] = {}
    for i, p in enumerate(programs):
        expected.setdefault(shape_key(p), []).append(i)
    groups = shape_groups(programs)
    assert [g.index.tolist() for g in groups] == list(expected.values())
    assert len(groups) > 4  # the case mixes shapes
    for g in groups:
        np.testing.assert_array_equal(g.fn_min, [programs[i].fn_min for i in g.index])
        np.testing.assert_array_equal(g.fn_max, [programs[i].fn_max for i in g.index])


def test_stacked_systems_share_the_shapes_cone_axes_and_scaled_grasp_maps():
    programs = [build_force_program(s, "min_normal_sum") for s in grasps(5, 5, 4, "soft")]
    arrays, _ = stack_models(programs)
    for b, p in enumerate(programs):
        np.testing.assert_array_equal(arrays["axis"][b], p.system.axis)
        np.testing.assert_array_equal(arrays["G"][b], p.system.torque_scaled_grasp_map)
        np.testing.assert_array_equal(arrays["fn_max"][b], p.fn_max)
        np.testing.assert_array_equal(arrays["fn_min"][b], p.fn_min)


def test_solutions_built_in_bulk_equal_the_constructed_ones_field_for_field():
    xs = list(np.arange(6.0).reshape(2, 3))
    extras = [{"duality_gap": 1e-9}, {"duality_gap": 2e-9}]
    bulk = optimal_solutions("min_norm", "batched", [1.0, 2.0], xs, [0.1, 0.2], [7, 8], extras)
    for s, x, v, r, it, e in zip(bulk, xs, [1.0, 2.0], [0.1, 0.2], [7, 8], extras):
        ref = ForceSolution("min_norm", "batched", "optimal", value=v, x=x, residual=r, iterations=it, extra=e)
        assert list(vars(s)) == list(vars(ref))  # same fields, same order
        for f in dataclasses.fields(ForceSolution):
            a, b = getattr(s, f.name), getattr(ref, f.name)
            assert a is b or a == b, f.name
        assert s.ok
        with pytest.raises(dataclasses.FrozenInstanceError):
            s.value = 0.0  # type: ignore[misc]


def test_a_force_norm_bound_on_a_later_program_of_a_stack_is_not_dropped():
    # the first program carries a force_max that is nowhere finite (build_force_program stores None for
    # that, a program made or replaced directly need not); the second's bounds a contact. Both stack
    # into one shape, and the bound must stop the stack (the LMI model cannot carry it) instead of
    # being solved away.
    s1, s2 = grasps(3, 2, 4, "point")
    first = dataclasses.replace(build_force_program(s1, "analytic_center"), force_max=np.full(4, np.inf))
    programs = [first, build_force_program(s2, "analytic_center", force_max=[np.inf, 0.5, np.inf, np.inf])]
    with pytest.raises(ValueError, match="force norm bounds"):
        stack_lmi_models(programs)
    sols = solve_batch(programs, "batched")
    assert sols[1].status == "failed" and "max_force" in sols[1].message
