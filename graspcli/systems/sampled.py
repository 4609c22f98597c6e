"""Grasps whose contacts come from the object's surface: sampled (``sampling:``) or synthesised.

``run`` is the contact-free branch of :func:`graspcli.systems.grasp.run`. For a
``sampling:`` spec it samples candidates, keeps the collision-free, force-closure
ones ranked by the first quality metric, and reports the best ``keep`` of them
with the same per-grasp entries as explicit contacts (force closure with its
certificate, every quality metric, forces). A ``synthesis:`` spec goes to
:mod:`graspcli.systems.synthesized`.
"""
from __future__ import annotations

from graspcli.contact.models import ContactModel
from graspcli.quality import HIGHER_IS_BETTER, METRICS, QualityContext
from graspcli.sampling.pipeline import ContactSpec, SamplingRequest, select_grasps
from graspcli.sampling.surfaces import sampling_surface
from graspcli.spec.records import GraspSpec
from graspcli.systems.grasp import analyze_contacts, report_head, wrench_system


def contact_spec(spec: GraspSpec) -> ContactSpec:
    """The contact model of surface contacts, from the spec's ``defaults``."""
    d = spec.defaults
    return ContactSpec(ContactModel(d.model), d.mu, d.mu_torsion)


def run(spec: GraspSpec, *, command: str = "analyze", seed: int | None = None) -> dict:
    """The report body of a ``sampling:`` or ``synthesis:`` grasp spec."""
    if spec.sampling is None:
        from graspcli.systems import synthesized

        return synthesized.run(spec, command=command, seed=seed)
    s = spec.sampling
    used_seed = s.seed if seed is None else int(seed)
    request = SamplingRequest(s.method, s.fingers, s.candidates, s.keep, used_seed, s.finger_radius, s.max_draws)
    surface = sampling_surface(spec.body, smooth_normals=s.smooth_normals)
    rank_by = spec.quality[0]
    metric = METRICS[rank_by]

    def system_of(contacts):
        return wrench_system(spec, contacts)

    def score(system) -> float:
        return metric(QualityContext(system, spec.cone_edges, True))

    sel = select_grasps(surface, request, contact_spec(spec), system_of, score, HIGHER_IS_BETTER.get(rank_by, True))
    report = report_head(spec, command)
    grasps = []
    for rank, (cand, contacts, value) in enumerate(zip(sel.kept, sel.contacts, sel.scores)):
        entry = analyze_contacts(spec, wrench_system(spec, contacts), command=command, grasp_id=rank)
        entry["candidate"] = cand
        entry["rank_score"] = value
        grasps.append(entry)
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
        "rank_metric": rank_by,
        "rank_order": "descending" if HIGHER_IS_BETTER.get(rank_by, True) else "ascending",
        "counts": dict(sel.counts),
    }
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
    return report
