"""Floats written without the round trip: the text is the one of ``repr(float(f"{x:.12g}"))`` in every range."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from graspcli.report import dumps_json
from graspcli.report.csvfmt import cell
from graspcli.report.jsonfmt import canonical, float_text


def _reference(x: float) -> str:
    return repr(float(f"{x:.12g}"))


def _values() -> list[float]:
    rng = np.random.default_rng(7)
    vals = (rng.normal(size=20000) * 10.0 ** rng.integers(-320, 308, 20000)).tolist()
    vals += (rng.normal(size=20000) * 10.0 ** rng.integers(-20, 20, 20000)).tolist()
    vals += [10.0**k for k in range(-323, 308)] + [-1.5 * 10.0**k for k in range(-323, 307)]
    vals += [1.0, 2.0, 1e12, 1e15, 1e16, 123456789012.0, 1234567890123.0, 9999999999999999.0, 999999999999.5,
             5e-324, 2.2250738585072014e-308, 1.7976931348623157e308, float(2**53), 1 / 3, 0.1, 1e-4, 1e-5]
    return [v for v in vals if v != 0.0 and math.isfinite(v)]


def test_float_text_is_the_round_trip_text():
    bad = [v for v in _values() if float_text(v) != _reference(v)]
    assert not bad, bad[:5]


@pytest.mark.parametrize("v", [0.0, -0.0, 1.0, -2.5, 1e15, 1e16, 1e-5, 5e-324, 123456789012.0, 0.1 + 0.2])
def test_documents_and_cells_keep_their_text(v):
    """A float alone, in a float vector and in a CSV cell: the text the canonical form gives."""
    doc = {"a": v, "b": [v, 1.5, v], "c": [[v, 2.0]], "d": [1, v]}
    assert dumps_json(doc) == json.dumps(canonical(doc), sort_keys=True, indent=2, ensure_ascii=False) + "\n"
    assert cell(v) == str(canonical(v))


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -float("inf")])
def test_non_finite_numbers_in_vectors_are_refused_with_their_path(bad):
    with pytest.raises(ValueError, match=r"grasps\[0\]\.x\[1\]"):
        dumps_json({"grasps": [{"x": [1.0, bad]}]})
    with pytest.raises(ValueError):
        cell(bad)


def test_cells_of_other_types():
    assert [cell(v) for v in (None, True, False, 3, "a,b", np.float64(0.5), np.int64(2))] == \
        ["", "true", "false", "3", "a,b", "0.5", "2"]
