"""The margin kernel's memory: stacks cut under DENSE_BUDGET keep their numbers, larger grasps go to clarabel.

The kernel's dense data is cubic in the contact count (the (B, nl, n, n) block, n ≈ 3k): 1.1 GiB for one grasp
of 256 point contacts, 72 GiB at the spec's limit of 1024.
"""
from __future__ import annotations

import importlib
import tracemalloc

import numpy as np
import pytest

from graspcli.closure.certificates import verify_internal_force, verify_separating_wrench
from graspcli.closure.force_closure import force_closure_group
from graspcli.contact.models import Contact
from graspcli.wrench.system import WrenchSystem

from conftest import full_rank_grasps, sphere_grasp

mk = importlib.import_module("graspcli.closure.margin_kernel")


def _hemisphere_grasp(rng, k, mu=0.2):
    """k point contacts on a sphere's upper cap, each cone pointing down: nothing pushes up, so not force closure."""
    pts = rng.normal(size=(k, 3))
    pts[:, 2] = np.abs(pts[:, 2]) + 2.0
    pts /= np.linalg.norm(pts, axis=1, keepdims=True)
    return WrenchSystem(tuple(Contact(0.05 * p, -p, "point", mu) for p in pts), np.zeros(6), np.zeros(3), 0.05)


def _fresh(systems):
    """The same grasps as new records (no cached grasp maps), so that every run computes from scratch."""
    return [WrenchSystem(s.sources, s.external_wrench, s.reference_point, s.torque_length) for s in systems]


def _same_result(a, b):
    assert (a.force_closure, a.margin, a.rank, a.verified, a.message) == (b.force_closure, b.margin, b.rank, b.verified,
                                                                          b.message)
    np.testing.assert_array_equal(a.singular_values, b.singular_values)
    for x, y in ((a.internal_force, b.internal_force), (a.separating_wrench, b.separating_wrench)):
        assert (x is None) == (y is None)
        if x is not None:
            np.testing.assert_array_equal(x, y)


def _count_kernel_calls(monkeypatch):
    calls = []
    real = mk._solve_stack

    def counted(systems):
        calls.append(len(systems))
        return real(systems)

    monkeypatch.setattr(mk, "_solve_stack", counted)
    return calls


SHAPES = [("point", 4, False), ("point", 6, False), ("soft", 3, False), ("frictionless", 8, False),
          ("point", 3, True)]


@pytest.mark.parametrize("model,k,planar", SHAPES)
def test_sub_stacks_give_the_unsplit_stacks_numbers_to_the_bit(monkeypatch, model, k, planar):
    """A budget of three grasps cuts a stack of 23 into 8 kernel calls: the same margins, internal forces, dual
    wrenches, statuses and iteration counts, and the same ClosureResults (verdicts and certificates), bit for bit."""
    systems = full_rank_grasps(np.random.default_rng(31), model, k, 23, planar)
    whole = mk.solve_margins(systems)
    whole_results = force_closure_group(_fresh(systems))
    assert any(r.force_closure for r in whole_results) and not all(r.force_closure for r in whole_results)

    monkeypatch.setattr(mk, "DENSE_BUDGET", 3 * mk.reduction_bytes(systems[0]) + 1)
    assert mk.substack_size(systems[0]) == 3
    calls = _count_kernel_calls(monkeypatch)
    split = mk.solve_margins(systems)
    assert calls == [3] * 7 + [2]
    for field in ("t", "x", "status", "iterations", "separating"):
        np.testing.assert_array_equal(getattr(split, field), getattr(whole, field), err_msg=field)

    calls.clear()
    split_results = force_closure_group(_fresh(systems))
    assert len(calls) >= 8 and max(calls) <= 3
    for a, b in zip(split_results, whole_results, strict=True):
        _same_result(a, b)


def test_a_grasp_over_the_budget_gets_the_kernels_verdict_from_clarabel(monkeypatch, rng):
    """Budget below one grasp: the kernel is never called, clarabel's margin program decides, with the kernel's verdict,
    its margin to 1e-8 (clarabel is asked for SOLVER_TOL = 1e-11, the kernel certifies ~1e-12; the margins of
    test_margin_kernel agree to the same 1e-8), and a certificate that passes its own check."""
    cases = [sphere_grasp(rng, 40, "point", 0.5), sphere_grasp(rng, 40, "point", 0.1),
             sphere_grasp(rng, 30, "soft", 0.4, 0.01), _hemisphere_grasp(rng, 40)]
    kernel = [force_closure_group(_fresh([s]))[0] for s in cases]  # one shape to a group
    assert [r.force_closure for r in kernel] == [True, True, True, False]
    assert all(r.verified and r.message == "" for r in kernel)

    monkeypatch.setattr(mk, "DENSE_BUDGET", min(mk.reduction_bytes(s) for s in cases) - 1)
    assert all(mk.substack_size(s) == 0 for s in cases)

    def no_kernel(systems):
        raise AssertionError("the kernel was given a grasp over the budget")

    monkeypatch.setattr(mk, "_solve_stack", no_kernel)
    over = mk.solve_margins(cases[:1])
    assert over.status.tolist() == [mk.OVER_BUDGET]
    for s, want in zip(cases, kernel):
        (got,) = force_closure_group(_fresh([s]))
        assert got.force_closure == want.force_closure and got.verified
        assert got.message.startswith(f"margin program: {s.k} contacts exceed the batched kernel's memory budget; "
                                      "solved by clarabel"), got.message
        assert got.rank == want.rank
        np.testing.assert_array_equal(got.singular_values, want.singular_values)
        assert got.margin == pytest.approx(want.margin, abs=1e-8)
        if got.force_closure:
            chk = verify_internal_force(s, got.internal_force)
            assert chk.ok and chk.value == got.margin
            assert np.mean(got.internal_force[s.normal_indices]) == pytest.approx(1.0, abs=1e-9)
        else:
            assert got.margin == 0.0 and got.internal_force is None
            v = got.separating_wrench
            assert verify_separating_wrench(s, v).ok and np.linalg.norm(v) == pytest.approx(1.0)
            # the separation program's ray and the kernel's dual's, to the solvers' accuracy
            assert np.max(np.abs(v - want.separating_wrench)) <= 1e-4


class _RecordingNumpy:
    """numpy, but for the array constructors of margin_kernel, which record the bytes each request asks for."""

    def __init__(self):
        self.requests: list[int] = []

    def __getattr__(self, name):
        return getattr(np, name)

    def _record(self, fn, shape, *args, **kw):
        out = fn(shape, *args, **kw)
        self.requests.append(out.nbytes)
        return out

    def zeros(self, shape, *args, **kw):
        return self._record(np.zeros, shape, *args, **kw)

    def empty(self, shape, *args, **kw):
        return self._record(np.empty, shape, *args, **kw)

    def full(self, shape, *args, **kw):
        return self._record(np.full, shape, *args, **kw)


def test_the_dense_allocation_never_exceeds_the_budget(monkeypatch):
    """40 grasps of 24 point contacts (1.2 MiB of dense arrays each, 48 MiB as one stack) under a 4 MiB budget: no
    array the reduction requests goes beyond the budget, nor does numpy's traced memory over the whole decision
    (but for what each grasp keeps)."""
    systems = full_rank_grasps(np.random.default_rng(32), "point", 24, 40)
    budget = 4 * 2**20
    per_grasp = mk.reduction_bytes(systems[0])
    assert 40 * per_grasp > 8 * budget > 8 * per_grasp
    monkeypatch.setattr(mk, "DENSE_BUDGET", budget)
    recording = _RecordingNumpy()
    monkeypatch.setattr(mk, "np", recording)
    force_closure_group(systems[:2])  # primes the kernel's compilation outside the traced window
    recording.requests.clear()
    fresh = _fresh(systems)
    tracemalloc.start()
    try:
        tracemalloc.reset_peak()
        base = tracemalloc.get_traced_memory()[0]
        results = force_closure_group(fresh)
        peak = tracemalloc.get_traced_memory()[1] - base
    finally:
        tracemalloc.stop()
    assert all(r.verified for r in results)
    kl = mk.substack_size(systems[0]) * systems[0].k * (systems[0].m - systems[0].p) ** 2 * 8
    assert max(recording.requests) == kl  # the Newton block of a full sub-stack, the largest request
    assert kl <= budget
    # beyond the sub-stack's arrays, only what each grasp keeps: its cached grasp maps (G, S G, their scalings: a few
    # p × m arrays) and its result
    kept = len(systems) * 8 * 8 * systems[0].p * systems[0].m
    assert peak <= budget + kept, f"traced peak {peak / 2**20:.1f} MiB over a budget of {budget / 2**20:.0f} MiB"


def test_hundreds_of_contacts_take_bounded_memory(rng):
    """256 point contacts on a sphere with the shipped budget: before, a 1.1 GiB block and 14 s or more of kernel; now
    clarabel's sparse program, a verified certificate, and a traced peak of tens of MiB."""
    s = sphere_grasp(rng, 256, "point", 0.5)
    tracemalloc.start()
    try:
        tracemalloc.reset_peak()
        base = tracemalloc.get_traced_memory()[0]
        (r,) = force_closure_group([s])
        peak = tracemalloc.get_traced_memory()[1] - base
    finally:
        tracemalloc.stop()
    # clarabel's program is O(k²): its dense A (3k + 7) × (3k + 1) and P, the grasp map's SVD; ~20 MiB at k = 256
    assert peak <= 64 * 2**20, f"traced peak {peak / 2**20:.1f} MiB"
    assert r.force_closure and r.verified
    assert r.message == "margin program: 256 contacts exceed the batched kernel's memory budget; solved by clarabel"
    chk = verify_internal_force(s, r.internal_force)
    assert chk.ok and chk.value == r.margin > 0.9
