"""The units of report numbers: every objective and metric has one; the units block of a report."""
from __future__ import annotations

import json

from graspcli.forces.methods import METHODS
from graspcli.forces.program import OBJECTIVES
from graspcli.quality import METRICS
from graspcli.report.jsonfmt import dumps_json
from graspcli.report.units import METRIC_UNITS, OBJECTIVE_UNITS, report_units, unit_of, value_unit, with_units


def test_every_objective_and_metric_has_a_unit():
    solved = {o for m in METHODS.values() for o in m.objectives}
    assert solved | set(OBJECTIVES) <= set(OBJECTIVE_UNITS)
    assert {m.removeprefix("robust_") for m in METRICS} <= set(METRIC_UNITS)


def _grasp_report(objective: str, value) -> dict:
    return {
        "format": "graspcli-report/1", "name": "g", "spec": "g.yaml", "system": "grasp", "status": "ok",
        "mass": 0.2, "center_of_mass": [0.0, 0.0, 0.0], "torque_length": 0.05, "warnings": [],
        "grasps": [
            {"id": 0, "contacts": [{"position": [0.0, 0.0, 0.01], "normal": [0.0, 0.0, -1.0], "model": "point",
                                    "mu": 0.5, "mu_torsion": 0.0}],
             "quality": {"epsilon_l1": 0.1, "robust_min_singular": 0.2},
             "forces": {"objective": objective, "status": "optimal" if value is not None else "infeasible",
                        "value": value, "normal_forces": [1.0]}},
        ],
    }


def test_units_block_names_every_number_with_its_unit():
    units = report_units(_grasp_report("min_norm", 2.0))
    assert units == {
        "center_of_mass": "m", "grasps[].contacts[].mu": "-", "grasps[].contacts[].mu_torsion": "m",
        "grasps[].contacts[].normal": "-", "grasps[].contacts[].position": "m",
        "grasps[].forces.normal_forces": "N", "grasps[].forces.value": "N^2",
        "grasps[].quality.epsilon_l1": "N per N", "grasps[].quality.robust_min_singular": "N per N",
        "mass": "kg", "torque_length": "m",
    }
    assert list(units) == sorted(units)


def test_an_infeasible_value_has_no_unit_but_the_objective_does():
    assert "grasps[].forces.value" not in report_units(_grasp_report("min_normal_sum", None))
    assert value_unit("min_normal_sum") == "N" and value_unit(None) is None and value_unit("nonsense") is None


def test_with_units_copies_and_writes_sorted_json():
    rep = _grasp_report("min_normal_sum", 1.0)
    out = with_units(rep)
    assert "units" not in rep and out["units"]["grasps[].forces.value"] == "N"
    assert with_units(out)["units"] == out["units"]  # the block never describes itself
    written = json.loads(dumps_json(out))
    assert list(written) == sorted(written) and list(written["units"]) == sorted(written["units"])


def test_path_rules():
    assert unit_of("forces.tensions") == "N" and unit_of("forces.residual") == "N, N m"
    assert unit_of("grasps[].grasp_properties.manipulable.residual") is None  # not a force residual
    assert unit_of("grasps[].quality.p_force_closure") == "-"
