"""force_closure_stack: the one-at-a-time verdicts, margins and certificates, bit for bit, over mixed stacks."""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.closure import force_closure, verify_internal_force, verify_separating_wrench
from graspcli.closure.stack import force_closure_stack
from graspcli.contact.models import Contact
from graspcli.wrench.system import WrenchSystem


def _random_systems(rng, model, k, count, planar=False):
    d = 2 if planar else 3
    out = []
    for _ in range(count):
        p = rng.normal(size=(k, d))
        n = -p + 0.6 * rng.normal(size=(k, d))
        mt = rng.uniform(0.005, 0.03) if model in ("soft", "soft-linear") else 0.0
        cs = tuple(Contact(a, b, model, rng.uniform(0.2, 0.9), mt) for a, b in zip(p, n))
        out.append(WrenchSystem(cs, np.zeros(3 if planar else 6), np.zeros(d), rng.uniform(0.5, 2.0)))
    return out


@pytest.fixture(scope="module")
def mixed_stack():
    rng = np.random.default_rng(7)
    return (_random_systems(rng, "point", 4, 25) + _random_systems(rng, "soft", 3, 20)
            + _random_systems(rng, "point", 2, 5) + _random_systems(rng, "frictionless", 7, 10)
            + _random_systems(rng, "point", 3, 10, planar=True) + _random_systems(rng, "soft-linear", 3, 4))


def test_stack_equals_one_at_a_time(mixed_stack):
    stacked = force_closure_stack(mixed_stack)
    verdicts = set()
    for s, got in zip(mixed_stack, stacked):
        want = force_closure(s)
        verdicts.add(want.force_closure)
        assert got.force_closure == want.force_closure
        assert got.margin == want.margin
        assert got.rank == want.rank
        assert np.array_equal(got.singular_values, want.singular_values)
        assert got.certificate() == want.certificate()
        # the certificate in the report is still checkable on its own
        if got.internal_force is not None:
            assert verify_internal_force(s, got.internal_force).ok
        if got.separating_wrench is not None and got.verified:
            assert verify_separating_wrench(s, got.separating_wrench).ok
    assert verdicts == {True, False}  # both verdicts were exercised


def test_empty_stack():
    assert force_closure_stack([]) == []


def test_result_does_not_depend_on_the_stack():
    """More grasps than the kernel has lanes, in other orders and chunks: every grasp's result is the same, bit for bit."""
    rng = np.random.default_rng(17)
    systems = _random_systems(rng, "point", 4, 45) + _random_systems(rng, "soft", 4, 40)
    whole = force_closure_stack(systems)
    order = rng.permutation(len(systems))
    shuffled = force_closure_stack([systems[i] for i in order])
    chunked = [r for a in range(0, len(systems), 7) for r in force_closure_stack(systems[a : a + 7])]
    for j, i in enumerate(order):
        a, b = whole[i], shuffled[j]
        assert (a.force_closure, a.margin, a.certificate()) == (b.force_closure, b.margin, b.certificate())
    for a, c in zip(whole, chunked):
        assert (a.force_closure, a.margin, a.certificate()) == (c.force_closure, c.margin, c.certificate())
    assert {r.force_closure for r in whole} == {True, False}
