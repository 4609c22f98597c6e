"""Grasps with explicit contacts: spec → wrench system → closure, quality, forces → SystemResult.

Sampled and synthesised grasps (no ``contacts:`` in the spec) are
:mod:`graspcli.systems.sampled` and :mod:`graspcli.systems.synthesized`;
:func:`graspcli.systems.run` picks the module. All three build their entries
with the shared helpers of :mod:`graspcli.systems.contacts`.
"""
from __future__ import annotations

from graspcli.spec.records import GraspSpec
from graspcli.systems.contacts import analyze_contacts, report_head, wrench_system
from graspcli.systems.hand_grasp import attach_hand, place_hand
from graspcli.systems.result import SystemResult


def run(spec: GraspSpec, *, command: str = "analyze", seed: int | None = None) -> SystemResult:
    """The result of a grasp spec with explicit contacts (contract §4); a hand's profile with it."""
    system = wrench_system(spec, spec.contacts)
    hand = place_hand(spec.hand_grasp, system) if spec.hand_grasp is not None else None
    entry = analyze_contacts(spec, system, command=command, limits=hand.force_limits() if hand else None, seed=seed)
    report = report_head(spec, command)
    report["grasps"] = [entry]
    profile = attach_hand(report, entry, hand, command) if hand is not None else None
    return SystemResult(report, profile=profile)
