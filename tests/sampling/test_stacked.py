"""Candidates as one stack: the per-candidate grasp maps, screen verdicts and scores."""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.contact.models import Contact, ContactModel
from graspcli.sampling import stacked
from graspcli.sampling.screen import closure_screen
from graspcli.wrench.system import WrenchSystem


@pytest.mark.parametrize("model,k", [("soft", 2), ("point", 3), ("point", 2), ("frictionless", 7), ("soft-linear", 2)])
def test_stack_matches_systems(model, k):
    rng = np.random.default_rng(5)
    n = 120
    P = rng.normal(size=(n, k, 3))
    N = -P + 0.3 * rng.normal(size=(n, k, 3))
    if k == 2:  # nearly antipodal pairs, so that the screen decides some of them
        N[:, 1] = -N[:, 0] + 0.05 * rng.normal(size=(n, 3))
        P[:, 1] = P[:, 0] + N[:, 0]  # the second contact across the body, along the first normal
    ref, lam, mu = np.array([0.1, 0.0, 0.0]), 0.7, 0.6
    G = stacked.scaled_grasp_maps(P, N, ContactModel(model), ref, lam)
    sv = stacked.singular_values(G)
    verdicts = stacked.screen(P, N, ContactModel(model), mu, sv)
    for i in range(n):
        s = WrenchSystem(tuple(Contact(p, q, model, mu, 0.01) for p, q in zip(P[i], N[i])), np.zeros(6), ref, lam)
        np.testing.assert_allclose(G[i], s.scaled_grasp_map, rtol=0, atol=1e-14 * max(1.0, np.abs(G[i]).max()))
        want = closure_screen(s)
        assert verdicts[i] == (stacked.UNDECIDED if want is None else int(want))
    if model in ("soft", "soft-linear"):
        assert np.any(verdicts == stacked.CLOSED)
