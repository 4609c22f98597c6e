"""run_many: the reports of run, spec by spec, from one stacked pass."""
from __future__ import annotations

from pathlib import Path

import pytest

from graspcli.report.jsonfmt import dumps_json
from graspcli.spec import load_spec
from graspcli.systems import grasp

SPECS = Path(__file__).resolve().parents[2] / "specs"


def _explicit_specs():
    out = []
    for f in sorted(SPECS.glob("*.yaml")):
        s = load_spec(f)
        if s.system == "grasp" and s.contacts is not None:
            out.append(s)
    return out


@pytest.mark.parametrize("command", ["analyze", "optimize"])
def test_run_many_equals_run(command):
    specs = _explicit_specs()
    assert len(specs) >= 3
    seeds = [None, 3] + [None] * (len(specs) - 2)
    many = grasp.run_many(specs, command=command, seeds=seeds)
    for spec, seed, got in zip(specs, seeds, many):
        want = grasp.run(spec, command=command, seed=seed)
        assert dumps_json(got.report) == dumps_json(want.report), spec.name
        assert got.profile == want.profile


def test_run_many_refuses_other_specs():
    sampled = load_spec(next(f for f in sorted((SPECS / "sampling").glob("*.yaml"))))
    with pytest.raises(ValueError, match="explicit contacts"):
        grasp.run_many([sampled])
    with pytest.raises(ValueError, match="seeds"):
        grasp.run_many(_explicit_specs()[:2], seeds=[1])
