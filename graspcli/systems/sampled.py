"""Grasps whose contacts come from the object's surface: sampled (``sampling:``) or synthesised.

``run`` takes a ``sampling:`` grasp spec (:func:`graspcli.systems.run` picks it
for a grasp spec without contacts and with ``sampling:``). It samples candidates, keeps the collision-free, force-closure
ones ranked by the first quality metric, and reports the best ``keep`` of them
with the same per-grasp entries as explicit contacts (force closure with its
certificate, every quality metric, forces). With a two-finger hand, every
candidate must also be reached by the jaws and have a collision-free approach
(:mod:`graspcli.sampling.approach`), and kept grasps go down the hand path of
explicit contacts at their chosen gripper pose (:mod:`graspcli.systems.hand_grasp`),
with one profile for the report holding every kept grasp. The kept grasps go
to the numerical core as one stack (:func:`graspcli.systems.contacts.analyze_stack`).
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from graspcli.contact.models import ContactModel
from graspcli.hands.gripper import gripper
from graspcli.quality import HIGHER_IS_BETTER, METRICS
from graspcli.sampling.approach import ApproachChecker, GraspPose
from graspcli.sampling.collision import FingertipChecker
from graspcli.quality.stack import candidate_score
from graspcli.sampling.pipeline import (
    CandidateBatch,
    ContactSpec,
    Evaluation,
    SamplingRequest,
    evaluate_candidates,
    rank,
    sample_candidates,
)
from graspcli.sampling.surfaces import sampling_surface
from graspcli.spec.records import GraspSpec
from graspcli.systems.contacts import analyze_stack, quality_context, report_head, wrench_system
from graspcli.systems.hand_grasp import HandGrasp, describe_hand, place_hand, pose_record, profile_document, profile_grasp
from graspcli.systems.result import SystemResult
from graspcli.tol import chop


def contact_spec(spec: GraspSpec) -> ContactSpec:
    """The contact model of surface contacts, from the spec's ``defaults``."""
    d = spec.defaults
    return ContactSpec(ContactModel(d.model), d.mu, d.mu_torsion)


class _Setup:
    """Everything candidate evaluation needs, built the same way by every chunk."""

    def __init__(self, spec: GraspSpec, seed: int, cli_seed: int | None = None) -> None:
        s = spec.sampling
        self.spec = spec
        self.cli_seed = cli_seed  # --seed: also overrides robust metrics' seed
        self.request = SamplingRequest(s.method, s.fingers, s.candidates, s.keep, seed, s.finger_radius, s.max_draws)
        self.surface = sampling_surface(spec.body, smooth_normals=s.smooth_normals)
        self.contact = contact_spec(spec)
        self.rank_by = spec.quality[0]
        self.metric = METRICS[self.rank_by]
        self.higher_is_better = HIGHER_IS_BETTER.get(self.rank_by, True)
        self.cands = sample_candidates(self.surface, self.request, self.contact)
        # robust metrics and those with evidence or options go grasp by grasp; the rest as a stack
        self.stacked_score = candidate_score(self.rank_by, self.contact.model, self.contact.mu,
                                             self.contact.mu_torsion, spec.cone_edges)
        geometry = self.surface.collision_geometry()
        self.checker = FingertipChecker(geometry, s.finger_radius, inside=getattr(self.surface, "solid_contains", None))
        self.approach = None
        if spec.hand_grasp is not None:  # a two-finger hand: its bodies along the approach
            self.approach = ApproachChecker(gripper(spec.hand_grasp.hand), geometry, s.approaches,
                                            s.approach_distance, s.approach_steps)

    def evaluate(self, lo: int, hi: int) -> Evaluation:
        spec = self.spec
        batch = None if spec.planar else CandidateBatch(spec.center_of_mass, spec.torque_length, self.stacked_score)
        return evaluate_candidates(
            self.cands, self.request, self.contact,
            lambda contacts: wrench_system(spec, contacts),
            self.score,
            self.checker, lo, hi, approach=self.approach, batch=batch,
        )


    def score(self, system) -> float:
        """The ranking metric of a force-closure candidate; NaN (ranked last) where it has no value."""
        ctx = replace(quality_context(self.spec, system, None, self.cli_seed), force_closure=True)
        value = self.metric(ctx)
        return float("nan") if value is None else float(value)


def evaluate_chunk(spec: GraspSpec, lo: int, hi: int, *, seed: int | None = None) -> Evaluation:
    """Evaluate candidates ``lo ≤ i < hi`` of a sampled spec (one chunk of a split run)."""
    s = spec.sampling
    return _Setup(spec, s.seed if seed is None else int(seed), seed).evaluate(lo, hi)


def run(spec: GraspSpec, *, command: str = "analyze", seed: int | None = None,
        evaluations: list[Evaluation] | None = None) -> SystemResult:
    """The result of a ``sampling:`` grasp spec (with a hand: and its profile).

    ``evaluations`` are the results of :func:`evaluate_chunk` over a split of
    the candidates (in any order); without them every candidate is evaluated
    here. Either way the report is the same.
    """
    s = spec.sampling
    used_seed = s.seed if seed is None else int(seed)
    setup = _Setup(spec, used_seed, seed)
    if evaluations is None:
        evaluations = [setup.evaluate(0, setup.cands.n)]
    sel = rank(setup.cands, evaluations, setup.request, setup.contact, setup.higher_is_better)
    report = report_head(spec, command)
    systems = [wrench_system(spec, contacts) for contacts in sel.contacts]
    held = []  # with a hand: each kept grasp's profile record and object pose
    if setup.approach is None:
        grasps = analyze_stack(spec, systems, command=command, seed=seed)
    else:
        poses = [setup.approach.pose(system.contacts, angle) for system, angle in zip(systems, sel.approaches)]
        hands = [place_hand(replace(spec.hand_grasp, object_pose=pose.object_pose), system, pose.placements)
                 for system, pose in zip(systems, poses)]
        grasps = analyze_stack(spec, systems, command=command, limits=[hg.force_limits() for hg in hands], seed=seed)
        for entry, pose, hg in zip(grasps, poses, hands):
            held.append((_hand_entry(entry, hg, pose, setup.approach, command), pose.object_pose))
    # the stacked scores rank the candidates; the kept ones report their own grasp's value (the same to rounding)
    scores = [setup.score(system) for system in systems] if setup.stacked_score is not None else sel.scores
    for entry, cand, value in zip(grasps, sel.kept, scores):
        entry["candidate"] = cand
        entry["rank_score"] = value
    report["grasps"] = grasps
    report["sampling"] = {
        "method": s.method,
        "fingers": s.fingers,
        "candidates": s.candidates,
        "keep": s.keep,
        "seed": used_seed,
        "finger_radius": s.finger_radius,
        "smooth_normals": s.smooth_normals,
        "contact": {"model": spec.defaults.model, "mu": spec.defaults.mu, "mu_torsion": spec.defaults.mu_torsion},
        "rank_metric": setup.rank_by,
        "rank_order": "descending" if setup.higher_is_better else "ascending",
        "counts": dict(sel.counts),
    }
    profile = None
    if setup.approach is not None:
        g = setup.approach.gripper
        report["sampling"]["gripper"] = {
            "hand": spec.hand_grasp.hand.name,
            "approaches": s.approaches,
            "approach_distance": s.approach_distance,
            "approach_steps": s.approach_steps,
            "open_joints": [chop(q).tolist() for q in g.open_joints],
            "opening": g.opening,
            "closing_axis": chop(g.closing).tolist(),
            "approach_axis": chop(g.approach).tolist(),
            "centre": chop(g.centre).tolist(),
        }
        profile = profile_document(report, spec.hand_grasp, held[0][1] if held else None, [r for r, _ in held])
    if sel.candidates.n < s.candidates:
        report["warnings"].append(
            f"antipodal sampling found {sel.candidates.n} of {s.candidates} candidates in {sel.candidates.draws} draws "
            "(few antipodal pairs at this mu); raise sampling.max_draws or mu"
        )
    if not grasps:
        report["warnings"].append(f"no force-closure grasp among {sel.counts['tried']} candidates")
    doubtful = [g["id"] for g in grasps if g.get("force_closure") is False]
    if doubtful:  # the exact test with certificates overrules the ranking stage; say so
        report["warnings"].append(f"grasps {doubtful} were ranked as force closure but the certified test says not")
    return SystemResult(report, profile=profile)


def _hand_entry(entry: dict, hg: HandGrasp, pose: GraspPose, approach: ApproachChecker, command: str) -> dict:
    """Complete a kept grasp taken by the gripper at its chosen pose; return its profile record.

    Adds the entry's ``hand``, ``grasp_properties`` and ``approach`` blocks
    (the hand path of explicit contacts, :func:`describe_hand`).
    """
    setpoints = describe_hand(entry, hg, command)
    block = approach_record(pose, approach)
    entry["approach"] = block
    return profile_grasp(entry, hg, setpoints, {"object_pose": block["object_pose"], "approach": {
        "angle": block["angle"], "direction": block["direction"], "distance": block["distance"]}})


def approach_record(pose: GraspPose, approach: ApproachChecker) -> dict:
    """The report's ``approach`` block of a sampled grasp with a hand."""
    block = {
        "angle": pose.angle,
        "index": pose.angle_index,
        "direction": chop(pose.direction).tolist(),
        "closing_axis": chop(pose.closing).tolist(),
        "object_pose": pose_record(pose.object_pose),
        "palm_pose": pose_record(pose.palm_pose),
        "distance": float(approach.offsets[-1]),
        "steps": len(approach.offsets) - 1,
        "clearance": {"distance": pose.clearance if np.isfinite(pose.clearance) else None,
                      "body": pose.clearance_body or None, "fingers": pose.clearance_at or None,
                      "offset": pose.clearance_offset},
        "blocked": [{"index": b.angle_index, "angle": float(approach.angles[b.angle_index]), "body": b.body,
                     "fingers": b.fingers, "offset": b.offset} for b in pose.blocked],
    }
    if pose.palm_offset != 0.0:  # the palm moved along the approach so that the fingertips reach
        block["palm_offset"] = pose.palm_offset
    return block
