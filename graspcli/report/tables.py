"""The run's tables: one typed table per kind of row, derived from the reports alone.

``summary.csv`` stays what it has always been (contract §3): the run's index,
one row per grasp or per system of every kind, with fixed columns, and the
only table holding failed specs (``status``, ``message``). Beside it, every
run writes the tables a pandas or polars user expects, each with rows of one
kind only (so no column is empty by design, and a column has one dtype):

=========================  ==================================================
file                       one row per
=========================  ==================================================
``summary.grasp.csv``      grasp of a grasp spec
``summary.legged.csv``     legged spec
``summary.cable.csv``      cable spec
``summary.kinematics.csv`` kinematics spec (manipulation, rolling, synergies)
``contacts.csv``           contact of a grasp
``hand_joints.csv``        joint of a hand's finger, per grasp
``feet.csv``               foot of a legged spec
``leg_joints.csv``         joint of a leg with a Jacobian
``cables.csv``             cable of a cable spec
=========================  ==================================================

Rows come only from reports with ``status: ok`` (a failed spec has its row
in ``summary.csv``). Columns are in a fixed order (:data:`TABLES`); a column
marked optional is left out of a run's file when it is empty in every row
(quality metrics nobody asked for, torsion coordinates of point contacts).
Cells are written as the JSON report writes numbers (12 significant digits),
so a table's numbers equal the report's exactly. Vectors are split into
``_x``/``_y``/``_z`` columns (``_z`` empty for planar problems); a contact's
force coordinates x_i (contract §1) into ``x_ft1``, ``x_ft2``, ``x_fn``,
``x_mn`` (planar: ``x_ft1`` is ft).

:func:`data_dictionary` gives every column's dtype, unit and description.
Booleans are ``true``/``false`` and never blank where the report defines
them, so ``pandas.read_csv`` types them ``bool``; integers and floats load as
``int64``/``float64`` (an integer column with a blank cell as ``float64``).
"""
from __future__ import annotations

import csv
import functools
import io
import math
import operator
import os
import tempfile
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from graspcli.report import parquet as parquet_io
from graspcli.report.atomic import write_atomic
from graspcli.report.csvfmt import cell, summary_rows
from graspcli.report.jsonfmt import canonical
from graspcli.report.units import METRIC_UNITS, value_unit

#: The key of a summary row (of :func:`run_rows`) that carries the spec's rows of the other tables.
TABLES_KEY = "tables"

DTYPES = ("string", "int64", "float64", "bool")


@dataclass(frozen=True)
class Column:
    """One column of a run table.

    Attributes
    ----------
    name : str
    dtype : str
        ``string``, ``int64``, ``float64`` or ``bool``.
    unit : str
        SI unit (:mod:`graspcli.report.units`), ``-`` when dimensionless, ``""`` for non-numbers.
    description : str
    optional : bool
        Left out of a run's file when empty in every row.
    """

    name: str
    dtype: str
    unit: str
    description: str
    optional: bool = False

    def __post_init__(self) -> None:
        if self.dtype not in DTYPES:
            raise ValueError(f"column {self.name!r}: dtype {self.dtype!r} is not one of {', '.join(DTYPES)}")


@dataclass(frozen=True)
class TableSpec:
    """A run table: its file stem, what a row is, and its columns in order."""

    name: str
    row: str
    columns: tuple[Column, ...]

    @functools.cached_property
    def column_names(self) -> tuple[str, ...]:
        """The columns' names, in order (asked for every report's rows: made once)."""
        return tuple(c.name for c in self.columns)


def _c(name: str, dtype: str, unit: str, description: str, optional: bool = False) -> Column:
    return Column(name, dtype, unit, description, optional)


def _vec(name: str, unit: str, what: str, optional_z: bool = True) -> tuple[Column, ...]:
    return tuple(_c(f"{name}_{a}", "float64", unit, f"{what}, {a} component.", optional=(a == "z" and optional_z))
                 for a in "xyz")


_KEY = (
    _c("spec", "string", "", "The spec file, as given on the command line."),
    _c("name", "string", "", "The report name (the spec's name; file stem of NAME.report.json)."),
)
_FORCES = (
    _c("objective", "string", "", "Force distribution objective (contract §4)."),
    _c("method", "string", "", "Force distribution method (solver).", optional=True),
    _c("forces_status", "string", "", "optimal, infeasible or failed."),
    _c("value", "float64", "(value_unit)", "Objective value at the solution; its unit is the row's value_unit.", optional=True),
    _c("value_unit", "string", "", "Unit of value (depends on the objective).", optional=True),
    _c("residual", "float64", "N, N m", "‖G x + w_ext‖ of the solution.", optional=True),
    _c("iterations", "int64", "-", "Solver iterations.", optional=True),
    _c("sum_normal_force", "float64", "N", "Σ fn over the contacts (feet, cables).", optional=True),
    _c("max_normal_force", "float64", "N", "Largest fn over the contacts (feet, cables).", optional=True),
    _c("max_friction_use", "float64", "-", "Largest friction cone use over the contacts, in [0, 1].", optional=True),
)
_MESSAGE = (_c("message", "string", "", "What went wrong or why the run stopped (empty when nothing did).",
               optional=True),)
_CLOSURE = (
    _c("force_closure", "bool", "", "Force (wrench) closure on the exact cones.", optional=True),
    _c("closure_margin", "float64", "-", "Depth inside force closure (0 when not force closure).", optional=True),
)


def _metric_columns() -> tuple[Column, ...]:
    from graspcli.quality import METRICS

    cols = []
    for m in METRICS:
        base = m.removeprefix("robust_")
        what = f"Quality metric {m} (robust: mean over perturbed grasps)" if m != base else f"Quality metric {m}"
        cols.append(_c(m, "float64", METRIC_UNITS.get(base, "-"), what + ".", optional=True))
    return tuple(cols)


def _coordinates() -> tuple[Column, ...]:
    return (
        _c("x_ft1", "float64", "N", "Force coordinate ft1 (first tangent of the contact frame; planar: ft).", optional=True),
        _c("x_ft2", "float64", "N", "Force coordinate ft2 (second tangent of the contact frame).", optional=True),
        _c("x_fn", "float64", "N", "Force coordinate fn (along the normal)."),
        _c("x_mn", "float64", "N m", "Force coordinate mn (moment about the normal; soft models).", optional=True),
    )


def _contact_columns() -> tuple[Column, ...]:
    return (
        _c("model", "string", "", "Contact model (frictionless, point, soft, soft-linear)."),
        _c("mu", "float64", "-", "Friction coefficient."),
        _c("mu_torsion", "float64", "m", "Torsional friction coefficient (soft models).", optional=True),
        *_vec("position", "m", "Contact position (a grasp's: object frame; a foot's: world frame)"),
        *_vec("normal", "-", "Unit contact normal, into the body receiving the force"),
        *_coordinates(),
        *_vec("force", "N", "Contact force (on a grasped object: object frame; on a foot: world frame)"),
        _c("fn", "float64", "N", "Normal force."),
        _c("friction_use", "float64", "-", "Friction cone use in [0, 1]."),
        _c("moment", "float64", "N m", "Moment about the normal.", optional=True),
        _c("cone_depth", "float64", "N", "Depth of the force inside its exact friction cone.", optional=True),
    )


def _tables() -> dict[str, TableSpec]:
    t = {}
    t["summary.grasp"] = TableSpec("summary.grasp", "grasp of a grasp spec", (
        *_KEY,
        _c("command", "string", "", "analyze or optimize."),
        _c("grasp", "int64", "", "Grasp id (position in the report's grasps)."),
        _c("contacts", "int64", "", "Number of contacts."),
        _c("planar", "bool", "", "A planar problem (wrenches [fx, fy, tz])."),
        _c("role", "string", "", "The grasp's role (sampled and synthesised grasps).", optional=True),
        _c("candidate", "int64", "", "Index of the sampled candidate.", optional=True),
        _c("rank_score", "float64", "-", "Ranking score of a sampled grasp.", optional=True),
        _c("force_closure", "bool", "", "Force closure on the exact cones."),
        _c("closure_margin", "float64", "-", "Depth inside force closure (0 when not force closure)."),
        *_metric_columns(),
        *_FORCES,
        _c("hand", "string", "", "The hand's name.", optional=True),
        _c("hand_status", "string", "", "feasible, limit_exceeded, unreachable, infeasible or failed.", optional=True),
        _c("min_force_margin", "float64", "N", "Smallest fingertip force margin to the hand's limits.", optional=True),
        _c("min_torque_margin", "float64", "N m", "Smallest joint torque margin to the hand's limits.", optional=True),
        *_MESSAGE,
    ))
    t["summary.legged"] = TableSpec("summary.legged", "legged spec", (
        *_KEY,
        _c("command", "string", "", "analyze or optimize."),
        _c("feet", "int64", "", "Number of feet."),
        _c("planar", "bool", "", "A planar problem."),
        _c("mass", "float64", "kg", "Body mass."),
        _c("stability_margin", "float64", "m", "Static stability margin: distance of the COM's projection to the "
                                                "support polygon's edge.", optional=True),
        *_CLOSURE,
        *_FORCES,
        _c("min_torque_margin", "float64", "N m", "Smallest joint torque margin to the legs' limits.", optional=True),
        *_MESSAGE,
    ))
    t["summary.cable"] = TableSpec("summary.cable", "cable spec", (
        *_KEY,
        _c("command", "string", "", "analyze or optimize."),
        _c("cables", "int64", "", "Number of cables."),
        _c("planar", "bool", "", "A planar problem."),
        _c("mass", "float64", "kg", "Platform mass."),
        *_CLOSURE,
        *_FORCES,
        _c("lowest_tension", "float64", "N", "Lowest tension.", optional=True),
        _c("highest_tension", "float64", "N", "Highest tension.", optional=True),
        _c("tension_margin", "float64", "N", "Smallest distance of a tension to its bounds, "
                                              "min_i min(t_i − t_min,i, t_max,i − t_i).", optional=True),
        _c("capacity_margin", "float64", "N", "Smallest room to a cable's upper bound, min_i (t_max,i − t_i) "
                                               "(cables with an upper bound).", optional=True),
        _c("workspace_total", "int64", "", "Poses scanned in the workspace grid.", optional=True),
        _c("workspace_feasible", "int64", "", "Scanned poses where bounded tensions balance the wrench.", optional=True),
        _c("workspace_solved", "int64", "", "Scanned poses solved to optimality.", optional=True),
        _c("workspace_degenerate", "int64", "", "Scanned poses where no problem could be built.", optional=True),
        *_MESSAGE,
    ))
    t["summary.kinematics"] = TableSpec("summary.kinematics", "kinematics spec", (
        *_KEY,
        _c("kind", "string", "", "manipulation, rolling or synergies."),
        _c("kind_status", "string", "", "The simulation's status (complete, stopped, ...).", optional=True),
        _c("integrator", "string", "", "Integration method.", optional=True),
        _c("steps", "int64", "", "Integration steps taken.", optional=True),
        _c("step", "float64", "s", "Integration step.", optional=True),
        _c("duration", "float64", "s", "Simulated duration.", optional=True),
        _c("snapshots", "int64", "", "Snapshots evaluated (manipulation).", optional=True),
        _c("feasible_snapshots", "int64", "", "Snapshots with feasible joint rates (manipulation).", optional=True),
        _c("force_closure_snapshots", "int64", "", "Snapshots in force closure (manipulation).", optional=True),
        _c("final_closure_margin", "float64", "-", "Closure margin at the end (0 when not force closure).", optional=True),
        _c("min_closure_margin", "float64", "-", "Smallest closure margin over the snapshots.", optional=True),
        _c("final_coordination_residual", "float64", "m/s, rad/s", "Residual of the coordinated joint rates at "
                                                                     "the end (manipulation).", optional=True),
        _c("max_contact_gap", "float64", "m", "Largest contact gap over the motion.", optional=True),
        _c("max_misalignment", "float64", "rad", "Largest normal misalignment over the motion.", optional=True),
        _c("max_rolling", "float64", "rad/s", "Largest rolling rate.", optional=True),
        _c("error_estimate", "float64", "-", "Integrator's error estimate.", optional=True),
        _c("pose_position_error", "float64", "m", "Rolling check: end pose position error.", optional=True),
        _c("pose_angle_error", "float64", "rad", "Rolling check: end pose angle error.", optional=True),
        _c("arc_length_difference", "float64", "m", "Rolling check: difference of the arc lengths rolled.",
           optional=True),
        _c("components", "int64", "", "Synergies kept.", optional=True),
        _c("samples", "int64", "", "Postures analysed (synergies).", optional=True),
        _c("explained", "float64", "-", "Fraction of the variance the kept synergies explain.", optional=True),
        *_MESSAGE,
    ))
    t["contacts"] = TableSpec("contacts", "contact of a grasp", (
        *_KEY,
        _c("grasp", "int64", "", "Grasp id."),
        _c("contact", "int64", "", "Contact index within the grasp."),
        _c("contact_name", "string", "", "The contact's name.", optional=True),
        _c("finger", "string", "", "The hand's finger making the contact.", optional=True),
        *_contact_columns(),
        _c("force_norm", "float64", "N", "Fingertip force magnitude (hand).", optional=True),
        _c("force_margin", "float64", "N", "Margin to the finger's force limit (hand).", optional=True),
        _c("friction_margin", "float64", "N", "Margin inside the finger's friction cone (hand).", optional=True),
        _c("placement_residual", "float64", "m", "Fingertip placement residual (hand).", optional=True),
    ))
    t["hand_joints"] = TableSpec("hand_joints", "joint of a hand's finger, per grasp", (
        *_KEY,
        _c("grasp", "int64", "", "Grasp id."),
        _c("contact", "int64", "", "Contact index the finger makes."),
        _c("finger", "string", "", "Finger name."),
        _c("joint", "string", "", "Joint name."),
        _c("joint_index", "int64", "", "Position of the joint in the finger's chain."),
        _c("joint_position", "float64", "rad", "Joint angle (m for a prismatic joint)."),
        _c("position_margin", "float64", "rad", "Margin to the joint's position limits.", optional=True),
        _c("torque", "float64", "N m", "Joint torque set-point τ = Jᵀf (N for a prismatic joint).", optional=True),
        _c("torque_margin", "float64", "N m", "Margin to the joint's torque limits.", optional=True),
    ))
    t["feet"] = TableSpec("feet", "foot of a legged spec", (
        *_KEY,
        _c("foot", "int64", "", "Foot index."),
        _c("foot_name", "string", "", "The foot's name."),
        *_contact_columns(),
    ))
    t["leg_joints"] = TableSpec("leg_joints", "joint of a leg with a Jacobian", (
        *_KEY,
        _c("foot", "int64", "", "Foot index."),
        _c("foot_name", "string", "", "The foot's name."),
        _c("joint", "string", "", "Joint name."),
        _c("joint_index", "int64", "", "Position of the joint in the leg."),
        _c("torque", "float64", "N m", "Joint torque τ = Jᵀf."),
        _c("torque_margin", "float64", "N m", "Margin to the joint's torque limits.", optional=True),
    ))
    t["cables"] = TableSpec("cables", "cable of a cable spec", (
        *_KEY,
        _c("cable", "int64", "", "Cable index."),
        _c("cable_name", "string", "", "The cable's name."),
        *_vec("anchor", "m", "Anchor point in the world frame"),
        *_vec("attachment", "m", "Attachment point in the platform frame"),
        *_vec("direction", "-", "Unit direction from the attachment to the anchor, world frame"),
        _c("length", "float64", "m", "Cable length at the pose."),
        _c("min_tension", "float64", "N", "Lower tension bound."),
        _c("max_tension", "float64", "N", "Upper tension bound (empty: none).", optional=True),
        _c("tension", "float64", "N", "Tension.", optional=True),
        _c("margin", "float64", "N", "Distance of the tension to its nearer bound.", optional=True),
    ))
    return t


@functools.cache
def tables() -> dict[str, TableSpec]:
    """Every run table, in the order they are written (:data:`TABLES`).

    Built on first use, not at import: the grasp summary's metric columns
    come from :data:`graspcli.quality.METRICS`, and importing the quality
    package (the wrench and closure core under it) is start-up time that
    ``validate``, ``merge`` and ``--help`` do not need.
    """
    return _tables()


#: Every run table, in the order they are written: :func:`tables`, made on first access (a module attribute
#: through ``__getattr__``; the annotation alone binds nothing).
TABLES: dict[str, TableSpec]


def __getattr__(name: str) -> Any:
    """``TABLES`` (:func:`tables`), made on first access."""
    if name == "TABLES":
        return tables()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def table_file(table: str, tag: str | None = None, ext: str = "csv") -> str:
    """The file name of a run table (``contacts.csv``; with a shard tag ``contacts.shard-1-of-2.csv``)."""
    return f"{table}.{tag}.{ext}" if tag else f"{table}.{ext}"


def data_dictionary() -> dict[str, dict[str, Any]]:
    """Every column of the run tables: ``{column: {dtype, unit, description, tables}}``.

    A column means the same wherever it occurs; ``tables`` lists the tables
    holding it, in :data:`TABLES` order. ``summary.csv``'s own columns are
    listed too (table ``summary``).
    """
    out: dict[str, dict[str, Any]] = {}
    for name, spec in tables().items():
        for c in spec.columns:
            entry = out.setdefault(c.name, {"dtype": c.dtype, "unit": c.unit, "description": c.description, "tables": []})
            entry["tables"].append(name)
    for c in _legacy_summary_columns():
        entry = out.setdefault(c.name, {"dtype": c.dtype, "unit": c.unit, "description": c.description, "tables": []})
        entry["tables"].append("summary")
    return out


def _legacy_summary_columns() -> tuple[Column, ...]:
    from graspcli.report.csvfmt import columns

    known = {c.name: c for spec in tables().values() for c in spec.columns}
    extra = {
        "system": _c("system", "string", "", "grasp, legged, cable or kinematics."),
        "status": _c("status", "string", "", "The spec's status: ok or failed."),
        "grasp": _c("grasp", "int64", "", "Grasp id (empty for a system's row)."),
    }
    return tuple(extra.get(n) or known[n] for n in columns())


# --------------------------------------------------------------------------- rows from a report


def _at(seq: Any, i: int) -> Any:
    try:
        return seq[i]
    except (IndexError, KeyError, TypeError):
        return None


@functools.cache
def _split_columns(prefix: str) -> tuple[str, str, str]:
    return f"{prefix}_x", f"{prefix}_y", f"{prefix}_z"


def _split(prefix: str, v: Any) -> dict[str, Any]:
    if v is None:
        return {}
    x, y, z = _split_columns(prefix)
    if type(v) is list and len(v) >= 3:  # a spatial vector: every component is there
        return {x: v[0], y: v[1], z: v[2]}
    return {x: _at(v, 0), y: _at(v, 1), z: _at(v, 2)}


_COORD_NAMES = {  # force coordinates x_i of a contact (contract §1), spatial and planar
    ("frictionless", False): ("x_fn",), ("frictionless", True): ("x_fn",),
    ("point", False): ("x_ft1", "x_ft2", "x_fn"), ("point", True): ("x_ft1", "x_fn"),
    ("soft", False): ("x_ft1", "x_ft2", "x_fn", "x_mn"),
    ("soft-linear", False): ("x_ft1", "x_ft2", "x_fn", "x_mn"),
}


def _coordinate_blocks(contacts: Sequence[Mapping], x: Any, planar: bool) -> list[dict[str, Any]]:
    """x split into each contact's named coordinates (empty dicts when x does not fit the models)."""
    names = [_COORD_NAMES.get((c.get("model"), planar)) for c in contacts]
    if x is None or any(n is None for n in names) or sum(len(n) for n in names) != len(x):
        return [{} for _ in contacts]
    out, k = [], 0
    for n in names:
        out.append(dict(zip(n, x[k: k + len(n)])))
        k += len(n)
    return out


def _contact_rows(contacts: Sequence[Mapping], forces: Mapping, planar: bool, force_key: str) -> list[dict]:
    blocks = _coordinate_blocks(contacts, forces.get("x"), planar)
    rows = []
    for i, c in enumerate(contacts):
        row = {"model": c.get("model"), "mu": c.get("mu"), "mu_torsion": c.get("mu_torsion")}
        row.update(_split("position", c.get("position")))
        row.update(_split("normal", c.get("normal")))
        row.update(blocks[i])
        row.update(_split("force", _at(forces.get(force_key), i)))
        row.update(fn=_at(forces.get("normal_forces"), i), friction_use=_at(forces.get("friction_use"), i),
                   moment=_at(forces.get("contact_moments"), i), cone_depth=_at(forces.get("cone_depth"), i))
        rows.append(row)
    return rows


def _forces_summary(forces: Mapping) -> dict[str, Any]:
    fn = [v for v in forces.get("normal_forces") or () if v is not None]
    use = [v for v in forces.get("friction_use") or () if v is not None]
    return {
        "objective": forces.get("objective"), "method": forces.get("method"), "forces_status": forces.get("status"),
        "value": forces.get("value"), "value_unit": value_unit(forces.get("objective")),
        "residual": forces.get("residual"), "iterations": forces.get("iterations"),
        "sum_normal_force": math.fsum(fn) if fn else None, "max_normal_force": max(fn) if fn else None,
        "max_friction_use": max(use) if use else None, "message": forces.get("message"),
    }


def _min(values: Iterable[Any]) -> Any:
    vals = [v for v in values if isinstance(v, (int, float)) and not isinstance(v, bool)]
    return min(vals) if vals else None


def _grasp_rows(report: Mapping, key: dict) -> dict[str, list[dict]]:
    planar = bool(report.get("planar"))
    out: dict[str, list[dict]] = {"summary.grasp": [], "contacts": [], "hand_joints": []}
    for g in report.get("grasps") or ():
        gid = g.get("id")
        forces = g.get("forces") or {}
        contacts = g.get("contacts") or []
        hand = g.get("hand") or {}
        fingers = {f.get("contact"): f for f in hand.get("fingers") or ()}
        row = {**key, "command": report.get("command"), "grasp": gid, "contacts": len(contacts), "planar": planar,
               "role": g.get("role"), "candidate": g.get("candidate"), "rank_score": g.get("rank_score"),
               "force_closure": g.get("force_closure"), "closure_margin": g.get("closure_margin")}
        row.update(g.get("quality") or {})
        row.update(_forces_summary(forces))
        if hand:
            row.update(hand=hand.get("name"), hand_status=hand.get("status"),
                       min_force_margin=_min(f.get("force_margin") for f in fingers.values()),
                       min_torque_margin=_min(m for f in fingers.values() for m in f.get("torque_margin") or ()))
            if hand.get("message") and not row.get("message"):
                row["message"] = hand.get("message")
        out["summary.grasp"].append(row)
        for i, crow in enumerate(_contact_rows(contacts, forces, planar, "contact_forces")):
            f = fingers.get(i) or {}
            crow.update(key, grasp=gid, contact=i, contact_name=contacts[i].get("name"), finger=f.get("finger"),
                        force_norm=f.get("force_norm"), force_margin=f.get("force_margin"),
                        friction_margin=f.get("friction_margin"), placement_residual=f.get("placement_residual"))
            out["contacts"].append(crow)
        for f in hand.get("fingers") or ():
            pos, tau = f.get("joint_positions") or [], f.get("joint_torques") or []
            pm, tm = f.get("position_margin") or [], f.get("torque_margin") or []
            for j, joint in enumerate(f.get("joints") or ()):
                out["hand_joints"].append({**key, "grasp": gid, "contact": f.get("contact"), "finger": f.get("finger"),
                                           "joint": joint, "joint_index": j, "joint_position": _at(pos, j),
                                           "position_margin": _at(pm, j), "torque": _at(tau, j),
                                           "torque_margin": _at(tm, j)})
    return out


def _closure(report: Mapping) -> dict[str, Any]:
    c = report.get("closure") or {}
    return {"force_closure": c.get("force_closure"), "closure_margin": c.get("closure_margin")}


def _legged_rows(report: Mapping, key: dict) -> dict[str, list[dict]]:
    forces = report.get("forces") or {}
    feet = report.get("feet") or []
    margins = forces.get("torque_margins") or {}
    row = {**key, "command": report.get("command"), "feet": len(feet), "planar": bool(report.get("planar")),
           "mass": report.get("mass"), "stability_margin": report.get("stability_margin"), **_closure(report),
           **_forces_summary(forces), "min_torque_margin": _min(m for ms in margins.values() for m in ms or ())}
    foot_rows = []
    for i, frow in enumerate(_contact_rows(feet, forces, bool(report.get("planar")), "foot_forces")):
        frow.update(key, foot=i, foot_name=feet[i].get("name"))
        foot_rows.append(frow)
    joints = []
    names = [f.get("name") for f in feet]
    for foot, tau in (forces.get("torques") or {}).items():
        i = names.index(foot) if foot in names else None
        js = (forces.get("joints") or {}).get(foot) or [None] * len(tau)
        for j, joint in enumerate(js):
            joints.append({**key, "foot": i, "foot_name": foot, "joint": joint, "joint_index": j,
                           "torque": _at(tau, j), "torque_margin": _at(margins.get(foot), j)})
    return {"summary.legged": [row], "feet": foot_rows, "leg_joints": joints}


def _cable_rows(report: Mapping, key: dict) -> dict[str, list[dict]]:
    forces = report.get("forces") or {}
    cables = report.get("cables") or []
    tensions = forces.get("tensions")
    rows, capacity = [], []
    for i, c in enumerate(cables):
        t = _at(tensions, i)
        lo, hi = c.get("min_tension"), c.get("max_tension")
        margin = None
        if t is not None:
            margin = t - lo if hi is None else min(t - lo, hi - t)
            if hi is not None:
                capacity.append(hi - t)
        row = {**key, "cable": i, "cable_name": c.get("name"), **_split("anchor", c.get("anchor")),
               **_split("attachment", c.get("attachment")), **_split("direction", c.get("direction")),
               "length": c.get("length"), "min_tension": lo, "max_tension": hi, "tension": t, "margin": margin}
        rows.append(row)
    ws = report.get("workspace") or {}
    summary = {**key, "command": report.get("command"), "cables": len(cables), "planar": bool(report.get("planar")),
               "mass": report.get("mass"), **_closure(report), **_forces_summary(forces),
               "lowest_tension": min(tensions) if tensions else None,
               "highest_tension": max(tensions) if tensions else None,
               "tension_margin": forces.get("tension_margin"), "capacity_margin": min(capacity) if capacity else None,
               "workspace_total": ws.get("total"), "workspace_feasible": ws.get("feasible"),
               "workspace_solved": ws.get("solved"), "workspace_degenerate": ws.get("degenerate")}
    return {"summary.cable": [summary], "cables": rows}


def _kinematics_rows(report: Mapping, key: dict) -> dict[str, list[dict]]:
    row: dict[str, Any] = dict(key)
    for kind in ("manipulation", "rolling", "synergies"):
        b = report.get(kind)
        if not isinstance(b, Mapping):
            continue
        integ = b.get("integrator") or {}
        row.update(kind=kind, kind_status=b.get("status"), integrator=integ.get("method"), steps=integ.get("steps"),
                   step=integ.get("step"), duration=b.get("duration"), message=b.get("message"))
        if kind == "manipulation":
            s, end = b.get("summary") or {}, b.get("end") or {}
            row.update(snapshots=s.get("snapshots"), feasible_snapshots=s.get("feasible"),
                       force_closure_snapshots=s.get("force_closure"), final_closure_margin=end.get("closure_margin"),
                       min_closure_margin=s.get("min_closure_margin"),
                       final_coordination_residual=(end.get("coordination") or {}).get("residual"),
                       max_contact_gap=s.get("max_contact_gap"), max_misalignment=s.get("max_misalignment"),
                       max_rolling=s.get("max_rolling"), error_estimate=s.get("error_estimate"))
        elif kind == "rolling":
            ch, mo = b.get("checks") or {}, b.get("motion") or {}
            row.update(max_rolling=mo.get("max_rolling"), error_estimate=ch.get("error_estimate"),
                       pose_position_error=ch.get("pose_position_error"), pose_angle_error=ch.get("pose_angle_error"),
                       arc_length_difference=ch.get("arc_length_difference"))
        else:
            k = b.get("components")
            cum = b.get("cumulative") or []
            row.update(components=k, samples=b.get("samples"),
                       explained=_at(cum, k - 1) if isinstance(k, int) and k > 0 else None)
        break
    return {"summary.kinematics": [row]}


_BY_SYSTEM = {"grasp": _grasp_rows, "legged": _legged_rows, "cable": _cable_rows, "kinematics": _kinematics_rows}


def table_rows(report: Mapping[str, Any], canon: Mapping[str, Any] | None = None) -> dict[str, list[dict]]:
    """The rows of every run table for one report (empty for a report that is not ``ok``).

    Values are canonical (rounded as the JSON report is), so the tables hold
    the report's numbers exactly; tables without rows are left out. ``canon``
    is the report's canonical copy when the caller has one (the JSON writer
    makes it: :func:`graspcli.report.jsonfmt.dumps_canonical`), so that the
    numbers are not rounded twice.

    Raises ValueError for a non-finite number (as the JSON writer does).
    """
    if report.get("status") != "ok":
        return {}
    build = _BY_SYSTEM.get(report.get("system") or "grasp")
    if build is None:
        return {}
    key = {"spec": report.get("spec"), "name": report.get("name")}
    out = {}
    doc = _tabled(report) if canon is None else _pruned(report, canon)
    for table, rows in build(doc, key).items():
        if rows:
            out[table] = [{c: v for c in _projection(table, tuple(r)) if (v := r[c]) is not None} for r in rows]
    return out


_PROJECTIONS: dict[tuple[str, tuple[str, ...]], tuple[str, ...]] = {}
_MAX_PROJECTIONS = 1024  # kinds of row remembered: a few per table in any run (rows keyed by data stay possible)


def _projection(table: str, keys: tuple[str, ...]) -> tuple[str, ...]:
    """The columns of ``table`` among a row's ``keys``, in the table's order.

    A builder makes its rows with the same keys in the same order, report
    after report: the projection is made once per kind of row (and at most
    so many kinds are kept, rows keyed by data being possible).
    """
    done = _PROJECTIONS.get((table, keys))
    if done is None:
        present = set(keys)
        done = tuple(c for c in tables()[table].column_names if c in present)
        if len(_PROJECTIONS) < _MAX_PROJECTIONS:
            _PROJECTIONS[table, keys] = done
    return done


#: Top-level blocks of a report that no table reads (large matrices, the units block, ...).
_UNTABLED_KEYS = frozenset({"structure_matrix", "units", "synthesis", "object"})
#: Blocks of a grasp that no table reads (large matrices, certificates): not canonicalised for the tables.
_UNTABLED_GRASP_KEYS = frozenset({"grasp_properties", "certificate", "approach"})


def _tabled(report: Mapping[str, Any]) -> dict[str, Any]:
    """The parts of a report the tables read, canonical (rounded as the JSON report is).

    Sums and differences (``sum_normal_force``, a cable's ``margin``) are
    taken of the rounded numbers, so a table built from a live result and one
    rebuilt from its JSON report (``merge``, ``--resume``) are the same bytes.
    """
    doc = {k: v for k, v in report.items() if k not in _UNTABLED_KEYS}
    if isinstance(doc.get("grasps"), (list, tuple)):
        doc["grasps"] = [{k: v for k, v in g.items() if k not in _UNTABLED_GRASP_KEYS} if isinstance(g, Mapping) else g
                         for g in doc["grasps"]]
    return canonical(doc)


def _pruned(report: Mapping[str, Any], canon: Mapping[str, Any]) -> dict[str, Any]:
    """:func:`_tabled` of ``report`` taken from its canonical copy ``canon`` (no rounding again).

    Whether the grasps are pruned is decided on the report's own list, as
    :func:`_tabled` decides it; the copy's grasps are dicts exactly where the
    report's are mappings (the one-pass writer takes no other mapping).
    """
    doc = {k: v for k, v in canon.items() if k not in _UNTABLED_KEYS}
    if isinstance(report.get("grasps"), (list, tuple)):
        doc["grasps"] = [{k: v for k, v in g.items() if k not in _UNTABLED_GRASP_KEYS} if type(g) is dict else g
                         for g in doc["grasps"]]
    return doc


def run_rows(report: Mapping[str, Any], canon: Mapping[str, Any] | None = None) -> tuple[dict, ...]:
    """A spec's summary.csv rows, the first carrying the spec's rows of the other tables under :data:`TABLES_KEY`.

    The summary rows are :func:`~graspcli.report.csvfmt.summary_rows`; the
    CSV writers ignore the extra key. The batch streams both into the run's
    files (:class:`TableStreams`); ``merge`` rebuilds them from the reports.
    ``canon``: the report's canonical copy, as for :func:`table_rows`.
    """
    rows = [dict(r) for r in summary_rows(report)]
    side = table_rows(report, canon)
    if side and rows:
        rows[0][TABLES_KEY] = side
    return tuple(rows)


def side_rows(rows: Iterable[Mapping]) -> dict[str, list[dict]]:
    """The other tables' rows carried by summary rows (of :func:`run_rows`), merged in order."""
    out: dict[str, list[dict]] = {}
    for r in rows:
        for table, trs in (r.get(TABLES_KEY) or {}).items():
            out.setdefault(table, []).extend(trs)
    return out


def record_tables(rows: Iterable[Mapping], formats: Sequence[str]) -> dict[str, Any]:
    """What a spec's run record keeps of its table rows: ``{"tables": ...}`` when no JSON report is written, else ``{}``.

    ``--resume`` rebuilds the run's tables from ``NAME.report.json``; a
    ``--format csv`` run has none, so its run record holds them instead.
    """
    if "json" in formats:
        return {}
    side = side_rows(rows)
    return {TABLES_KEY: side} if side else {}


# --------------------------------------------------------------------------- files


@functools.lru_cache(maxsize=64)
def _positions(cols: tuple[str, ...]) -> dict[str, int]:
    return {c: i for i, c in enumerate(cols)}


def _csv_text(rows: Iterable[Mapping], cols: Sequence[str], header: bool) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    if header:
        w.writerow(cols)
    # a row holds its filled columns only (a table has dozens, most empty in any one row): the
    # others stay empty cells, as cell(None) writes them
    at = _positions(tuple(cols)).get
    blank = [""] * len(cols)
    for r in rows:
        line = blank.copy()
        for k, v in r.items():
            i = at(k)
            if i is not None:
                line[i] = cell(v)
        w.writerow(line)
    return buf.getvalue()


def kept_columns(table: str, rows: Iterable[Mapping]) -> tuple[str, ...]:
    """The columns of ``table`` a file of ``rows`` holds: all but optional ones empty in every row."""
    spec = tables()[table]
    filled: set[str] = set()
    for r in rows:
        filled.update(k for k, v in r.items() if v is not None and v != "")
    return tuple(c.name for c in spec.columns if not c.optional or c.name in filled)


def dumps_table(table: str, rows: Sequence[Mapping]) -> str:
    """CSV text of one run table (header + rows), without its all-empty optional columns."""
    return _csv_text(rows, kept_columns(table, rows), header=True)


def column_dtypes() -> dict[str, str]:
    """Every table column's dtype (``string``, ``int64``, ``float64``, ``bool``), by name."""
    return {name: e["dtype"] for name, e in data_dictionary().items()}


#: The file stem of the run's index, ``summary.csv`` (table ``summary`` of the data dictionary).
SUMMARY = "summary"


def summary_dtypes() -> dict[str, str]:
    """The dtype of each column of ``summary.csv``: the data dictionary's table ``summary``, in its order."""
    return {c.name: c.dtype for c in _legacy_summary_columns()}


def parse_table(text: str) -> tuple[tuple[str, ...], list[dict[str, Any]]]:
    """(columns, typed rows) of a run table's CSV text (column types from :func:`data_dictionary`)."""
    return parquet_io.parse_csv(text, column_dtypes())


def _remove(path: Path) -> None:
    """Remove a file graspcli wrote earlier under a table's name, if there is one."""
    try:
        if path.is_symlink() or path.is_file():
            path.unlink()
    except FileNotFoundError:
        pass


def _kept_columns(body: str, cols: tuple[str, ...], kept: tuple[str, ...]) -> str:
    """The CSV rows ``body`` (written by csv.writer with columns ``cols``) with the columns ``kept`` alone.

    What reading the rows and writing their kept cells back gives: the text
    itself when every column is kept (the writer's own text reads back to the
    same cells); a text without a quote or carriage return splits at every
    comma and newline, since the writer quotes any cell that holds one.
    """
    if kept == cols:
        return body
    idx = [cols.index(c) for c in kept]
    if '"' not in body and "\r" not in body and len(idx) > 1:  # (the writer quotes a row of one empty cell)
        pick = operator.itemgetter(*idx)
        return "".join([",".join(pick(line.split(","))) + "\n" for line in body.split("\n")[:-1]])
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    for line in csv.reader(io.StringIO(body, newline="")):
        w.writerow([line[i] for i in idx])
    return buf.getvalue()


class TableStreams:
    """The run's tables (but summary.csv) written as results arrive, in batch order.

    Each table's rows go to a temporary file beside it; :meth:`close` drops
    the optional columns left empty, puts every table with rows into place
    and, with ``parquet``, writes its Parquet twin (a run without legged
    specs writes no ``feet.csv``), ``summary.csv``'s own twin
    ``summary.parquet`` first (the batch writes ``summary.csv`` itself).
    :meth:`abandon` removes the temporaries (an interrupted run;
    ``--resume`` rebuilds the tables). An OSError stops the tables, never the
    batch: ``error`` then holds the one line to print.
    """

    def __init__(self, out: Path, tag: str | None = None, parquet: bool = False) -> None:
        self.out = Path(out)
        self.tag = tag
        self.parquet = parquet
        if parquet:
            parquet_io.require_pyarrow()  # a missing extra stops the run before any work, not after it
        self.error: str | None = None
        self.files: dict[str, Path] = {}
        self.written: list[str] = []  # file names put in place by close()
        self._fh: dict[str, Any] = {}
        self._filled: dict[str, set[str]] = {t: set() for t in tables()}
        for table in tables():
            for f in self.out.glob(f".{table_file(table, tag)}.*.partial"):  # left by a killed run (we hold the lock)
                try:
                    f.unlink()
                except OSError:
                    pass

    def _fail(self, target: str, exc: OSError) -> None:
        self.error = f"{self.out / target}: not written: {exc.strerror or exc}" + (
            " (every report written is complete; rerun with --resume to make the tables)" if exc.errno is not None else "")
        self.discard()

    def discard(self) -> None:
        """:meth:`abandon`, and remove the tables an earlier run left that this one has not replaced.

        For a run whose tables (or summary.csv) could not be written: an
        earlier run's table would otherwise pass for this run's, beside
        reports that say otherwise.
        """
        self.abandon()
        names = [table_file(SUMMARY, self.tag, "parquet")]  # summary.csv's twin (summary.csv is the batch's)
        for table in tables():
            names += [table_file(table, self.tag), table_file(table, self.tag, "parquet")]
        for name in names:
            if name not in self.written:
                try:
                    _remove(self.out / name)
                except OSError:  # what cannot be removed stays; the error line says the tables were not made
                    pass

    def _open(self, table: str):
        fh = self._fh.get(table)
        if fh is None:
            self.out.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(prefix=f".{table_file(table, self.tag)}.", suffix=".partial", dir=self.out)
            self.files[table] = Path(tmp)
            fh = self._fh[table] = os.fdopen(fd, "w", encoding="utf-8", errors="backslashreplace", newline="")  # as write_atomic
        return fh

    def write(self, rows: Iterable[Mapping]) -> None:
        """Stream the side rows carried by one spec's summary rows (:func:`run_rows`)."""
        if self.error is not None:
            return
        for table, trs in side_rows(rows).items():
            try:
                fh = self._open(table)
                fh.write(_csv_text(trs, tables()[table].column_names, header=False))
                fh.flush()
            except OSError as exc:
                self._fail(table_file(table, self.tag), exc)
                return
            for r in trs:
                self._filled[table].update(k for k, v in r.items() if v is not None)

    def close(self, summary: Path | None = None) -> None:
        """Put every table that has rows in place (CSV, and Parquet when asked).

        ``summary``: this run's ``summary.csv`` (``summary.shard-I-of-N.csv``),
        already in place; with ``parquet`` its twin ``summary.parquet``
        (``summary.shard-I-of-N.parquet``) is written from its text, typed by
        :func:`summary_dtypes`. This run's folder is locked for it, so what an
        earlier run left under the same names would pass for this run's: a
        table without rows this time, and a Parquet twin not asked for (or,
        without ``summary``, the summary's), are removed.
        """
        if self.error is not None:
            return
        index = self.out / table_file(SUMMARY, self.tag, "parquet")
        try:
            if self.parquet and summary is not None:
                parquet_io.write_parquet(index, Path(summary).read_text(encoding="utf-8"), summary_dtypes())
                self.written.append(index.name)
            else:
                _remove(index)
        except OSError as exc:
            self._fail(index.name, exc)
            return
        for table, spec in tables().items():
            name = table_file(table, self.tag)
            twin = self.out / table_file(table, self.tag, "parquet")
            try:
                fh = self._fh.pop(table, None)
                if fh is None:
                    _remove(self.out / name)
                    _remove(twin)
                    continue
                fh.close()
                kept = tuple(c.name for c in spec.columns if not c.optional or c.name in self._filled[table])
                with open(self.files[table], encoding="utf-8", newline="") as src:
                    text = _csv_text((), kept, header=True) + _kept_columns(src.read(), spec.column_names, kept)
                write_atomic(self.out / name, text)
                os.unlink(self.files.pop(table))
                self.written.append(name)
                if self.parquet:
                    parquet_io.write_parquet(twin, text, column_dtypes())
                    self.written.append(twin.name)
                else:
                    _remove(twin)
            except OSError as exc:
                self._fail(name, exc)
                return

    def abandon(self) -> None:
        """Close and remove the temporaries (nothing half-written is left)."""
        for fh in self._fh.values():
            try:
                fh.close()
            except OSError:
                pass
        self._fh.clear()
        for tmp in self.files.values():
            try:
                os.unlink(tmp)
            except OSError:
                pass
        self.files.clear()


def write_tables(out: Path, rows: Iterable[Mapping], tag: str | None = None, parquet: bool = False,
                 summary: Path | None = None) -> list[str]:
    """Write every run table of ``rows`` (summary rows of :func:`run_rows`) at once; the file names written.

    ``summary``: the ``summary.csv`` of ``rows``, in place (its Parquet twin too with ``parquet``:
    :meth:`TableStreams.close`).

    Raises OSError when a table cannot be written.
    """
    streams = TableStreams(out, tag, parquet)
    streams.write(rows)
    streams.close(summary)
    if streams.error:
        raise OSError(streams.error)
    return streams.written


__all__ = ["SUMMARY", "TABLES", "TABLES_KEY", "tables", "Column", "TableSpec", "TableStreams", "data_dictionary",
           "dumps_table", "column_dtypes", "kept_columns", "parse_table", "record_tables", "run_rows", "side_rows",
           "summary_dtypes", "table_file", "table_rows", "write_tables"]
