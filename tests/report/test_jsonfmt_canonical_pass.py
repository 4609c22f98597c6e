"""One pass for a report's text and its canonical copy: the same text and the same copy as the general path.

The general path is the json module over the path-carrying canonical copy
(``jsonfmt._located``); the one pass must give its text byte for byte and its
copy value for value and key order for key order (the run's tables iterate
some mappings, a legged report's torques per foot, in their own order).
"""
from __future__ import annotations

import json
import math
import random

import numpy as np
import pytest

from graspcli.report import jsonfmt
from graspcli.report.jsonfmt import dumps_canonical, dumps_json


def _reference_text(obj) -> str:
    return json.dumps(jsonfmt._located(obj), sort_keys=True, indent=2, allow_nan=False, ensure_ascii=False) + "\n"


def _ordered(obj) -> str:
    """The copy with its key order made visible (json without sort_keys keeps insertion order)."""
    return json.dumps(obj, ensure_ascii=False)


def _float(rng: random.Random) -> float:
    return rng.choice([
        lambda: rng.uniform(-1, 1) * 10.0 ** rng.randint(-323, 308),  # every magnitude, subnormals included
        lambda: rng.uniform(-1, 1) * 10.0 ** rng.randint(-20, 20),
        lambda: 0.0,
        lambda: -0.0,
        lambda: float(rng.randint(-10**6, 10**6)),  # whole numbers: repr writes .0, %g does not
        lambda: 1e15 + rng.random(),  # repr positional up to 1e16, %g exponents from 1e12
        lambda: rng.choice([1e12, 1e16, 1e-5, 1e-4, 5e-324, 2.2250738585072014e-308, 1.7976931348623157e308]),
        lambda: -rng.choice([1.0, 10.0, 123456789012.0, 1234567890123.0]),
    ])()


def _leaf(rng: random.Random):
    return rng.choice([
        lambda: _float(rng),
        lambda: [_float(rng) for _ in range(rng.randint(1, 13))],  # float vectors: the one-call path
        lambda: tuple(_float(rng) for _ in range(rng.randint(1, 4))),
        lambda: [0.0] * rng.randint(1, 5),
        lambda: [-0.0, 0.0, -0.0, -0.0],
        lambda: rng.randint(-10**20, 10**20),
        lambda: rng.choice([True, False, None]),
        lambda: rng.choice(["", "plain", "quote \" back\\slash", "per % cent %s", "ünïcødé ✓ 抓取", "\x00\x1f\u2028"]),
        lambda: [rng.choice([1.5, 2, True, None, "a"]) for _ in range(rng.randint(1, 4))],  # mixed lists
        lambda: np.float64(rng.gauss(0, 1)),
        lambda: np.float32(rng.gauss(0, 1)),
        lambda: np.int64(rng.randint(-99, 99)),
        lambda: np.bool_(rng.random() < 0.5),
        lambda: np.array([rng.gauss(0, 1) for _ in range(rng.randint(0, 4))]),
        lambda: [np.float64(1.25), 0.5],
    ])()


_KEYS = ["a", "b", "id", "value", "ü", "z z", "A", "%", "%s", "100%", "grasps", "forces", "抓"]


def _tree(rng: random.Random, depth: int):
    if depth == 0 or rng.random() < 0.3:
        return _leaf(rng)
    if rng.random() < 0.5:
        keys = [rng.choice(_KEYS) + rng.choice(["", "1", "2"]) for _ in range(rng.randint(0, 6))]
        return {k: _tree(rng, depth - 1) for k in keys}
    seq = [_tree(rng, depth - 1) for _ in range(rng.randint(0, 5))]
    return tuple(seq) if rng.random() < 0.3 else seq


@pytest.mark.parametrize("seed", range(60))
def test_random_trees_give_the_general_text_and_copy(seed):
    obj = _tree(random.Random(seed), 5)
    done = dumps_canonical(obj)
    assert done is not None
    text, canon = done
    assert text == _reference_text(obj) == dumps_json(obj)
    reference = jsonfmt._located(obj)
    assert canon == reference and _ordered(canon) == _ordered(reference)


@pytest.mark.parametrize("seed", range(20))
def test_dicts_of_one_layout_at_other_depths_and_orders(seed):
    """A layout is remembered per key order and indent: the same keys reordered or deeper are laid out anew."""
    rng = random.Random(seed)
    keys = rng.sample(_KEYS, 5)
    one = {k: _float(rng) for k in keys}
    other = {k: _float(rng) for k in reversed(keys)}
    obj = {"x": one, "y": [one, {"deeper": other}], "z": other}
    text, canon = dumps_canonical(obj)
    assert text == _reference_text(obj)
    assert _ordered(canon) == _ordered(jsonfmt._located(obj))


def test_float_vectors_of_every_magnitude():
    rng = np.random.default_rng(3)
    vals = (rng.normal(size=4000) * 10.0 ** rng.integers(-323, 308, 4000)).tolist()
    vals += [10.0**k for k in range(-323, 308)] + [-0.0, 0.0, 1.0, -1.0, 2.0**53, 1e15 + 0.5, 1e16, 1e12]
    for n in (1, 2, 3, 4, 7, 12):
        for i in range(0, len(vals) - n, n):
            chunk = vals[i:i + n]
            text, canon = dumps_canonical(chunk)
            assert text == _reference_text(chunk)
            assert canon == [float(f"{v:.12g}") if v != 0.0 else 0.0 for v in chunk]
            assert all(math.copysign(1.0, c) == 1.0 for c in canon if c == 0.0)  # no -0.0 in a copy


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -float("inf")])
def test_non_finite_numbers_leave_the_one_pass_to_the_located_path(bad):
    for obj in ({"x": [1.0, bad, 2.0]}, {"grasps": [{"forces": {"value": bad}}]}, [np.float64(bad)]):
        assert dumps_canonical(obj) is None
        with pytest.raises(ValueError, match="non-finite"):
            dumps_json(obj)


def test_keys_that_are_not_strings_and_unknown_types_leave_the_one_pass():
    assert dumps_canonical({1: 2.0, "1": 3.0}) is None
    assert dumps_json({1: 2.0, "b": [np.int64(3)]}) == _reference_text({1: 2.0, "b": [np.int64(3)]})
    assert dumps_canonical({"x": object()}) is None
    with pytest.raises(TypeError, match=r"cannot write object at x"):
        dumps_json({"x": object()})


def test_long_vectors_and_wide_dicts_are_laid_out_afresh_with_the_same_text():
    rng = random.Random(5)
    obj = {"long": [_float(rng) for _ in range(jsonfmt._MAX_REMEMBERED_LENGTH * 3)],
           "wide": {f"k{i:03d}": _float(rng) for i in range(jsonfmt._MAX_REMEMBERED_LENGTH + 7)}}
    for _ in range(2):  # the second time from whatever the first remembered
        text, canon = dumps_canonical(obj)
        assert text == _reference_text(obj) and _ordered(canon) == _ordered(jsonfmt._located(obj))
    assert all(len(k) <= jsonfmt._MAX_REMEMBERED_LENGTH for k, _ in jsonfmt._LAYOUTS)
    assert all(n <= jsonfmt._MAX_REMEMBERED_LENGTH for n, _ in jsonfmt._VECTOR_FORMATS)


def test_dicts_keyed_by_data_do_not_grow_the_layouts_without_bound():
    for i in range(jsonfmt._MAX_REMEMBERED + 50):
        obj = {f"foot-{i}": 1.5, "x": [0.5]}
        assert dumps_canonical(obj)[0] == _reference_text(obj)
    assert len(jsonfmt._LAYOUTS) <= jsonfmt._MAX_REMEMBERED
