"""Workspace pictures of criteria scans: the capacity margin is the colour, the total orientation workspace the map."""
from __future__ import annotations

import json

import numpy as np

from graspcli.pipeline import serialise
from graspcli.render import cable as rc
from graspcli.render.scene import ReportContext
from graspcli.spec import load_spec
from graspcli.systems import run
from tests.conftest import SPECS


def test_criteria_scan_pictures_colour_by_capacity_margin(tmp_path):
    spec = load_spec(SPECS / "cable-planar-capacity.yaml")
    for file, text in serialise(run(spec, command="analyze"), spec.name, tmp_path, ("json",), "ok")[1]:
        file.write_text(text)
    path = tmp_path / "cable-planar-capacity.report.json"
    ctx = ReportContext(path, json.loads(path.read_text()))
    table = rc.workspace_table(ctx)
    assert table.name == "cable-planar-capacity.orientation_workspace.csv"  # the total orientation workspace
    scan = rc.read_workspace(table, 2)
    assert scan.margin_column == "capacity_margin"
    assert int(np.count_nonzero(scan.feasible)) == ctx.report["workspace"]["total_orientation"]["feasible"]
    assert np.all(scan.margin[scan.feasible] >= 0)
    pictures = rc.pictures(ctx)
    assert set(pictures) == {"cable", "workspace"} and pictures["workspace"].startswith(b"\x89PNG")
    per_pose = rc.read_workspace(tmp_path / "cable-planar-capacity.workspace.csv", 2)
    assert per_pose.margin_column == "capacity_margin" and len(per_pose.feasible) == ctx.report["workspace"]["total"]
