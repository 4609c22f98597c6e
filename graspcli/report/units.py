"""Units of the numbers in reports and tables: the ``units`` block of every report.

One table of units, so that a report, the run's tables (:mod:`graspcli.report.tables`)
and their data dictionary all say the same thing. SI throughout (contract §1):
``m``, ``kg``, ``N``, ``N m``, ``s``, ``rad``; ``-`` is dimensionless and
``N per N`` a force ratio. Quality metrics act on the torque-scaled grasp
map (torques divided by λ, ``torque_length``), so their wrenches are in N.

A report's ``units`` block maps the dotted path of each number it holds
(lists of records written ``grasps[].forces.value``) to its unit; only paths
present in that report appear. The unit of ``forces.value`` depends on the
objective, so it is that objective's unit.
"""
from __future__ import annotations

from collections.abc import Mapping
from functools import lru_cache
from typing import Any

#: Unit of ``forces.value`` per objective (contract §4). ``min_norm`` is
#: Σ‖x_i‖², in N² (a soft contact's mn adds (N m)²); the log-barrier
#: objectives mix N and log N (``analytic_center``) or N and 1/N
#: (``barrier``) and are given as such.
OBJECTIVE_UNITS: dict[str, str] = {
    "min_normal_sum": "N",
    "min_max_normal": "N",
    "min_sum": "N",
    "min_norm": "N^2",
    "closed_form": "N^2",
    "analytic_center": "N - log N",
    "barrier": "N + 1/N",
    "internal_scaling": "N",  # λ, the mean normal force the internal force adds
}

#: Units of the quality metrics (``quality.*``; robust_* take their base metric's).
METRIC_UNITS: dict[str, str] = {
    "epsilon_l1": "N per N",
    "epsilon_linf": "N per N",
    "epsilon_l1_exact": "N per N",
    "volume_l1": "(N per N)^p",
    "volume_linf": "(N per N)^p",
    "min_singular": "N per N",
    "isotropy": "-",
    "ellipsoid_volume": "(N per N)^p",
    "psi": "-",
    "analytic_center_lb": "-",
    "task_l1": "N per N",
    "task_linf": "N per N",
    "external_margin_l1": "N per N",
    "external_margin_linf": "N per N",
    "contact_area": "m^2",
    "centroid_distance": "m",
    "max_normal_angle": "rad",
    "p_force_closure": "-",
    "min_friction": "-",  # a friction coefficient
    "margin_load_scale": "-",  # a multiple of the task load
}

#: Units by the last key of a path, wherever it occurs.
KEY_UNITS: dict[str, str] = {
    # bodies and poses
    "mass": "kg",
    "center_of_mass": "m",
    "torque_length": "m",
    "gravity": "m/s^2",
    "external_wrench": "N, N m",
    "position": "m",
    "normal": "-",
    "rpy": "rad",
    "angle": "rad",
    "rotation": "-",
    # contacts and friction
    "mu": "-",
    "mu_torsion": "m",
    "closure_margin": "-",
    "internal_force": "-",
    "separating_wrench": "-",
    "wrench": "-",
    # forces
    "x": "N, N m",
    "contact_forces": "N",
    "foot_forces": "N",
    "contact_moments": "N m",
    "normal_forces": "N",
    "friction_use": "-",
    "tangential_ratio": "-",
    "cone_depth": "N",
    "cone_violation": "N",
    "max_cone_violation": "N",
    "torques": "N m",
    "torque_margins": "N m",
    "joint_torques": "N m (N for prismatic joints)",
    "torque_margin": "N m (N for prismatic joints)",
    # legged
    "stability_margin": "m",
    # cables
    "anchor": "m",
    "attachment": "m",
    "direction": "-",
    "length": "m",
    "min_tension": "N",
    "max_tension": "N",
    "tensions": "N",
    "tension_margin": "N",
    "structure_matrix": "-, m",
    # hands
    "joint_positions": "rad (m for prismatic joints)",
    "position_limits": "rad (m for prismatic joints)",
    "position_margin": "rad (m for prismatic joints)",
    "force_norm": "N",
    "force_margin": "N",
    "friction_margin": "N",
    "placement_residual": "m",
    "finger_radius": "m",
    # kinematics
    "time": "s",
    "duration": "s",
    "step": "s",
    "gap": "m",
    "max_contact_gap": "m",
    "misalignment": "rad",
    "max_misalignment": "rad",
    "max_rolling": "rad/s",
    "max_sliding": "m/s",
    "max_spin": "rad/s",
    "pose_position_error": "m",
    "pose_angle_error": "rad",
    "arc_length_difference": "m",
    "velocity": "m/s",
    "angular_velocity": "rad/s",
    "min_closure_margin": "-",
    # postural synergies (joint-space principal components)
    "mean": "rad",
    "variance": "rad^2",
    "explained": "-",
    "cumulative": "-",
    "eigenpostures": "-",
    "coefficients": "rad",
    "approximation": "rad",
    "rms_joint_error": "rad",
    "fingertip_errors": "m",
    "max_fingertip_error": "m",
    "mean_fingertip_error": "m",
}

#: Units for a whole path, where the last key alone would say something else.
PATH_UNITS: dict[str, str] = {
    "forces.residual": "N, N m",
    "grasps[].forces.residual": "N, N m",
    "forces.certificate.wrench": "-",
    "grasps[].forces.certificate.wrench": "-",
    "grasps[].forces.certificate.margin": "-",
    "manipulation.end.coordination.residual": "m/s, rad/s",
    "synergies.projections[].joints": "rad",
    "manipulation.start.coordination.residual": "m/s, rad/s",
}


def unit_of(path: str, report: Mapping[str, Any] | None = None) -> str | None:
    """The unit of the number at ``path`` (``grasps[].forces.value``), or None when the table has none."""
    return _unit_of_path(path)


@lru_cache(maxsize=4096)
def _unit_of_path(path: str) -> str | None:
    """:func:`unit_of`, remembered: a batch's reports ask for the same few hundred paths again and again."""
    if path in PATH_UNITS:
        return PATH_UNITS[path]
    parts = path.split(".")
    key = parts[-1].removesuffix("[]")
    parent = parts[-2].removesuffix("[]") if len(parts) > 1 else ""
    if parent == "quality":
        base = key.removeprefix("robust_")
        return METRIC_UNITS.get(base)
    if parent == "forces" and key == "value":
        return None  # per objective: see value_unit()
    return KEY_UNITS.get(key)


def value_unit(objective: str | None) -> str | None:
    """The unit of ``forces.value`` for ``objective`` (None for an unknown or missing objective)."""
    return OBJECTIVE_UNITS.get(objective) if isinstance(objective, str) else None


def _numeric(v: Any) -> bool:
    """A number, or a (nested) list holding at least one number."""
    if isinstance(v, (int, float)):
        return not isinstance(v, bool)
    if isinstance(v, (list, tuple)):
        return any(_numeric(x) for x in v)
    return getattr(getattr(v, "dtype", None), "kind", "") in ("f", "i", "u")


def _walk(obj: dict, prefix: str, out: dict[str, str], done: set[str]) -> None:
    """Add the unit of every number below ``obj`` to ``out``; ``done``: paths already decided.

    The exact builtin types come first (a report is made of them): a string,
    bool or None is no number and needs no path; a float or int is one; a
    list whose first element is a float or int holds one.
    """
    top = not prefix
    for k, v in obj.items():
        tv = type(v)
        if tv is str or tv is bool or v is None:
            continue
        if top and k == "units":
            continue
        path = f"{prefix}.{k}" if prefix else k
        if not (tv is float or tv is int or ((tv is list or tv is tuple) and v and type(v[0]) in _NUMBER_TYPES)):
            if isinstance(v, (list, tuple)) and v and isinstance(v[0], dict):
                if all(isinstance(x, dict) for x in v):
                    for x in v:
                        _walk(x, path + "[]", out, done)
                    continue
            if isinstance(v, dict):
                if path not in done:
                    unit = _unit_of_path(path)
                    if unit is not None and any(_numeric(x) for x in v.values()):
                        out[path] = unit
                        done.add(path)
                _walk(v, path, out, done)
                continue
            if not _numeric(v):
                continue
        if path in done:
            continue
        done.add(path)
        unit = value_unit(obj.get("objective")) if path.endswith("forces.value") else _unit_of_path(path)
        if unit is not None:
            out[path] = unit


_NUMBER_TYPES = frozenset({float, int})


def report_units(report: Mapping[str, Any]) -> dict[str, str]:
    """The ``units`` block of ``report``: dotted path → unit for every number it holds that has one.

    Mappings keyed by names (a legged robot's ``forces.torques`` per foot)
    take the unit of their key. ``forces.value`` takes its objective's unit
    (the first grasp's: every grasp of a report has the same objective).
    """
    out: dict[str, str] = {}
    _walk(dict(report), "", out, set())
    return dict(sorted(out.items()))


def with_units(report: dict) -> dict:
    """``report`` with its ``units`` block (a new dict; the input is not changed).

    A report whose numbers have no units (a failed report) is returned as it is.
    """
    units = report_units(report)
    if not units:
        return report
    return {**report, "units": units}
