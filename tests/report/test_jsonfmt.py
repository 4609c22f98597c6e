"""Canonical JSON: sorted keys, fixed float formatting, non-finite numbers and unknown types refused."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from graspcli.report import canonical, dumps_json


def test_canonical_json():
    text = dumps_json({"b": np.float64(1 / 3), "a": [-0.0, np.int64(2), True, None], "c": np.array([1e-300, 2.5])})
    assert text == json.dumps(json.loads(text), sort_keys=True, indent=2) + "\n"
    data = json.loads(text)
    assert list(data) == ["a", "b", "c"]
    assert data["a"] == [0.0, 2, True, None] and math.copysign(1, data["a"][0]) == 1.0
    assert data["b"] == float(f"{1/3:.12g}")


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -float("inf")])
def test_non_finite_numbers_are_refused(bad):
    with pytest.raises(ValueError, match="non-finite"):
        dumps_json({"grasps": [{"value": bad}]})


def test_canonical_refuses_unknown_types():
    with pytest.raises(TypeError):
        canonical({"x": object()})
