"""The clarabel adapter's numpy CSC matrices have scipy.sparse's exact layout, so clarabel sees the same input."""
from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from graspcli.conic.clarabel_ import CSC


@pytest.mark.parametrize("seed", range(20))
def test_the_layout_is_scipys(seed):
    rng = np.random.default_rng(seed)
    m, n = rng.integers(1, 12, 2)
    M = rng.normal(size=(m, n))
    M[rng.random((m, n)) < 0.5] = 0.0
    M[0, 0] = -0.0 if seed % 2 else M[0, 0]  # a negative zero is a zero
    for dense, ref in ((M, sp.csc_matrix(M)), (np.triu(M[:n, :n]) if m >= n else np.triu(M[:m, :m]), None)):
        ref = ref if ref is not None else sp.triu(sp.csc_matrix(dense), format="csc")
        ours = CSC(dense)
        assert ours.shape == ref.shape
        np.testing.assert_array_equal(ours.data, ref.data)
        np.testing.assert_array_equal(ours.indices, ref.indices)
        np.testing.assert_array_equal(ours.indptr, ref.indptr)


def test_an_all_zero_matrix_has_no_entries():
    ours = CSC(np.zeros((3, 2)))
    assert ours.data.size == 0 and list(ours.indptr) == [0, 0, 0] and ours.shape == (3, 2)
