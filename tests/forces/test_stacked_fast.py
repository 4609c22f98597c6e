"""The stacked driver's fast paths against its general ones: the same partition, the same solutions field for field."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from graspcli.contact.models import Contact
from graspcli.forces import build_force_program, solve_batch
from graspcli.forces.lmi.model import build_lmi_model, stack_lmi_models
from graspcli.forces.lmi.reduction import norms, shape_groups, shape_key
from graspcli.wrench.system import WrenchSystem

from gfo_problems import grasps


def _same(a, b) -> bool:
    """Equal to the bit: arrays by value and dtype, dicts and lists item by item, floats with their sign."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return (isinstance(a, np.ndarray) and isinstance(b, np.ndarray) and a.dtype == b.dtype
                and a.shape == b.shape and a.tobytes() == b.tobytes())
    if isinstance(a, dict):
        return isinstance(b, dict) and list(a) == list(b) and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)):
        return type(a) is type(b) and len(a) == len(b) and all(map(_same, a, b))
    if isinstance(a, float) and isinstance(b, float):
        return a == b and np.signbit(a) == np.signbit(b) or (a != a and b != b)
    return type(a) is type(b) and a == b


def _assert_same_solutions(fast, general):
    assert len(fast) == len(general)
    for s, t in zip(fast, general):
        for f in dataclasses.fields(s):
            assert _same(getattr(s, f.name), getattr(t, f.name)), f.name


def test_norms_are_numpys_norm_bit_for_bit():
    rng = np.random.default_rng(4)
    Z = rng.normal(size=(37, 5, 4)) * 10.0 ** rng.integers(-150, 150, size=(37, 5, 1))
    Z[3] = 0.0
    Z[4, :, 1:] = -0.0
    Z[5, 0, 1] = 1e300  # overflows to inf in both
    with np.errstate(over="ignore"):
        for a, axis in ((Z[:, :, 1:], 2), (Z.reshape(37, 20), 1), (Z[:, 2, :], 1)):
            assert norms(a).tobytes() == np.linalg.norm(a, axis=axis).tobytes()


def _programs(seed: int, count: int, objective: str = "min_normal_sum", model: str = "point", **kw) -> list:
    return [build_force_program(s, objective, **kw) for s in grasps(seed, count, 4, model)]


def _outlier(kind: str):
    """One program that differs from a stack of 4-point min Σfn programs in one structural key."""
    (s,) = grasps(9, 1, 4, "point")
    if kind == "objective":
        return build_force_program(s, "min_norm")
    if kind == "model":
        (soft,) = grasps(9, 1, 4, "soft")
        return build_force_program(WrenchSystem((s.contacts[0],) + soft.contacts[1:], s.external_wrench, s.reference_point,
                                                s.torque_length), "min_normal_sum")
    if kind == "contacts":
        (three,) = grasps(9, 1, 3, "point")
        return build_force_program(three, "min_normal_sum")
    if kind == "limits":
        return build_force_program(s, "min_normal_sum", ineq_A=np.ones((1, s.m)), ineq_b=[50.0])
    if kind == "bounds":
        return build_force_program(s, "min_normal_sum", fn_max=[np.inf, 30.0, np.inf, np.inf])
    assert kind == "frictionless"
    c = s.contacts[2]
    return build_force_program(WrenchSystem(s.contacts[:2] + (Contact(c.position, c.normal, "frictionless"),) + s.contacts[3:],
                                            s.external_wrench, s.reference_point, s.torque_length), "min_normal_sum")


@pytest.mark.parametrize("kind", [None, "objective", "model", "contacts", "limits", "bounds", "frictionless"])
def test_shape_groups_of_a_stack_with_one_outlier_are_the_partition_by_shape_key(kind):
    programs = _programs(2, 9)
    if kind is not None:
        programs.insert(5, _outlier(kind))
    expected: dict[tuple, list[int]] = {}
    for i, p in enumerate(programs):
        expected.setdefault(shape_key(p), []).append(i)
    groups = shape_groups(programs)
    assert [g.index.tolist() for g in groups] == list(expected.values())
    assert len(groups) == (1 if kind is None else 2)
    for g in groups:
        np.testing.assert_array_equal(g.fn_min, [programs[i].fn_min for i in g.index])
        np.testing.assert_array_equal(g.fn_max, [programs[i].fn_max for i in g.index])


@pytest.mark.parametrize("objective,model", [("min_normal_sum", "point"), ("min_norm", "soft"), ("analytic_center", "point")])
def test_a_uniform_stack_solves_as_it_does_beside_programs_of_the_general_path(objective, model):
    # alone, the stack takes the fast returns (one shape, every problem loaded and solved); beside an unloaded
    # program (answered x = 0 without a solve, for Σfn and Σ‖x‖²) and one of the same shape that is infeasible
    # (proven by a Farkas certificate inside the group), every problem goes through the general bookkeeping
    programs = _programs(12, 10, objective, model, fn_max=60.0)
    (s,) = grasps(13, 1, 4, model)
    unloaded = build_force_program(WrenchSystem(s.contacts, np.zeros(6), s.reference_point, s.torque_length), objective,
                                   fn_max=60.0)
    infeasible = build_force_program(s, objective, fn_max=1e-3)
    fast = solve_batch(programs)
    general = solve_batch(programs[:4] + [unloaded] + programs[4:7] + [infeasible] + programs[7:])
    if objective != "analytic_center":  # x = 0 is optimal (an LMI objective is not defined there)
        assert general[4].status == "optimal" and general[4].iterations == 0
    assert general[8].status == "infeasible"
    _assert_same_solutions(fast, general[:4] + general[5:8] + general[9:])
    assert all(sol.status == "optimal" for sol in fast)


@pytest.mark.parametrize("objective", ["min_normal_sum", "barrier"])
@pytest.mark.parametrize("model", ["point", "soft"])
def test_one_model_in_every_slot_stacks_the_programs_own_models_entry_for_entry(objective, model):
    # every slot of one model: the maps of all contacts come from one call and one placement
    programs = _programs(6, 7, objective, model, fn_max=[np.inf, 20.0, np.inf, 30.0])
    planar = [Contact(np.array([0.05 * np.cos(a), 0.05 * np.sin(a)]), -np.array([np.cos(a), np.sin(a)]), "point", mu)
              for a, mu in ((0.1, 0.5), (2.2, 0.7), (4.1, 0.6))]
    flat = [build_force_program(WrenchSystem(tuple(planar), w, np.zeros(2), 0.05), objective)
            for w in np.random.default_rng(1).normal(size=(3, 3))]
    for group in (programs, flat):
        arrays, limit_row, nu = stack_lmi_models(group)
        models = [build_lmi_model(p) for p in group]
        for key in ("TL", "AR", "BR", "WL", "WR", "LL", "LR", "band"):
            np.testing.assert_array_equal(arrays[key], np.stack([getattr(m, key) for m in models]), err_msg=key)
        for key in ("TL", "WL"):  # what the one-model path builds, to the bit (LL's J·w carries −0 where a model has +0)
            assert arrays[key].tobytes() == np.stack([getattr(m, key) for m in models]).tobytes(), key
        np.testing.assert_array_equal(limit_row, models[0].limit_row)
        assert nu == models[0].nu
