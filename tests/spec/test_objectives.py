"""Objective names are the same words for every system; a rejected method is answered with those that solve it."""
from __future__ import annotations

import pytest
import yaml

from graspcli.errors import SpecError
from graspcli.spec import load_spec
from graspcli.spec.objectives import OBJECTIVE_ALIASES, canonical_objective, report_name

from conftest import SPECS


def variant(tmp_path, name: str, **forces) -> str:
    doc = yaml.safe_load((SPECS / f"{name}.yaml").read_text())
    doc["forces"] = {**doc.get("forces", {}), **forces}
    f = tmp_path / f"{name}.yaml"
    f.write_text(yaml.safe_dump(doc))
    return str(f)


def test_aliases_resolve_to_the_cores_names():
    from graspcli.forces.program import OBJECTIVES

    assert set(OBJECTIVE_ALIASES.values()) <= set(OBJECTIVES)
    assert canonical_objective("min_sum") == "min_normal_sum" and canonical_objective("min_norm") == "min_norm"
    assert report_name("min_sum", "grasp") == "min_normal_sum"
    assert report_name("min_normal_sum", "cable") == "min_sum"  # a cable's normal force is its tension


@pytest.mark.parametrize("name, system_key", [("cube-four-point", None), ("quadruped-stand", None)])
def test_min_sum_is_accepted_by_grasps_and_legs(tmp_path, name, system_key):
    spec = load_spec(variant(tmp_path, name, objective="min_sum"))
    assert spec.forces.objective == "min_normal_sum"


def test_a_cable_robot_takes_either_name_and_reports_one(tmp_path):
    for given in ("min_sum", "min_normal_sum"):
        spec = load_spec(variant(tmp_path, "planar-four-cable", objective=given))
        assert spec.objective == "min_sum" and spec.program_objective == "min_normal_sum"
    spec = load_spec(variant(tmp_path, "planar-four-cable", objective="min_max"))
    assert spec.objective == spec.program_objective == "min_max_normal"


@pytest.mark.parametrize("name", ["cube-four-point", "quadruped-stand", "planar-four-cable"])
def test_a_rejected_method_names_the_methods_that_solve_the_objective(tmp_path, name):
    with pytest.raises(SpecError) as exc:
        load_spec(variant(tmp_path, name, objective="min_sum", method="newton"))
    msg = str(exc.value)
    assert "forces.method: method 'newton' does not solve" in msg
    assert "methods that do: clarabel, batched" in msg


def test_an_unknown_objective_suggests_an_alias_too(tmp_path):
    with pytest.raises(SpecError, match=r"did you mean 'min_sum'\?"):
        load_spec(variant(tmp_path, "quadruped-stand", objective="min_summ"))


def test_closed_form_stays_for_cables_only(tmp_path):
    with pytest.raises(SpecError, match="is for cable robots"):
        load_spec(variant(tmp_path, "quadruped-stand", objective="closed_form"))
