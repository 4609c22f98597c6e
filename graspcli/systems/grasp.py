"""Grasps with explicit contacts: spec → wrench system → closure, quality, forces → SystemResult.

Sampled and synthesised grasps (no ``contacts:`` in the spec) are
:mod:`graspcli.systems.sampled` and :mod:`graspcli.systems.synthesized`;
:func:`graspcli.systems.run` picks the module. All three build their entries
with the shared helpers of :mod:`graspcli.systems.contacts`.

:func:`run_many` takes many explicit-contact specs at once (a unit of work
of the batch driver) and sends all their grasps through closure, quality and
forces as one stack.
"""
from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

from graspcli.spec.records import GraspSpec
from graspcli.systems.contacts import GraspJob, analyze_jobs, report_head, wrench_system
from graspcli.systems.result import SystemResult

if TYPE_CHECKING:
    from graspcli.systems.hand_grasp import HandGrasp


def _job(spec: GraspSpec, seed: int | None) -> tuple[GraspJob, HandGrasp | None]:
    system = wrench_system(spec, spec.contacts)
    if spec.hand_grasp is None:
        return GraspJob(spec, system, None, seed), None
    from graspcli.systems.hand_grasp import place_hand  # the hands' kinematics load for a hand grasp only

    hand = place_hand(spec.hand_grasp, system)
    return GraspJob(spec, system, hand.force_limits() if hand else None, seed), hand


def _result(spec: GraspSpec, entry: dict, hand: HandGrasp | None, command: str) -> SystemResult:
    report = report_head(spec, command)
    report["grasps"] = [entry]
    if hand is None:
        return SystemResult(report, profile=None)
    from graspcli.systems.hand_grasp import attach_hand

    return SystemResult(report, profile=attach_hand(report, entry, hand, command))


def run(spec: GraspSpec, *, command: str = "analyze", seed: int | None = None) -> SystemResult:
    """The result of a grasp spec with explicit contacts (contract §4); a hand's profile with it."""
    job, hand = _job(spec, seed)
    entry = analyze_jobs([job], command=command)[0]
    return _result(spec, entry, hand, command)


def run_many(specs: Sequence[GraspSpec], *, command: str = "analyze",
             seeds: Sequence[int | None] | None = None) -> list[SystemResult]:
    """``[run(s, command=command, seed=seed) for s, seed in zip(specs, seeds)]``, computed as one stack.

    Every spec must be a grasp spec with explicit contacts. Their grasps go
    through force closure, quality and forces together
    (:func:`graspcli.systems.contacts.analyze_jobs`, which groups them by
    shape), so each stage runs once over the unit rather than once per spec;
    each result is the one :func:`run` gives for its spec alone. Should the
    stacked pass raise (one spec's input error, say), the specs are run one
    at a time, so the exception is the one the first failing spec raises
    under :func:`run`.

    Parameters
    ----------
    specs : sequence of GraspSpec, length n
    command : str
        ``analyze`` or ``optimize``.
    seeds : sequence of (int or None), length n, optional
        Per spec, the command line's ``--seed`` (robust metrics); None for all.

    Returns
    -------
    list of SystemResult, length n, in input order.

    Raises
    ------
    ValueError
        A spec without explicit contacts, or ``seeds`` of another length.
    """
    specs = list(specs)
    seeds = [None] * len(specs) if seeds is None else list(seeds)
    if len(seeds) != len(specs):
        raise ValueError(f"seeds: expected {len(specs)} entries (one per spec), got {len(seeds)}")
    for spec in specs:
        if spec.system != "grasp" or spec.contacts is None:
            raise ValueError(f"run_many: {spec.name!r} is not a grasp spec with explicit contacts")
    try:
        placed = [_job(spec, seed) for spec, seed in zip(specs, seeds)]
        entries = analyze_jobs([job for job, _ in placed], command=command, ids=[0] * len(specs))
        return [_result(spec, entry, hand, command) for spec, entry, (_, hand) in zip(specs, entries, placed)]
    except Exception:  # noqa: BLE001 - re-raised below by the spec that fails on its own
        return [run(spec, command=command, seed=seed) for spec, seed in zip(specs, seeds)]
