"""The one-pass report writer gives exactly the text of json.dumps over the located canonical copy."""
from __future__ import annotations

import json
import random
import re

import numpy as np
import pytest

from graspcli.report import jsonfmt
from graspcli.report.jsonfmt import canonical, dumps_json


def _reference(obj) -> str:
    """The writer before the one-pass path: json.dumps over the path-carrying canonical copy."""
    return json.dumps(jsonfmt._located(obj), sort_keys=True, indent=2, allow_nan=False, ensure_ascii=False) + "\n"


def _leaf(rng: random.Random):
    return rng.choice([
        lambda: rng.uniform(-1, 1) * 10.0 ** rng.randint(-320, 308),
        lambda: -0.0,
        lambda: 0.0,
        lambda: 1e15 + rng.random(),  # where repr and %.12g part ways (exponent from 1e16 vs 1e12)
        lambda: float(rng.randint(-10**13, 10**13)),
        lambda: rng.randint(-10**20, 10**20),
        lambda: rng.choice([True, False, None]),
        lambda: rng.choice(["", "plain", "quote \" back\\slash", "tab\tnew\nline", "ünïcødé ✓", "\x00\x1f"]),
        lambda: np.float64(rng.gauss(0, 1)),
        lambda: np.float32(rng.gauss(0, 1)),
        lambda: np.int64(rng.randint(-99, 99)),
        lambda: np.bool_(rng.random() < 0.5),
        lambda: np.array([rng.gauss(0, 1) for _ in range(rng.randint(0, 4))]),
        lambda: np.arange(6, dtype=np.int32).reshape(2, 3),
    ])()


def _tree(rng: random.Random, depth: int):
    if depth == 0 or rng.random() < 0.3:
        return _leaf(rng)
    if rng.random() < 0.5:
        keys = [rng.choice(["a", "b", "id", "value", "ü", "z z", "A"]) + str(rng.randint(0, 3)) for _ in range(rng.randint(0, 5))]
        return {k: _tree(rng, depth - 1) for k in keys}
    seq = [_tree(rng, depth - 1) for _ in range(rng.randint(0, 5))]
    return tuple(seq) if rng.random() < 0.3 else seq


@pytest.mark.parametrize("seed", range(40))
def test_random_trees_are_written_as_the_reference_does(seed):
    obj = _tree(random.Random(seed), 5)
    assert dumps_json(obj) == _reference(obj)
    assert canonical(obj) == jsonfmt._located(obj)


def test_non_string_keys_follow_the_json_rules():
    obj = {1: 2.5, "b": [np.int64(3)], 0.5: None}
    assert dumps_json(obj) == _reference(obj)


@pytest.mark.parametrize("bad, where", [
    ({"grasps": [{"id": 0}, {"forces": {"value": float("nan")}}]}, "grasps[1].forces.value"),
    ({"x": np.array([1.0, np.inf])}, "x[1]"),
    ([0, {"y": -float("inf")}], "[1].y"),
])
def test_a_non_finite_number_is_named_by_its_path(bad, where):
    with pytest.raises(ValueError, match=r"non-finite number .* at " + re.escape(where) + " "):
        dumps_json(bad)
    with pytest.raises(ValueError, match="non-finite"):
        canonical(bad)


def test_an_unknown_type_is_named_by_its_path():
    with pytest.raises(TypeError, match=r"cannot write object at grasps\[0\]\.x"):
        dumps_json({"grasps": [{"x": object()}]})
