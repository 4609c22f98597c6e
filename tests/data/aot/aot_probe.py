"""Kernels for the ahead-of-time tests: an FMA-contractible loop through an inlined helper, a tuple result."""
import numpy as np

from graspcli.kernel_cache import njit


@njit(cache=True, error_model="numpy", fastmath={"contract"}, inline="always")
def _axpy(a, x, y):
    return a * x + y


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def horner(c, x):
    """The polynomial with coefficients ``c`` (highest first) at each ``x``: a multiply-add chain."""
    out = np.empty_like(x)
    for i in range(x.shape[0]):
        acc = 0.0
        for j in range(c.shape[0]):
            acc = _axpy(acc, x[i], c[j])
        out[i] = acc
    return out


@njit(cache=True)
def split_sum(x, k):
    """The sum of the first ``k`` entries, and a copy of the rest."""
    return x[:k].sum(), x[k:].copy()
