"""ε of a stack ranked by its best few: upper bounds that hold, the same best ``keep``, ties and zeros kept."""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.quality.wrench_space import epsilon_l1_stack, epsilon_l1_top, epsilon_upper_bounds, hull_epsilon


def _sets(n: int, seed: int = 0) -> np.ndarray:
    """(n, 14, 6) point sets: most around the origin, some pushed off it (ε = 0)."""
    rng = np.random.default_rng(seed)
    W = rng.normal(size=(n, 14, 6)) * rng.uniform(0.2, 2.0, size=(n, 1, 6))
    W[::7] += 3.0  # the origin outside: ε = 0
    return W


def _best(values: np.ndarray, keep: int) -> list[int]:
    """Indices of the best ``keep`` (largest first, NaN last, ties by index), as the candidate ranking orders them."""
    return sorted(range(len(values)), key=lambda j: (np.isnan(values[j]), -np.nan_to_num(values[j]), j))[:keep]


def test_upper_bounds_hold():
    W = _sets(60)
    bound = epsilon_upper_bounds(W)
    exact = np.array([hull_epsilon(w) for w in W])
    assert np.all(bound >= exact - 1e-12)
    assert np.all(bound >= 0.0)
    assert np.any(exact > 0) and np.any(exact == 0)


@pytest.mark.parametrize("keep", [1, 5, 20, 59, 60, 200])
def test_top_gives_the_same_best_and_their_exact_values(keep):
    W = _sets(60, seed=1)
    every = epsilon_l1_stack(W)
    top = epsilon_l1_top(W, keep)
    measured = np.isfinite(top)
    np.testing.assert_array_equal(top[measured], every[measured])
    assert _best(top, keep) == _best(every, keep)
    if keep < 60:
        assert np.all(every[~measured] < np.sort(every)[::-1][keep - 1])


def test_ties_and_zeros_are_never_dropped():
    """Identical sets tie exactly; sets off the origin all have ε = 0: the index decides, so none may be left out."""
    W = _sets(10, seed=2)
    W = np.concatenate([W[3:4].repeat(6, axis=0), W, np.full((5, 14, 6), 1.0) + W[:5] * 0.01])
    every = epsilon_l1_stack(W)
    for keep in (1, 3, 6, 8, 12):
        assert _best(epsilon_l1_top(W, keep), keep) == _best(every, keep)
    zeros = np.full((8, 14, 6), 2.0) + _sets(8, seed=3) * 0.1  # every ε is 0
    assert np.all(epsilon_l1_top(zeros, 3) == 0.0)


def test_keep_zero_measures_nothing():
    assert np.isnan(epsilon_l1_top(_sets(4), 0)).all()
