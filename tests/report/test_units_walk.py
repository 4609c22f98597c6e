"""The units walk takes the builtin types first: the same units block as the walk that asks isinstance everywhere."""
from __future__ import annotations

import random
from typing import Any

import numpy as np
import pytest

from graspcli.report import units
from graspcli.report.units import _numeric, _unit_of_path, report_units, value_unit


def _general_walk(obj: dict, prefix: str, out: dict[str, str], done: set[str]) -> None:
    """The walk without the builtin shortcuts: every value through isinstance and _numeric."""
    for k, v in obj.items():
        if k == "units" and not prefix:
            continue
        path = f"{prefix}.{k}" if prefix else k
        if isinstance(v, (list, tuple)) and v and isinstance(v[0], dict):
            if all(isinstance(x, dict) for x in v):
                for x in v:
                    _general_walk(x, path + "[]", out, done)
                continue
        if isinstance(v, dict):
            if path not in done:
                unit = _unit_of_path(path)
                if unit is not None and any(_numeric(x) for x in v.values()):
                    out[path] = unit
                    done.add(path)
            _general_walk(v, path, out, done)
            continue
        if path in done or not _numeric(v):
            continue
        done.add(path)
        unit = value_unit(obj.get("objective")) if path.endswith("forces.value") else _unit_of_path(path)
        if unit is not None:
            out[path] = unit


def _general_units(report: dict) -> dict[str, str]:
    out: dict[str, str] = {}
    _general_walk(dict(report), "", out, set())
    return dict(sorted(out.items()))


_KEYS = ["mass", "position", "normal", "forces", "value", "objective", "quality", "epsilon_l1", "grasps", "contacts",
         "units", "torques", "residual", "certificate", "wrench", "name", "mu", "tensions", "x", "foot_forces"]


def _leaf(rng: random.Random) -> Any:
    return rng.choice([
        lambda: rng.uniform(-1, 1), lambda: rng.randint(-3, 3), lambda: rng.choice([True, False, None]),
        lambda: rng.choice(["min_norm", "min_normal_sum", "barrier", "ok", "FL"]),
        lambda: [rng.uniform(-1, 1) for _ in range(rng.randint(0, 3))], lambda: [rng.randint(0, 3)],
        lambda: [None, 1.0], lambda: [True, False], lambda: ["a", "b"], lambda: [[1.0, 2.0], [3.0]], lambda: [[], []],
        lambda: (1.5, 2.5), lambda: np.float64(0.5), lambda: np.int64(2), lambda: np.bool_(True),
        lambda: np.zeros(rng.randint(0, 3)), lambda: np.array([True]), lambda: [np.float64(1.0)],
    ])()


def _tree(rng: random.Random, depth: int) -> Any:
    if depth == 0 or rng.random() < 0.35:
        return _leaf(rng)
    r = rng.random()
    if r < 0.55:
        return {rng.choice(_KEYS): _tree(rng, depth - 1) for _ in range(rng.randint(0, 6))}
    if r < 0.8:  # lists of records: walked with "[]" paths
        return [{rng.choice(_KEYS): _tree(rng, depth - 1) for _ in range(rng.randint(0, 4))} for _ in range(rng.randint(1, 3))]
    return [_tree(rng, depth - 1) for _ in range(rng.randint(0, 3))]


@pytest.mark.parametrize("seed", range(80))
def test_random_reports_get_the_units_of_the_general_walk(seed):
    rng = random.Random(seed)
    report = {rng.choice(_KEYS): _tree(rng, 5) for _ in range(8)}
    assert report_units(report) == _general_units(report)


def test_the_objective_of_the_first_numeric_value_names_the_unit():
    report = {"grasps": [{"forces": {"objective": "min_norm", "value": None}},
                         {"forces": {"objective": "min_normal_sum", "value": 2.0}},
                         {"forces": {"objective": "min_norm", "value": 3.0}}]}
    assert report_units(report) == _general_units(report) == {"grasps[].forces.value": "N"}
    assert units.with_units({"mass": 1.0, "units": {"old": "x"}})["units"] == {"mass": "kg"}
