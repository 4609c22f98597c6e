"""Array type aliases used in signatures (shapes go in docstrings)."""
from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]

__all__ = ["ArrayLike", "FloatArray", "IntArray", "BoolArray", "Any"]


def frozen(array: ArrayLike, dtype: Any = np.float64) -> FloatArray:
    """A read-only contiguous copy of ``array`` (records never share buffers)."""
    out = np.array(array, dtype=dtype, copy=True, order="C")
    out.setflags(write=False)
    return out
