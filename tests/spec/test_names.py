"""graspcli.spec.names: the spec's words for the core's objectives, methods and metrics equal the core's registries."""
from __future__ import annotations

from graspcli.forces import methods, program
from graspcli import quality
from graspcli.spec import names


def test_objectives_are_the_force_programs_in_order():
    assert names.OBJECTIVES == tuple(program.OBJECTIVES)
    assert names.CABLE_ONLY_OBJECTIVES == tuple(program.CABLE_ONLY_OBJECTIVES)


def test_methods_and_what_they_solve_are_the_registry_in_order():
    assert names.METHOD_OBJECTIVES == {name: tuple(m.objectives) for name, m in methods.METHODS.items()}
    assert list(names.METHOD_OBJECTIVES) == list(methods.METHODS)
    for objective in program.OBJECTIVES:
        assert names.methods_for(objective) == methods.methods_for(objective)


def test_metrics_are_the_quality_registry_in_order():
    assert names.METRICS == tuple(quality.METRICS)
    assert names.DEFAULT_METRICS == tuple(quality.DEFAULT_METRICS)
    assert names.NEEDS_EXTERNAL_WRENCH == quality.NEEDS_EXTERNAL_WRENCH
    assert names.NEEDS_LMI == quality.NEEDS_LMI
    for m in (*quality.METRICS, "robust_", "robust_robust_psi", "x"):
        assert names.base_metric(m) == quality.base_metric(m)


def test_the_robust_settings_are_one_record():
    from graspcli.quality.context import RobustSettings
    from graspcli.spec.records import RobustSettings as SpecRobust

    assert RobustSettings is SpecRobust is quality.RobustSettings
