"""Candidate pipeline: sample → collision-free → (gripper approach) → force closure → score → keep the best.

:func:`select_grasps` is the numerical core of ``analyze`` on a ``sampling:``
spec. It knows nothing of specs or reports: it takes a surface, the contact
model and a scoring function, and returns the kept grasps with the counts that
explain them. The same arguments (and seed) always give the same selection.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from graspcli.closure import force_closure
from graspcli.contact.models import Contact, ContactModel
from graspcli.sampling.approach import BLOCKED, UNREACHED, ApproachChecker
from graspcli.sampling.collision import FingertipChecker
from graspcli.sampling.samplers import METHODS, CandidateSet, antipodal_candidates, surface_candidates
from graspcli.sampling.screen import closure_screen
from graspcli.sampling.surfaces import SamplingSurface
from graspcli.typed import FloatArray
from graspcli.wrench.system import WrenchSystem


@dataclass(frozen=True)
class ContactSpec:
    """The contact model every sampled contact gets (from the spec's ``defaults``)."""

    model: ContactModel = ContactModel.POINT
    mu: float = 0.5
    mu_torsion: float = 0.0


@dataclass(frozen=True)
class SamplingRequest:
    """What to sample (the ``sampling:`` section, resolved).

    Attributes
    ----------
    method : str
        ``antipodal`` or ``surface``.
    fingers : int
        Contacts per grasp k.
    candidates : int
        Grasps to try n.
    keep : int
        Best grasps to keep.
    seed : int
    finger_radius : float
        Fingertip sphere radius r [m]; 0 for point fingers.
    max_draws : int or None
        Antipodal: first contacts to draw at most (default 20 n).
    """

    method: str
    fingers: int
    candidates: int
    keep: int
    seed: int
    finger_radius: float
    max_draws: int | None = None


@dataclass(frozen=True)
class Selection:
    """The grasps kept, best first, and how the candidates fared.

    Attributes
    ----------
    candidates : CandidateSet
    kept : tuple of int
        Candidate indices, best first (ties by candidate index).
    scores : tuple of float
        The ranking metric of each kept grasp.
    contacts : tuple of tuple of Contact
        The kept grasps' contacts.
    counts : dict
        ``tried`` (candidates sampled), ``rejected_collision``,
        ``not_force_closure``, ``force_closure``, ``kept``; for antipodal
        sampling also ``draws`` and ``rejected_antipodal``; with a gripper
        also ``rejected_reach`` and ``rejected_approach``. ``screened`` says
        how many closure verdicts came from :func:`closure_screen`.
    approaches : tuple of int or None
        With a gripper: the approach angle index of each kept grasp.
    """

    candidates: CandidateSet
    kept: tuple[int, ...]
    scores: tuple[float, ...]
    contacts: tuple[tuple[Contact, ...], ...]
    counts: dict = field(default_factory=dict)
    approaches: tuple[int, ...] | None = None


def sample_candidates(surface: SamplingSurface, request: SamplingRequest, contact: ContactSpec, seed: int | None = None) -> CandidateSet:
    """Run the requested sampler with ``seed`` (default: the request's)."""
    if request.method not in METHODS:
        raise ValueError(f"unknown sampling method {request.method!r}; expected one of {', '.join(METHODS)}")
    rng = np.random.default_rng(request.seed if seed is None else seed)
    if request.method == "surface":
        return surface_candidates(surface, rng, request.candidates, request.fingers)
    return antipodal_candidates(surface, rng, request.candidates, request.fingers, contact.mu, request.max_draws)


def make_contacts(points: FloatArray, normals: FloatArray, contact: ContactSpec) -> tuple[Contact, ...]:
    """One grasp's (k, 3) points and inward normals as contacts of the given model."""
    return tuple(Contact(p, n, contact.model, contact.mu, contact.mu_torsion) for p, n in zip(points, normals))


@dataclass(frozen=True)
class Evaluation:
    """How candidates ``lo ≤ i < hi`` fared: the unit of work of a chunked run.

    Attributes
    ----------
    lo, hi : int
        The candidate range evaluated.
    free : int
        Collision-free candidates in the range.
    closed : tuple of int
        Force-closure candidates (indices into the whole candidate set).
    scores : tuple of float
        The ranking metric of each of ``closed``; NaN where it has no value,
        or where a stacked metric showed the candidate cannot be among the
        best ``keep`` of this range (so of the whole set): both rank last.
    screened : int
        Verdicts the fast screen decided.
    unreached, blocked : int
        With a gripper: collision-free candidates whose fingertips the jaws
        cannot reach, and reached ones whose every approach angle collides.
    approaches : tuple of int or None
        With a gripper: the approach angle index of each of ``closed``; None
        when no approach was checked.
    """

    lo: int
    hi: int
    free: int
    closed: tuple[int, ...]
    scores: tuple[float, ...]
    screened: int
    unreached: int = 0
    blocked: int = 0
    approaches: tuple[int, ...] | None = None


@dataclass(frozen=True)
class CandidateBatch:
    """What scoring candidates as one stack needs besides the contacts (see :mod:`graspcli.sampling.stacked`).

    Attributes
    ----------
    reference_point : (3,) float
        Torque reference point of every candidate's wrench system [m].
    torque_length : float
        λ of every candidate's wrench system [m].
    score_maps : callable or None
        The ranking metric of a stack of candidates, ``score_maps(Gr, sv, keep)
        -> (n,) values`` from their torque-scaled grasp maps Gr (n, p, m) and the
        (n, p) singular values of their scaled maps, when it has such a form
        (``min_singular``, ``isotropy``, ``epsilon_l1``, ...); otherwise None
        and each force-closure candidate is scored through its wrench system.
        ``keep`` is the number of grasps the ranking keeps: a value may be NaN
        (ranked last) where the metric has shown that the candidate cannot be
        among the best ``keep`` of the stack, hence of any stack holding it
        (see :func:`graspcli.quality.stack.candidate_score`).
    """

    reference_point: FloatArray
    torque_length: float
    score_maps: Callable[[FloatArray, FloatArray, int], FloatArray] | None = None


def _evaluate_stacked(cands, contact, system_of, score, batch: CandidateBatch, lo, free, keep: int):
    """Closure and score of the collision-free candidates as arrays: (closed, scores, screened)."""
    from graspcli.sampling import stacked

    idx = lo + np.flatnonzero(free)
    pts, nrm = cands.points[idx], cands.normals[idx]
    Gr, Gs = stacked.grasp_maps(pts, nrm, contact.model, batch.reference_point, batch.torque_length)
    sv = stacked.singular_values(Gs)
    verdict = stacked.screen(pts, nrm, contact.model, contact.mu, sv)
    screened = int(np.count_nonzero(verdict != stacked.UNDECIDED))
    systems: dict[int, WrenchSystem] = {}
    for j in np.flatnonzero(verdict == stacked.UNDECIDED):
        system = systems[j] = system_of(make_contacts(pts[j], nrm[j], contact))
        verdict[j] = stacked.CLOSED if force_closure(system).force_closure else stacked.NOT_CLOSED
    sel = np.flatnonzero(verdict == stacked.CLOSED)
    if batch.score_maps is not None:
        values = [float(v) for v in batch.score_maps(Gr[sel], sv[sel], keep)]
    else:
        values = [float(score(systems[j] if j in systems else system_of(make_contacts(pts[j], nrm[j], contact))))
                  for j in sel]
    return [int(i) for i in idx[sel]], values, screened


def evaluate_candidates(
    cands: CandidateSet,
    request: SamplingRequest,
    contact: ContactSpec,
    system_of: Callable[[tuple[Contact, ...]], WrenchSystem],
    score: Callable[[WrenchSystem], float],
    checker: FingertipChecker,
    lo: int = 0,
    hi: int | None = None,
    approach: ApproachChecker | None = None,
    batch: CandidateBatch | None = None,
) -> Evaluation:
    """Collision check, gripper approach, force closure and score of candidates ``lo ≤ i < hi``.

    Each candidate is judged on its own, so evaluating the candidates in any
    split and concatenating the :class:`Evaluation` records gives exactly
    what one pass gives. With ``approach`` (a two-finger hand), a
    collision-free pair must also be reached by the jaws and have a
    collision-free approach angle (:mod:`graspcli.sampling.approach`).
    With ``batch`` (and no hand), the collision-free candidates' grasp maps,
    closure screen and (where the metric allows) scores are computed as one stack
    (:mod:`graspcli.sampling.stacked`); the verdicts are the same, the scores
    agree to rounding.
    """
    hi = cands.n if hi is None else min(int(hi), cands.n)
    lo = min(max(int(lo), 0), hi)
    free = checker.collision_free(cands.points[lo:hi], cands.tip_normals[lo:hi])
    if batch is not None and approach is None and cands.points.shape[-1] == 3:
        closed_s, scores_s, screened_s = _evaluate_stacked(cands, contact, system_of, score, batch, lo, free, request.keep)
        return Evaluation(lo, hi, int(np.count_nonzero(free)), tuple(closed_s), tuple(scores_s), screened_s)
    closed, scores, screened = [], [], 0
    angles: list[int] = []
    unreached = blocked = 0
    for j in np.flatnonzero(free):
        i = lo + int(j)
        contacts = make_contacts(cands.points[i], cands.normals[i], contact)
        if approach is not None:
            verdict_a = approach.check(contacts)
            if verdict_a.status == UNREACHED:
                unreached += 1
                continue
            if verdict_a.status == BLOCKED:
                blocked += 1
                continue
        system = system_of(contacts)
        verdict = closure_screen(system)
        if verdict is None:
            verdict = force_closure(system).force_closure
        else:
            screened += 1
        if verdict:
            closed.append(i)
            scores.append(float(score(system)))
            if approach is not None:
                angles.append(int(verdict_a.angle_index))
    return Evaluation(lo, hi, int(np.count_nonzero(free)), tuple(closed), tuple(scores), screened,
                      unreached, blocked, tuple(angles) if approach is not None else None)


def rank(
    cands: CandidateSet,
    evaluations: list[Evaluation] | tuple[Evaluation, ...],
    request: SamplingRequest,
    contact: ContactSpec,
    higher_is_better: bool,
) -> Selection:
    """Keep the best ``request.keep`` force-closure grasps of all evaluations.

    Raises
    ------
    ValueError
        If the evaluations do not cover every candidate exactly once.
    """
    evs = sorted(evaluations, key=lambda e: e.lo)
    covered = 0
    for e in evs:
        if e.lo != covered:
            raise ValueError(f"candidate evaluations leave a gap or overlap at {covered} (next starts at {e.lo})")
        covered = e.hi
    if covered != cands.n:
        raise ValueError(f"candidate evaluations cover {covered} of {cands.n} candidates")
    closed = [i for e in evs for i in e.closed]
    scores = [v for e in evs for v in e.scores]
    gripper = bool(evs) and all(e.approaches is not None for e in evs)
    angles = [k for e in evs for k in e.approaches] if gripper else []
    n_free = sum(e.free for e in evs)
    n_unreached, n_blocked = sum(e.unreached for e in evs), sum(e.blocked for e in evs)
    sign = -1.0 if higher_is_better else 1.0
    # a metric that cannot be evaluated (NaN) ranks last, never at random
    order = sorted(range(len(closed)), key=lambda j: (np.isnan(scores[j]), sign * np.nan_to_num(scores[j]), closed[j]))
    order = order[: request.keep]
    kept = tuple(closed[j] for j in order)
    counts = {
        "tried": cands.n,
        "rejected_collision": cands.n - n_free,
        "not_force_closure": n_free - n_unreached - n_blocked - len(closed),
        "force_closure": len(closed),
        "kept": len(kept),
        "screened": sum(e.screened for e in evs),
    }
    if cands.method == "antipodal":
        counts["draws"] = cands.draws
        counts["rejected_antipodal"] = cands.rejected_antipodal
    if gripper:
        counts["rejected_reach"] = n_unreached
        counts["rejected_approach"] = n_blocked
    return Selection(
        candidates=cands,
        kept=kept,
        scores=tuple(scores[j] for j in order),
        contacts=tuple(make_contacts(cands.points[i], cands.normals[i], contact) for i in kept),
        counts=counts,
        approaches=tuple(angles[j] for j in order) if gripper else None,
    )


def select_grasps(
    surface: SamplingSurface,
    request: SamplingRequest,
    contact: ContactSpec,
    system_of: Callable[[tuple[Contact, ...]], WrenchSystem],
    score: Callable[[WrenchSystem], float],
    higher_is_better: bool,
    *,
    seed: int | None = None,
    approach: ApproachChecker | None = None,
    batch: CandidateBatch | None = None,
) -> Selection:
    """Sample, drop colliding grasps, decide force closure, rank by ``score``, keep the best.

    Parameters
    ----------
    system_of
        Builds a grasp's wrench system (reference point, λ, load) from its contacts.
    score
        The ranking metric of a force-closure grasp (the spec's first quality metric).
    higher_is_better
        Ranking direction of ``score``.
    seed
        Overrides ``request.seed`` (the command line's ``--seed``).
    approach
        A two-finger hand's approach check (built on ``surface``'s collision geometry).
    batch
        Score the candidates as one stack (:class:`CandidateBatch`).
    """
    cands = sample_candidates(surface, request, contact, seed)
    checker = FingertipChecker(surface.collision_geometry(), request.finger_radius,
                               inside=getattr(surface, "solid_contains", None))
    ev = evaluate_candidates(cands, request, contact, system_of, score, checker, approach=approach, batch=batch)
    return rank(cands, [ev], request, contact, higher_is_better)
