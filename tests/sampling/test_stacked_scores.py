"""Candidates scored as one stack: the same closed set and the per-candidate scores (to rounding)."""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.geometry import Sphere
from graspcli.quality import METRICS, QualityContext
from graspcli.quality.stack import candidate_score
from graspcli.sampling.pipeline import CandidateBatch, ContactSpec, SamplingRequest, evaluate_candidates, sample_candidates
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
    np.testing.assert_allclose(many.scores, one.scores, rtol=1e-12, atol=1e-15)
    assert len(one.closed) > 0


def test_metric_without_stacked_form():
    assert candidate_score("robust_epsilon_l1", "soft", 0.5, 0.01, 8) is None
