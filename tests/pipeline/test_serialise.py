"""pipeline.serialise takes the report's text and the tables' numbers from one pass: the outputs of the general path.

The general path is what serialise did before the one pass: the units block,
the run's rows from a canonical copy of their own, their CSV text, and the
json module over the located canonical copy, in that order (so a report that
cannot be written fails with the same message).
"""
from __future__ import annotations

import json
import random
from pathlib import Path

import numpy as np
import pytest

from graspcli import pipeline
from graspcli.report import jsonfmt
from graspcli.report.csvfmt import write_csv
from graspcli.report.tables import run_rows
from graspcli.report.units import with_units
from graspcli.systems.result import SystemResult

OUT = Path("out")


def _general(result: SystemResult, name: str, formats: tuple[str, ...], state: str):
    report = with_units(result.report)
    rows = run_rows(report)
    row_text = write_csv(rows)
    texts = []
    if "json" in formats or state == "failed":
        text = json.dumps(jsonfmt._located(report), sort_keys=True, indent=2, allow_nan=False, ensure_ascii=False) + "\n"
        texts.append((OUT / f"{name}.report.json", text))
    if "csv" in formats:
        texts.append((OUT / f"{name}.report.csv", row_text))
    return rows, texts


def _outcome(f, *args):
    try:
        return "ok", f(*args)
    except Exception as exc:  # the general path's exception is the one to give
        return "raised", (type(exc), str(exc))


def _ordered(rows) -> str:
    """Rows with their key order visible (the CSV writers and the tables follow it)."""
    return json.dumps(rows, default=repr, ensure_ascii=False)


def _num(rng: random.Random):
    v = rng.choice([
        lambda: rng.uniform(-2, 2), lambda: rng.uniform(-1, 1) * 10.0 ** rng.randint(-310, 300), lambda: 0.0,
        lambda: -0.0, lambda: 1.0, lambda: float(rng.randint(-5, 5)), lambda: 1e15 + rng.random(),
    ])()
    return np.float64(v) if rng.random() < 0.1 else v


def _vec(rng: random.Random, n: int):
    v = [_num(rng) for _ in range(n)]
    return np.array(v, dtype=float) if rng.random() < 0.05 else v


_NAMES = ["g", "grasp-ü", "抓取", "box two %s fingers", "a,b \"q\""]


def _contact(rng: random.Random) -> dict:
    model = rng.choice(["point", "soft", "frictionless"])
    c = {"position": _vec(rng, 3), "normal": _vec(rng, 3), "model": model, "mu": _num(rng), "mu_torsion": _num(rng)}
    if rng.random() < 0.3:
        c["name"] = rng.choice(_NAMES)
    return c


_WIDTH = {"point": 3, "soft": 4, "frictionless": 1}


def _grasp(rng: random.Random, gid: int, objective: str) -> dict:
    contacts = [_contact(rng) for _ in range(rng.randint(1, 4))]
    n = len(contacts)
    forces = {"objective": objective, "status": rng.choice(["optimal", "infeasible", "failed"]),
              "value": _num(rng) if rng.random() < 0.8 else None, "method": "batched",
              "x": _vec(rng, sum(_WIDTH[c["model"]] for c in contacts)),
              "contact_forces": [_vec(rng, 3) for _ in range(n)], "contact_moments": _vec(rng, n),
              "normal_forces": _vec(rng, n), "friction_use": _vec(rng, n), "cone_depth": _vec(rng, n),
              "residual": _num(rng), "iterations": rng.randint(0, 30), "dual_residual": _num(rng)}
    if forces["status"] == "failed":
        forces["message"] = "did not converge ✗"
    g = {"id": gid, "contacts": contacts, "force_closure": rng.random() < 0.7, "closure_margin": _num(rng),
         "certificate": {"internal_force": _vec(rng, 3 * n), "rank": 6, "verified": True, "margin": np.float64(0.25)},
         "quality": {m: _num(rng) for m in rng.sample(["epsilon_l1", "min_singular", "isotropy", "volume_l1"], 2)},
         "forces": forces}
    if rng.random() < 0.3:
        g["hand"] = {"name": "three-finger", "status": "feasible",
                     "fingers": [{"contact": i, "finger": f"f{i}", "force_margin": _num(rng), "joints": ["j0", "j1"],
                                  "joint_positions": _vec(rng, 2), "joint_torques": _vec(rng, 2),
                                  "torque_margin": _vec(rng, 2), "position_margin": _vec(rng, 2)} for i in range(n)]}
    return g


def _grasp_report(rng: random.Random) -> dict:
    objective = rng.choice(["min_normal_sum", "min_norm", "barrier"])
    return {"format": "graspcli-report/1", "name": rng.choice(_NAMES), "spec": "specs/ü.yaml", "system": "grasp",
            "status": "ok", "command": "analyze", "planar": False, "center_of_mass": _vec(rng, 3),
            "torque_length": _num(rng), "external_wrench": _vec(rng, 6), "mass": _num(rng),
            "object": {"box": _vec(rng, 3)}, "quality_metrics": ["epsilon_l1"], "warnings": [],
            "grasps": [_grasp(rng, i, objective) for i in range(rng.randint(0, 3))]}


def _legged_report(rng: random.Random) -> dict:
    feet = [{"name": n, "position": _vec(rng, 3), "normal": _vec(rng, 3), "model": "point", "mu": _num(rng)}
            for n in rng.sample(["FL", "FR", "RL", "RR", "足"], 4)]
    names = [f["name"] for f in feet]
    rng.shuffle(names)  # the torques' own order: the leg_joints rows follow it
    forces = {"objective": "min_norm", "status": "optimal", "value": _num(rng), "residual": _num(rng),
              "foot_forces": [_vec(rng, 3) for _ in feet], "normal_forces": _vec(rng, 4), "friction_use": _vec(rng, 4),
              "x": _vec(rng, 12), "torques": {n: _vec(rng, 3) for n in names},
              "torque_margins": {n: _vec(rng, 3) for n in names}, "joints": {n: ["hip", "knee", "ankle"] for n in names}}
    return {"format": "graspcli-report/1", "name": "quad", "spec": "q.yaml", "system": "legged", "status": "ok",
            "command": "optimize", "planar": False, "mass": _num(rng), "feet": feet, "forces": forces,
            "stability_margin": _num(rng), "closure": {"force_closure": True, "closure_margin": _num(rng)}}


def _cable_report(rng: random.Random) -> dict:
    cables = [{"name": f"c{i}", "anchor": _vec(rng, 3), "attachment": _vec(rng, 3), "direction": _vec(rng, 3),
               "length": _num(rng), "min_tension": _num(rng), "max_tension": _num(rng) if rng.random() < 0.7 else None}
              for i in range(rng.randint(1, 8))]
    forces = {"objective": "min_norm", "status": "optimal", "value": _num(rng),
              "tensions": _vec(rng, len(cables)), "tension_margin": _num(rng)}
    return {"format": "graspcli-report/1", "name": "cdpr", "spec": "c.yaml", "system": "cable", "status": "ok",
            "command": "analyze", "planar": False, "mass": _num(rng), "cables": cables, "forces": forces,
            "structure_matrix": [_vec(rng, len(cables)) for _ in range(6)],
            "workspace": {"feasible": 3, "total": 8, "solved": 8, "degenerate": 0}}


def _report(rng: random.Random) -> dict:
    return rng.choice([_grasp_report, _grasp_report, _legged_report, _cable_report])(rng)


def _spoil(rng: random.Random, obj):
    """``obj`` with one number somewhere made non-finite (a solver's nan, an overflow)."""
    spots = []

    def walk(o):
        if isinstance(o, dict):
            for k, v in o.items():
                if isinstance(v, float):
                    spots.append((o, k))
                walk(v)
        elif isinstance(o, list):
            for i, v in enumerate(o):
                if isinstance(v, float):
                    spots.append((o, i))
                walk(v)

    walk(obj)
    if spots:
        where, key = rng.choice(spots)
        where[key] = rng.choice([float("nan"), float("inf"), -float("inf")])
    return obj


@pytest.mark.parametrize("seed", range(60))
@pytest.mark.parametrize("formats", [("json",), ("csv",), ("json", "csv")])
def test_random_reports_serialise_as_the_general_path(seed, formats):
    rng = random.Random(seed)
    report = _report(rng)
    state = "ok" if rng.random() < 0.9 else "failed"
    fast = _outcome(pipeline.serialise, SystemResult(report), report["name"], OUT, formats, state)
    general = _outcome(_general, SystemResult(report), report["name"], formats, state)
    assert fast[0] == general[0] == "ok"
    assert fast[1] == general[1]
    assert _ordered(fast[1][0]) == _ordered(general[1][0])


@pytest.mark.parametrize("seed", range(40))
@pytest.mark.parametrize("formats", [("json",), ("json", "csv")])
def test_a_report_that_cannot_be_written_fails_with_the_general_message(seed, formats):
    rng = random.Random(seed)
    report = _spoil(rng, _report(rng))
    if rng.random() < 0.3:
        report["status"] = "failed"  # no tables: the CSV cells or the JSON writer refuse it
    fast = _outcome(pipeline.serialise, SystemResult(report), report["name"], OUT, formats, "ok")
    general = _outcome(_general, SystemResult(report), report["name"], formats, "ok")
    assert fast == general
