"""Candidates scored as one stack: the same closed set and the per-candidate scores (to rounding)."""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.geometry import Sphere
from graspcli.quality import METRICS, QualityContext
from graspcli.quality.stack import candidate_score
from graspcli.sampling.pipeline import (CandidateBatch, ContactSpec, SamplingRequest, evaluate_candidates, rank,
                                       sample_candidates)
from graspcli.sampling.surfaces import sampling_surface
from graspcli.wrench.system import WrenchSystem


class _AllFree:
    def collision_free(self, points, normals):
        return np.ones(points.shape[0], dtype=bool)


@pytest.mark.parametrize("metric", ["min_singular", "isotropy", "epsilon_l1"])
@pytest.mark.parametrize("model", ["soft", "point"])
def test_stacked_evaluation_equals_per_candidate(metric, model):
    surface = sampling_surface(Sphere(0.05))
    request = SamplingRequest("surface", 3 if model == "point" else 2, 80, 10, 4, 0.0)
    contact = ContactSpec(model, 0.7, 0.004)
    cands = sample_candidates(surface, request, contact)
    com, lam = np.zeros(3), 0.05
    w = np.array([0, 0, -1.0, 0, 0, 0])

    def system_of(cs):
        return WrenchSystem(cs, w, com, lam)

    def score(system):
        return METRICS[metric](QualityContext(system, 8, True))

    one = evaluate_candidates(cands, request, contact, system_of, score, _AllFree())
    batch = CandidateBatch(com, lam, candidate_score(metric, contact.model, contact.mu, contact.mu_torsion, 8))
    many = evaluate_candidates(cands, request, contact, system_of, score, _AllFree(), batch=batch)
    assert many.closed == one.closed
    assert many.screened == one.screened
    assert many.free == one.free
    mine, theirs = np.array(many.scores), np.array(one.scores)
    measured = np.isfinite(mine)  # NaN: shown to rank below the best `keep` without being measured
    np.testing.assert_allclose(mine[measured], theirs[measured], rtol=1e-12, atol=1e-15)
    if not measured.all():
        assert np.max(theirs[~measured]) < np.sort(theirs)[::-1][request.keep - 1]
    best_one = rank(cands, [one], request, contact, True)
    best_many = rank(cands, [many], request, contact, True)
    assert best_many.kept == best_one.kept
    np.testing.assert_allclose(best_many.scores, best_one.scores, rtol=1e-12, atol=1e-15)
    assert len(one.closed) > request.keep


def test_epsilon_ranking_measures_fewer_candidates_than_it_ranks():
    """Ranked by ε with keep 10 of 80 soft two-finger candidates, some are never measured, and the kept are the same."""
    surface = sampling_surface(Sphere(0.05))
    request = SamplingRequest("surface", 2, 80, 10, 4, 0.0)
    contact = ContactSpec("soft", 0.7, 0.004)
    cands = sample_candidates(surface, request, contact)
    score = candidate_score("epsilon_l1", contact.model, contact.mu, contact.mu_torsion, 8)
    every = CandidateBatch(np.zeros(3), 0.05, lambda Gr, sv, keep: score(Gr, sv))
    top = CandidateBatch(np.zeros(3), 0.05, score)
    system_of = lambda cs: WrenchSystem(cs, np.zeros(6), np.zeros(3), 0.05)  # noqa: E731
    a = evaluate_candidates(cands, request, contact, system_of, None, _AllFree(), batch=every)
    b = evaluate_candidates(cands, request, contact, system_of, None, _AllFree(), batch=top)
    assert np.isnan(b.scores).any() and not np.isnan(a.scores).any()
    assert rank(cands, [b], request, contact, True).kept == rank(cands, [a], request, contact, True).kept


def test_metric_without_stacked_form():
    assert candidate_score("robust_epsilon_l1", "soft", 0.5, 0.01, 8) is None
