"""Cable workspace criteria through the cable system: capacity margins, wrench closure, interference, orientations."""
from __future__ import annotations

import csv
import io
import itertools

import numpy as np
import pytest
import yaml
from scipy.optimize import linprog
from scipy.spatial import ConvexHull

from graspcli.cables.interference import segment_distances
from graspcli.errors import SpecError
from graspcli.report.csvfmt import write_csv
from graspcli.spec import load_spec
from graspcli.systems import cable as cs
from graspcli.systems import run
from tests.conftest import SPECS

PLANAR = SPECS / "planar-four-cable.yaml"
EIGHT = SPECS / "eight-cable-crossed.yaml"


def spec_from(tmp_path, base, name="ws", **workspace):
    doc = yaml.safe_load(base.read_text())
    doc["name"] = name
    doc.setdefault("workspace", {}).update(workspace)
    p = tmp_path / f"{name}.yaml"
    p.write_text(yaml.safe_dump(doc))
    return load_spec(p)


def rows_of(table):
    return list(csv.DictReader(io.StringIO(write_csv(table.rows, table.columns))))


def hull_margin(A, t_min, t_max, required):
    """Capacity margin by vertex enumeration: all 2^k tension corners, their hull's facets (Qhull)."""
    pts = np.array(list(itertools.product(*zip(t_min, t_max)))) @ A.T
    eq = ConvexHull(pts).equations
    return float(np.min(-(required @ eq[:, :-1].T + eq[:, -1])))


def scaled_problem(spec, position, rotation):
    """(S Aᵀ, required wrenches S(−w_ext)) at a pose, built from the wrench system (not the stacked code)."""
    V = spec.criteria.wrench_set
    system = cs._system_pose(spec, position, rotation, np.zeros(len(spec.task_wrench)))
    S = system.row_scale
    d = 2 if spec.planar else 3
    g = np.zeros(len(spec.task_wrench))
    g[:d] = spec.mass * (np.asarray(rotation).T @ spec.gravity)
    return S[:, None] * system.grasp_map, -(g[None, :] + V) * S[None, :]


def test_plain_workspace_scan_keeps_its_keys_and_columns(tmp_path):
    rep = run(load_spec(EIGHT), command="analyze")
    assert "capacity_margin" not in rep.report and "wrench_closure" not in rep.report
    assert set(rep.report["workspace"]) == {"feasible", "solved", "degenerate", "total", "grid", "table", "objective"}
    assert rep.tables["workspace"].columns == ("x", "y", "z", *cs.WORKSPACE_COLUMNS)
    assert set(rep.tables) == {"workspace"}


@pytest.mark.parametrize("base, box", [
    (PLANAR, {"min": [-4, -4, -0.2], "max": [4, 4, 0.2]}),
    (EIGHT, {"min": [-20, -20, -20, -2, -2, -2], "max": [20, 20, 20, 2, 2, 2]}),
])
def test_capacity_margin_at_the_pose_matches_vertex_enumeration(tmp_path, base, box):
    spec = spec_from(tmp_path, base, criteria=["wrench_feasible"], wrench_set=box)
    rep = run(spec, command="optimize").report
    A, req = scaled_problem(spec, spec.position, spec.rotation)
    expect = hull_margin(A, spec.t_min, spec.t_max, req)
    assert rep["capacity_margin"] == pytest.approx(expect, rel=1e-9)
    assert rep["capacity_margin"] > 0 and rep["wrench_closure"] is True
    face = rep["capacity_facet"]
    # the limiting facet supports the available set and is attained at the reported required wrench
    n = np.array(face["normal"])
    support = np.sum(np.where(A.T @ n > 0, spec.t_max, spec.t_min) * (A.T @ n))
    assert support == pytest.approx(face["offset"], rel=1e-9)
    assert face["offset"] - n @ req[face["wrench"]] == pytest.approx(rep["capacity_margin"], rel=1e-9)


def test_scan_margins_match_enumeration_and_decide_like_the_tension_programs(tmp_path):
    spec = spec_from(tmp_path, PLANAR, criteria=["wrench_feasible"], wrench_set={"min": [-4, -4, -0.2], "max": [4, 4, 0.2]},
                     grid={"x": [-0.8, 0.8, 5], "y": [-0.8, 0.8, 5]}, orientations={"angle": [-0.2, 0.2, 3]})
    res = run(spec, command="optimize")
    rows = rows_of(res.tables["workspace"])
    assert len(rows) == 75
    sides = set()
    for r in rows:
        pos = np.array([float(r["x"]), float(r["y"])])
        R = np.array([[np.cos(float(r["angle"])), -np.sin(float(r["angle"]))], [np.sin(float(r["angle"])), np.cos(float(r["angle"]))]])
        A, req = scaled_problem(spec, pos, R)
        m = float(r["capacity_margin"])
        assert m == pytest.approx(hull_margin(A, spec.t_min, spec.t_max, req), rel=1e-9, abs=1e-9)
        # the exact tension program of every required wrench agrees with the margin's sign
        lp = [linprog(np.zeros(4), A_eq=A, b_eq=w, bounds=list(zip(spec.t_min, spec.t_max)), method="highs").status == 0
              for w in req]
        if abs(m) > 1e-6:
            assert all(lp) is (m > 0), (r, m, lp)
            sides.add(m > 0)
        assert (r["wrench_feasible"] == "true") is (m >= 0) and r["feasible"] == r["wrench_feasible"]
    assert sides == {True, False}
    assert res.report["workspace"]["counts"]["wrench_feasible"] == sum(r["wrench_feasible"] == "true" for r in rows)


def closure_lp(A):
    """Independent wrench closure: rank p and max s with A t = 0, t ≥ s, Σ t = k has s > 0 (scipy HiGHS)."""
    p, k = A.shape
    if np.linalg.matrix_rank(A) < p:
        return False
    c = np.zeros(k + 1)
    c[-1] = -1.0
    A_eq = np.vstack((np.hstack((A, np.zeros((p, 1)))), np.append(np.ones(k), 0.0)))
    b_eq = np.append(np.zeros(p), k)
    A_ub = np.hstack((-np.eye(k), np.ones((k, 1))))  # s − t_i ≤ 0
    res = linprog(c, A_ub=A_ub, b_ub=np.zeros(k), A_eq=A_eq, b_eq=b_eq, bounds=[(None, None)] * (k + 1), method="highs")
    return res.status == 0 and -res.fun > 1e-7


def test_wrench_closure_agrees_with_an_independent_positive_combination_lp(tmp_path):
    spec = spec_from(tmp_path, PLANAR, criteria=["wrench_closure"], grid={"x": [-0.9, 0.9, 7], "y": [-0.9, 0.9, 7]},
                     orientations={"angle": [-0.6, 0.6, 3]})
    res = run(spec, command="optimize")
    rows = rows_of(res.tables["workspace"])
    seen = set()
    for r in rows:
        a = float(r["angle"])
        R = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
        A, _ = scaled_problem(spec, np.array([float(r["x"]), float(r["y"])]), R)
        verdict = r["wrench_closure"] == "true"
        assert verdict is closure_lp(A)
        seen.add(verdict)
    assert seen == {True, False}
    cert = res.report["wrench_closure_certificate"]
    assert res.report["wrench_closure"] is True and cert["verified"] and min(cert["internal_force"]) > 0


def test_wrench_closure_is_force_closure_of_the_cables_as_frictionless_contacts(tmp_path):
    spec = spec_from(tmp_path, EIGHT, criteria=["wrench_closure"], grid={"x": [0.3, 0.3, 1], "y": [-0.2, -0.2, 1], "z": [1.2, 1.2, 1]})
    rep = run(spec, command="analyze").report
    assert rep["wrench_closure"] is rep["closure"]["force_closure"] is True
    assert rep["wrench_closure_certificate"] == rep["closure"]["certificate"]


def fcl_segment_distance(p0, p1, q0, q1):
    """Distance of two segments as python-fcl's GJK computes it (zero-radius capsules): an independent check."""
    import fcl

    from graspcli.cables.interference import _frame_to

    objs = []
    for a, b in ((p0, p1), (q0, q1)):
        L = np.linalg.norm(b - a)
        u = (b - a) / L
        objs.append(fcl.CollisionObject(fcl.Capsule(0.0, L), fcl.Transform(_frame_to(u), 0.5 * (a + b))))
    return max(fcl.distance(*objs, fcl.DistanceRequest(), fcl.DistanceResult()), 0.0)


def test_interference_free_matches_closed_form_segment_distances(tmp_path):
    spec = spec_from(tmp_path, EIGHT, criteria=["interference_free"], cable_diameter=0.008,
                     grid={"x": [-1.0, 1.0, 5], "y": [-0.6, 0.6, 3], "z": [0.6, 1.8, 3]})
    res = run(spec, command="optimize")
    rows = rows_of(res.tables["workspace"])
    seen = set()
    for r in rows:
        pos = np.array([float(r[a]) for a in "xyz"])
        att = pos + spec.attachments @ spec.rotation.T
        pairs = list(itertools.combinations(range(8), 2))
        gaps = [float(segment_distances(att[i], spec.anchors[i], att[j], spec.anchors[j])) for i, j in pairs]
        assert float(r["cable_clearance"]) == pytest.approx(min(gaps) - 0.008, abs=1e-12)
        assert (r["interference_free"] == "true") is (min(gaps) >= 0.008)
        gjk = [fcl_segment_distance(att[i], spec.anchors[i], att[j], spec.anchors[j]) for i, j in pairs]
        np.testing.assert_allclose(gaps, gjk, atol=1e-6)
        seen.add(r["interference_free"])
    assert seen == {"true", "false"}
    assert res.report["workspace"]["counts"] == {"interference_free": sum(r["interference_free"] == "true" for r in rows)}


def test_total_orientation_workspace_is_positions_feasible_at_every_orientation(tmp_path):
    spec = spec_from(tmp_path, PLANAR, criteria=["wrench_feasible", "wrench_closure"], grid={"x": [-0.6, 0.6, 5], "y": [-0.6, 0.6, 5]},
                     orientations={"angle": [-0.1, 0.1, 3]}, wrench_set={"wrenches": [[2, 0, 0], [0, 2, 0.1], [-2, -2, -0.1]]})
    res = run(spec, command="optimize")
    rows = rows_of(res.tables["workspace"])
    per = rows_of(res.tables["orientation_workspace"])
    assert len(rows) == 75 and len(per) == 25
    for i, pr in enumerate(per):
        mine = rows[3 * i:3 * i + 3]
        assert all((r["x"], r["y"]) == (pr["x"], pr["y"]) for r in mine)
        assert [float(r["angle"]) for r in mine] == pytest.approx([-0.1, 0.0, 0.1])
        assert (pr["feasible"] == "true") is all(r["feasible"] == "true" for r in mine)
        assert int(pr["orientations_feasible"]) == sum(r["feasible"] == "true" for r in mine)
        assert float(pr["capacity_margin"]) == pytest.approx(min(float(r["capacity_margin"]) for r in mine))
    ws = res.report["workspace"]
    assert ws["total_orientation"]["feasible"] == sum(p["feasible"] == "true" for p in per) > 0
    assert ws["positions"] == 25 and ws["total"] == 75
    assert ws["wrench_set"] == {"wrenches": [[2.0, 0.0, 0.0], [0.0, 2.0, 0.1], [-2.0, -2.0, -0.1]]}


@pytest.mark.parametrize("name", ["cable-planar-capacity", "cable-eight-interference", "cable-eight-orientation"])
def test_shipped_examples(name):
    res = run(load_spec(SPECS / f"{name}.yaml"), command="analyze")
    ws = res.report["workspace"]
    rows = rows_of(res.tables["workspace"])
    assert len(rows) == ws["total"]
    for crit in ws["criteria"]:
        assert 0 < ws["counts"][crit] < ws["total"] or crit == "wrench_closure"
        assert ws["counts"][crit] == sum(r[crit] == "true" for r in rows)
    assert ws["feasible"] == sum(all(r[c] == "true" for c in ws["criteria"]) for r in rows) > 0
    assert res.report["capacity_margin"] > 0


@pytest.mark.parametrize("workspace, field, message", [
    ({"criteria": ["wrench_feasible", "stiffness"]}, "workspace.criteria[1]", "expected one of"),
    ({"criteria": ["wrench_closure", "wrench_closure"]}, "workspace.criteria[1]", "already named"),
    ({"wrench_set": {"min": [0, 0, 1], "max": [1, 1, 0]}}, "workspace.wrench_set.min", "min <= max"),
    ({"wrench_set": {"min": [0, 0], "max": [1, 1, 0]}}, "workspace.wrench_set.min", "expected a 3-vector"),
    ({"wrench_set": {"wrenches": [[0, 0, 0]], "min": [0, 0, 0], "max": [1, 1, 1]}}, "workspace.wrench_set", "not both"),
    ({"wrench_set": {"wrenches": [[0, 0]]}}, "workspace.wrench_set.wrenches[0]", "3-vector"),
    ({"cable_diameter": 0.01}, "workspace.cable_diameter", "interference_free"),
    ({"orientations": {"roll": [0, 1, 3]}}, "workspace.orientations.roll", "planar robot"),
    ({"criteria": ["interference_free"], "obstacles": [{"shape": {"cylinder": [0.1, 0.2]}}]}, "workspace.obstacles[0].shape.cylinder",
     "no planar form"),
    ({"criteria": ["interference_free"], "obstacles": [{"scale": 2.0}]}, "workspace.obstacles[0]", "exactly one of 'mesh' or 'shape'"),
    ({"criteria": ["interference_free"], "obstacles": [{"shape": {"disk": 0.1}, "pose": {"position": [0, 0], "rpy": [0, 0, 1]}}]},
     "workspace.obstacles[0].pose.rpy", "takes 'angle'"),
])
def test_criteria_spec_errors(tmp_path, workspace, field, message):
    with pytest.raises(SpecError) as exc:
        spec_from(tmp_path, PLANAR, **workspace)
    lines = [pr.line() for pr in exc.value.problems]
    assert any(f": {field}: " in ln and message in ln for ln in lines), lines


def test_capacity_margin_needs_bounded_tensions(tmp_path):
    doc = yaml.safe_load(PLANAR.read_text())
    doc["defaults"] = {"min_tension": 5}
    doc["workspace"]["criteria"] = ["wrench_feasible"]
    p = tmp_path / "unbounded.yaml"
    p.write_text(yaml.safe_dump(doc))
    with pytest.raises(SpecError, match="max_tension"):
        load_spec(p)
    doc["workspace"]["criteria"] = ["wrench_closure"]
    p.write_text(yaml.safe_dump(doc))
    rep = run(load_spec(p), command="optimize").report
    assert rep["capacity_margin"] is None and rep["wrench_closure"] is True


def test_too_many_cables_for_the_capacity_margin_are_refused(tmp_path):
    doc = yaml.safe_load(EIGHT.read_text())
    rng = np.random.default_rng(0)
    doc["cables"] = [{"name": f"c{i}", "anchor": rng.uniform(-2, 2, 3).tolist(), "attachment": rng.uniform(-0.1, 0.1, 3).tolist()}
                     for i in range(25)]  # binom(25, 5) = 53130 facet candidates
    doc["workspace"]["criteria"] = ["wrench_feasible"]
    p = tmp_path / "many.yaml"
    p.write_text(yaml.safe_dump(doc))
    with pytest.raises(SpecError, match="53130 facet candidates"):
        load_spec(p)
    doc["cables"] = doc["cables"][:24]
    p.write_text(yaml.safe_dump(doc))
    assert load_spec(p).criteria.criteria == ("wrench_feasible",)


def test_without_interior_the_tension_programs_decide(tmp_path):
    # a point-mass platform: the cables act on forces only, the available set is flat in wrench space
    corners = [[-1, -1, 2], [1, -1, 2], [1, 1, 2], [-1, 1, 2]]
    doc = {"system": "cable", "name": "pm", "platform": {"mass": 2.0}, "pose": {"position": [0.0, 0.0, 1.0]},
           "defaults": {"min_tension": 1, "max_tension": 30},
           "cables": [{"name": f"c{i}", "anchor": a, "attachment": [0, 0, 0]} for i, a in enumerate(corners)],
           "workspace": {"grid": {"x": [-0.9, 0.9, 7], "y": [0.0, 0.0, 1], "z": [0.2, 1.9, 4]}, "criteria": ["wrench_feasible"],
                         "wrench_set": {"wrenches": [[0, 0, 0, 0, 0, 0], [3, 0, 0, 0, 0, 0]]}}}
    p = tmp_path / "pm.yaml"
    p.write_text(yaml.safe_dump(doc))
    spec = load_spec(p)
    res = run(spec, command="optimize")
    assert res.report["capacity_margin"] is None
    rows = rows_of(res.tables["workspace"])
    seen = set()
    for r in rows:
        assert r["capacity_margin"] == ""
        pos = np.array([float(r[a]) for a in "xyz"])
        A, req = scaled_problem(spec, pos, np.eye(3))
        lp = all(linprog(np.zeros(4), A_eq=A, b_eq=w, bounds=list(zip(spec.t_min, spec.t_max)), method="highs").status == 0 for w in req)
        assert (r["wrench_feasible"] == "true") is lp
        seen.add(lp)
    assert seen == {True, False}
