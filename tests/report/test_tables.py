"""The run's tables: rows derived from the reports, exact round trips, dtypes, snapshots, merge and resume."""
from __future__ import annotations

import csv
import json
import os
from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

from graspcli.cli.app import app
from graspcli.report.tables import (TABLES, TABLES_KEY, TableStreams, data_dictionary, parse_table, run_rows,
                                    table_rows, write_tables)
from graspcli.report.units import OBJECTIVE_UNITS, report_units, with_units

from conftest import ROOT, load_report, normalise

pd = pytest.importorskip("pandas")
pytest.importorskip("pyarrow")

runner = CliRunner()

#: Fast shipped specs covering every kind of row: point/soft/frictionless contacts, a planar grasp,
#: two hands, two legged robots with and without leg Jacobians.
GRASP_LEGGED = ["cube-four-point", "mls-soft-box", "planar-disk-three-point", "mesh-box-frictionless",
                "three-finger-cylinder", "quadruped-stand", "hexapod-slope"]
KINEMATICS = ["sphere-on-plane", "mls-scara-box-spin"]


@pytest.fixture
def in_root(monkeypatch):
    monkeypatch.chdir(ROOT)


def _cable_spec(folder: Path) -> str:
    """The shipped eight-cable robot without its (slow) workspace scan, and a second, smaller grid."""
    doc = yaml.safe_load((ROOT / "specs" / "eight-cable-crossed.yaml").read_text())
    doc["workspace"] = {"grid": {"x": [-0.2, 0.2, 2], "y": [0.0, 0.0, 1], "z": [1.0, 1.2, 2]}}
    folder.mkdir(parents=True, exist_ok=True)
    p = folder / "eight-cable-crossed.yaml"
    p.write_text(yaml.safe_dump(doc))
    return str(p)


def _analyze(out: Path, specs: list[str], *extra: str):
    r = runner.invoke(app, ["analyze", *specs, "-o", str(out), "-q", *extra])
    assert r.exit_code == 0, r.output
    return r


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    """One analyze run (JSON reports, Parquet tables) and one kinematics run, from the project's root."""
    d = tmp_path_factory.mktemp("tables")
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        specs = [f"specs/{n}.yaml" for n in GRASP_LEGGED] + [_cable_spec(d / "specs")]
        _analyze(d / "out", specs, "--format", "parquet")
        r = runner.invoke(app, ["kinematics", *[f"specs/kinematics/{n}.yaml" for n in KINEMATICS], "-o",
                                str(d / "kin"), "-q"])
        assert r.exit_code == 0, r.output
    finally:
        os.chdir(cwd)
    return d


def _csv(path: Path) -> list[dict]:
    with path.open(newline="") as fh:
        return list(csv.DictReader(fh))


def _reports(folder: Path) -> dict[str, dict]:
    return {p.name.removesuffix(".report.json"): load_report(p) for p in sorted(folder.glob("*.report.json"))}


def _num(cell: str):
    return None if cell == "" else float(cell)


# --------------------------------------------------------------------------- data dictionary


def test_every_column_has_one_dtype_unit_and_description_across_tables():
    seen: dict[str, tuple[str, str]] = {}
    for spec in TABLES.values():
        assert len(set(spec.column_names)) == len(spec.column_names), spec.name
        for c in spec.columns:
            assert c.description.endswith("."), c.name
            if c.name in seen:
                assert seen[c.name] == (c.dtype, c.unit), c.name
            seen[c.name] = (c.dtype, c.unit)
    dd = data_dictionary()
    assert set(seen) <= set(dd)
    assert dd["fn"] == {"dtype": "float64", "unit": "N", "description": "Normal force.", "tables": ["contacts", "feet"]}
    assert dd["force_closure"]["dtype"] == "bool" and "summary" in dd["force_closure"]["tables"]
    from graspcli.report.csvfmt import columns

    assert all(c in dd and "summary" in dd[c]["tables"] for c in columns())  # summary.csv's columns too


def test_data_dictionary_is_json():
    assert json.loads(json.dumps(data_dictionary())) == data_dictionary()


# --------------------------------------------------------------------------- the files of a run


def test_run_writes_each_table_with_rows_and_its_parquet_twin(run_dir):
    names = {p.name for p in (run_dir / "out").iterdir()}
    for table in TABLES:
        if table == "summary.kinematics":
            assert f"{table}.csv" not in names  # no kinematics spec in this run: no empty table
            continue
        assert {f"{table}.csv", f"{table}.parquet"} <= names, table
    kin = {p.name for p in (run_dir / "kin").iterdir()}
    assert "summary.kinematics.csv" in kin and "contacts.csv" not in kin and not any(n.endswith(".parquet") for n in kin)
    assert not [n for n in names | kin if n.endswith(".partial")]


def test_columns_follow_the_table_order_without_all_empty_optional_ones(run_dir):
    for f in list((run_dir / "out").glob("*.csv")) + list((run_dir / "kin").glob("summary.*.csv")):
        table = f.name.removesuffix(".csv")
        if table not in TABLES:
            continue
        spec = TABLES[table]
        rows = _csv(f)
        header = list(rows[0])
        assert header == [c for c in spec.column_names if c in header]  # the fixed order
        required = [c.name for c in spec.columns if not c.optional]
        assert set(required) <= set(header)
        for c in header:
            if c not in required:
                assert any(r[c] != "" for r in rows), (table, c)  # an optional column is kept only when filled
    grasp = _csv(run_dir / "out" / "summary.grasp.csv")[0]
    assert "epsilon_l1" in grasp and "epsilon_linf" not in grasp  # metrics nobody asked for are left out


def test_pandas_reads_every_table_with_its_dtypes(run_dir):
    dd = data_dictionary()
    want = {"string": ("str", "string", "object"), "float64": ("float64",), "bool": ("bool",), "int64": ("int64",)}
    for f in sorted(list((run_dir / "out").glob("*.csv")) + list((run_dir / "kin").glob("summary.*.csv"))):
        table = f.name.removesuffix(".csv")
        if table not in TABLES:
            continue
        df = pd.read_csv(f)
        pq = pd.read_parquet(f.with_suffix(".parquet")) if f.with_suffix(".parquet").exists() else None
        for c in df.columns:
            dtype = dd[c]["dtype"]
            if dtype != "string":
                assert df[c].dtype != object, (table, c)
            if dtype == "int64" and df[c].isna().any():
                continue  # a blank integer cell: float64, never object
            assert str(df[c].dtype) in want[dtype], (table, c, df[c].dtype)
            if pq is not None:
                assert str(pq[c].dtype) in want[dtype], (table, c, pq[c].dtype)
        if pq is not None:
            assert list(pq.columns) == list(df.columns)
            pd.testing.assert_frame_equal(df, pq, check_dtype=False)
            for c in df.columns:
                if dd[c]["dtype"] in ("float64", "int64", "bool"):
                    assert df[c].dtype == pq[c].dtype, (table, c)


def test_parquet_holds_the_csv_values_exactly(run_dir):
    import pyarrow.parquet as pq

    for f in sorted((run_dir / "out").glob("*.parquet")):
        if f.stem not in TABLES:
            continue  # a spec's side table (NAME.workspace.parquet): below
        cols, rows = parse_table(f.with_suffix(".csv").read_text())
        got = pq.read_table(f).to_pylist()
        assert list(pq.read_table(f).schema.names) == list(cols)
        assert got == rows, f.name


# --------------------------------------------------------------------------- exact round trips to the reports


def _by(rows: list[dict], *keys: str) -> dict:
    return {tuple(r[k] for k in keys): r for r in rows}


def test_contacts_and_hand_joints_hold_the_reports_numbers_exactly(run_dir):
    out = run_dir / "out"
    contacts = _by(_csv(out / "contacts.csv"), "name", "grasp", "contact")
    joints = _by(_csv(out / "hand_joints.csv"), "name", "grasp", "finger", "joint")
    summary = _by(_csv(out / "summary.grasp.csv"), "name", "grasp")
    n_contacts = n_joints = 0
    for name, rep in _reports(out).items():
        if rep["system"] != "grasp":
            continue
        planar = rep["planar"]
        for g in rep["grasps"]:
            s = summary[(name, str(g["id"]))]
            assert s["force_closure"] == ("true" if g["force_closure"] else "false")
            assert _num(s["closure_margin"]) == g["closure_margin"]
            for m, v in g["quality"].items():
                assert _num(s[m]) == v, m
            f = g["forces"]
            assert s["objective"] == f["objective"] and _num(s["value"]) == f["value"]
            assert s["value_unit"] == OBJECTIVE_UNITS[f["objective"]] and _num(s["residual"]) == f.get("residual")
            solved = f["status"] == "optimal"
            xs = []
            for i, c in enumerate(g["contacts"]):
                row = contacts[(name, str(g["id"]), str(i))]
                n_contacts += 1
                assert row["model"] == c["model"] and _num(row["mu"]) == c["mu"]
                axes = "xy" if planar else "xyz"
                assert [_num(row[f"position_{a}"]) for a in axes] == c["position"]
                assert [_num(row[f"normal_{a}"]) for a in axes] == c["normal"]
                if not solved:  # an infeasible grasp has no forces: their cells are empty
                    assert row["fn"] == row["force_x"] == row["x_fn"] == ""
                    continue
                assert [_num(row[f"force_{a}"]) for a in axes] == f["contact_forces"][i]
                assert _num(row["fn"]) == f["normal_forces"][i]
                assert _num(row["friction_use"]) == f["friction_use"][i]
                assert _num(row["moment"]) == f["contact_moments"][i]
                xs += [_num(row[k]) for k in ("x_ft1", "x_ft2", "x_fn", "x_mn") if row.get(k, "") != ""]
            assert xs == f.get("x", [])  # the force coordinates, contact by contact, in the report's order
            for finger in (g.get("hand") or {}).get("fingers", []):
                row = contacts[(name, str(g["id"]), str(finger["contact"]))]
                assert row["finger"] == finger["finger"] and _num(row["force_norm"]) == finger["force_norm"]
                for j, joint in enumerate(finger["joints"]):
                    jr = joints[(name, str(g["id"]), finger["finger"], joint)]
                    n_joints += 1
                    assert _num(jr["joint_position"]) == finger["joint_positions"][j]
                    assert _num(jr["torque"]) == finger["joint_torques"][j]
                    assert _num(jr["torque_margin"]) == finger["torque_margin"][j]
    assert n_contacts == len(contacts) and n_joints == len(joints) > 0


def test_feet_and_leg_joints_hold_the_reports_numbers_exactly(run_dir):
    out = run_dir / "out"
    feet = _by(_csv(out / "feet.csv"), "name", "foot")
    legs = _by(_csv(out / "leg_joints.csv"), "name", "foot_name", "joint")
    summary = _by(_csv(out / "summary.legged.csv"), "name")
    for name, rep in _reports(out).items():
        if rep["system"] != "legged":
            continue
        f = rep["forces"]
        s = summary[(name,)]
        assert _num(s["stability_margin"]) == rep["stability_margin"]
        assert _num(s["max_friction_use"]) == max(f["friction_use"])
        assert s["force_closure"] == ("true" if rep["closure"]["force_closure"] else "false")
        for i, foot in enumerate(rep["feet"]):
            row = feet[(name, str(i))]
            assert row["foot_name"] == foot["name"]
            assert [_num(row[f"force_{a}"]) for a in "xyz"] == f["foot_forces"][i]
            assert [_num(row[f"position_{a}"]) for a in "xyz"] == foot["position"]
            assert _num(row["fn"]) == f["normal_forces"][i]
        for foot, tau in (f.get("torques") or {}).items():
            for j, joint in enumerate(f["joints"][foot]):
                assert _num(legs[(name, foot, joint)]["torque"]) == tau[j]
    assert any(r["name"] == "quadruped-stand" for r in legs.values())


def test_cables_hold_the_reports_numbers_exactly(run_dir):
    out = run_dir / "out"
    rep = _reports(out)["eight-cable-crossed"]
    f, ws = rep["forces"], rep["workspace"]
    (s,) = _csv(out / "summary.cable.csv")
    assert _num(s["tension_margin"]) == f["tension_margin"]
    assert [int(s[f"workspace_{k}"]) for k in ("total", "feasible", "solved", "degenerate")] == [
        ws["total"], ws["feasible"], ws["solved"], ws["degenerate"]]
    rows = _csv(out / "cables.csv")
    assert [r["cable_name"] for r in rows] == [c["name"] for c in rep["cables"]]
    for r, c, t in zip(rows, rep["cables"], f["tensions"]):
        assert _num(r["tension"]) == t
        assert [_num(r[f"direction_{a}"]) for a in "xyz"] == c["direction"]
        assert [_num(r[f"anchor_{a}"]) for a in "xyz"] == c["anchor"]
        assert _num(r["margin"]) == min(t - c["min_tension"], c["max_tension"] - t)
    assert _num(s["capacity_margin"]) == min(c["max_tension"] - t for c, t in zip(rep["cables"], f["tensions"]))


def test_kinematics_summary_holds_the_reports_numbers(run_dir):
    rows = _by(_csv(run_dir / "kin" / "summary.kinematics.csv"), "name")
    for name, rep in _reports(run_dir / "kin").items():
        row = rows[(name,)]
        kind = next(k for k in ("manipulation", "rolling", "synergies") if k in rep)
        assert row["kind"] == kind
        assert int(row["steps"]) == rep[kind]["integrator"]["steps"]
        if kind == "manipulation":
            assert _num(row["final_closure_margin"]) == rep[kind]["end"]["closure_margin"]
            assert int(row["snapshots"]) == rep[kind]["summary"]["snapshots"]
        else:
            assert _num(row["pose_position_error"]) == rep[kind]["checks"]["pose_position_error"]


# --------------------------------------------------------------------------- units


def test_every_report_has_a_sorted_units_block(run_dir):
    for folder in (run_dir / "out", run_dir / "kin"):
        for name, rep in _reports(folder).items():
            units = rep["units"]
            assert list(units) == sorted(units), name
            assert units == report_units(rep), name  # what the block says is what the table of units says
    reps = _reports(run_dir / "out")
    assert reps["cube-four-point"]["units"]["grasps[].forces.value"] == OBJECTIVE_UNITS[
        reps["cube-four-point"]["grasps"][0]["forces"]["objective"]]
    assert reps["quadruped-stand"]["units"]["forces.torques"] == "N m"
    assert reps["eight-cable-crossed"]["units"]["forces.tensions"] == "N"


def test_a_failed_report_gets_no_units_and_no_table_rows():
    failed = {"format": "graspcli-report/1", "name": "x", "spec": "x.yaml", "system": "grasp", "status": "failed",
              "error": "boom"}
    assert with_units(failed) is failed
    assert table_rows(failed) == {}
    assert TABLES_KEY not in run_rows(failed)[0]


def test_a_non_finite_number_is_refused_as_the_json_writer_does(run_dir):
    rep = _reports(run_dir / "out")["cube-four-point"]
    rep["grasps"][0]["forces"]["normal_forces"][0] = float("nan")
    with pytest.raises(ValueError, match="non-finite"):
        table_rows(rep)


# --------------------------------------------------------------------------- merge, resume, stale files


def test_shards_merge_into_the_same_tables(tmp_path, in_root):
    specs = [f"specs/{n}.yaml" for n in ("cube-four-point", "mls-soft-box", "quadruped-stand", "hexapod-slope")]
    _analyze(tmp_path / "all", specs)
    for i in (1, 2):
        _analyze(tmp_path / f"s{i}", specs, "--shard", f"{i}/2")
        assert (tmp_path / f"s{i}" / f"summary.grasp.shard-{i}-of-2.csv").exists()
    r = runner.invoke(app, ["merge", str(tmp_path / "s1"), str(tmp_path / "s2"), "-o", str(tmp_path / "m"), "-q"])
    assert r.exit_code == 0, r.output
    for table in ("summary.grasp", "summary.legged", "contacts", "feet", "leg_joints"):
        assert (tmp_path / "m" / f"{table}.csv").read_bytes() == (tmp_path / "all" / f"{table}.csv").read_bytes()


@pytest.mark.parametrize("fmt", ["json", "csv"])
def test_resume_rebuilds_the_tables(tmp_path, in_root, fmt):
    specs = [f"specs/{n}.yaml" for n in ("mls-soft-box", "quadruped-stand")]
    out = tmp_path / "out"
    _analyze(out, specs, "--format", fmt)
    before = {f.name: f.read_bytes() for f in out.glob("*.csv")}
    for f in ("contacts.csv", "feet.csv", "summary.legged.csv"):
        (out / f).unlink()  # as after an interrupted run
    r = runner.invoke(app, ["analyze", *specs, "-o", str(out), "--format", fmt, "--resume"])
    assert r.exit_code == 0 and r.output.count(": reused") == 2, r.output
    assert {f.name: f.read_bytes() for f in out.glob("*.csv")} == before


def test_a_table_without_rows_this_time_is_removed(tmp_path, in_root):
    out = tmp_path / "out"
    _analyze(out, ["specs/quadruped-stand.yaml"], "--format", "parquet")
    assert (out / "feet.csv").exists() and (out / "feet.parquet").exists()
    _analyze(out, ["specs/mls-soft-box.yaml"])
    assert not (out / "feet.csv").exists() and not (out / "feet.parquet").exists()
    assert not (out / "contacts.parquet").exists()  # a Parquet twin not asked for would be stale
    assert (out / "contacts.csv").exists()


def test_streams_write_in_order_and_leave_nothing_half_written(tmp_path):
    rows_a = ({"spec": "a", TABLES_KEY: {"feet": [{"spec": "a", "name": "a", "foot": 0, "foot_name": "L",
                                                   "model": "point", "mu": 0.5, "x_fn": 1.0, "fn": 1.0,
                                                   "friction_use": 0.0, "position_x": 0.0, "position_y": 0.0,
                                                   "position_z": 0.0, "normal_x": 0.0, "normal_y": 0.0,
                                                   "normal_z": 1.0, "force_x": 0.0, "force_y": 0.0,
                                                   "force_z": 1.0}]}},)
    s = TableStreams(tmp_path)
    s.write(rows_a)
    assert [p.name.startswith(".feet.csv.") for p in tmp_path.iterdir()] == [True]
    s.abandon()
    assert list(tmp_path.iterdir()) == []
    names = write_tables(tmp_path, rows_a + rows_a)
    assert names == ["feet.csv"]
    lines = (tmp_path / "feet.csv").read_text().splitlines()
    assert len(lines) == 3 and "mu_torsion" not in lines[0] and "x_ft1" not in lines[0]


# --------------------------------------------------------------------------- snapshots


@pytest.mark.parametrize("table", [t for t in TABLES if t != "summary.kinematics"])
def test_table_snapshot(run_dir, table, snapshot):
    cols, rows = parse_table((run_dir / "out" / f"{table}.csv").read_text())
    rows = [{k: v for k, v in r.items() if k != "spec" or not v.startswith("/")} for r in rows]  # tmp path of a spec
    assert {"columns": list(cols), "rows": normalise(rows)} == snapshot


def test_kinematics_summary_snapshot(run_dir, snapshot):
    cols, rows = parse_table((run_dir / "kin" / "summary.kinematics.csv").read_text())
    assert {"columns": list(cols), "rows": normalise(rows, 6)} == snapshot


def _no_space_for(monkeypatch, name: str) -> None:
    """Putting the file ``name`` in place fails with ENOSPC (every other file is written as usual)."""
    import errno

    def full(real):
        def place(src, dst, *a, **kw):
            if Path(dst).name == name:
                raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(dst))
            return real(src, dst, *a, **kw)
        return place

    # a file gets its name by a rename, or by a link where the file system has unnamed files (O_TMPFILE)
    monkeypatch.setattr(os, "replace", full(os.replace))
    monkeypatch.setattr(os, "link", full(os.link))


def test_a_table_that_cannot_be_written_is_one_line_and_the_rest_stays(tmp_path, in_root, monkeypatch):
    _no_space_for(monkeypatch, "contacts.csv")
    out = tmp_path / "out"
    r = runner.invoke(app, ["analyze", "specs/mls-soft-box.yaml", "-o", str(out), "-q"])
    assert r.exit_code == 1, r.output
    (line,) = r.output.strip().splitlines()
    assert "contacts.csv: not written" in line and "No space left" in line and "--resume" in line
    assert (out / "summary.csv").exists() and (out / "mls-soft-box.report.json").exists()
    assert not [p for p in out.iterdir() if p.name.endswith((".partial", ".tmp"))]


def test_tables_of_an_earlier_run_do_not_outlive_a_failed_write(tmp_path, in_root, monkeypatch):
    """A run whose summary.grasp.csv cannot be written leaves no table of the last run to pass for its own."""
    out = tmp_path / "out"
    spec = tmp_path / "box.yaml"
    spec.write_text(Path("specs/mls-soft-box.yaml").read_text().replace("mass: 0.2", "mass: 0.3"))
    assert runner.invoke(app, ["analyze", str(spec), "-o", str(out), "-q"]).exit_code == 0
    before = {p.name for p in out.glob("*.csv")}
    assert {"contacts.csv", "summary.grasp.csv"} <= before
    spec.write_text(spec.read_text().replace("mass: 0.3", "mass: 2.0"))  # new results
    _no_space_for(monkeypatch, "summary.grasp.csv")
    r = runner.invoke(app, ["analyze", str(spec), "-o", str(out), "-q"])
    assert r.exit_code == 1 and "summary.grasp.csv: not written" in r.output
    # contacts.csv, after it in the table order, is never put in place: the last run's is gone, not left stale
    assert not (out / "summary.grasp.csv").exists() and not (out / "contacts.csv").exists()
    assert (out / "summary.csv").exists()  # this run's


def test_parquet_without_pyarrow_is_one_line_before_any_work(tmp_path, in_root, monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "pyarrow.parquet", None)  # as if the extra were not installed
    out = tmp_path / "out"
    r = runner.invoke(app, ["analyze", "specs/mls-soft-box.yaml", "-o", str(out), "--format", "parquet"])
    assert r.exit_code == 2, r.output
    assert 'pip install "graspcli[parquet]"' in r.output and "Traceback" not in r.output
    assert not list(out.glob("*.report.json")) and not [p for p in out.iterdir() if p.name.endswith(".partial")]


def test_a_specs_side_tables_get_parquet_twins_with_the_csv_values(run_dir):
    csv_path = run_dir / "out" / "eight-cable-crossed.workspace.csv"
    df = pd.read_csv(csv_path)
    pq = pd.read_parquet(csv_path.with_suffix(".parquet"))
    assert list(pq.columns) == list(df.columns) and len(df) == 4
    assert str(pq["feasible"].dtype) == "bool" and str(pq["x"].dtype) == "float64"
    pd.testing.assert_frame_equal(df, pq, check_dtype=False)
    run = json.loads((run_dir / "out" / "eight-cable-crossed.run.json").read_text())
    assert "eight-cable-crossed.workspace.parquet" in run["outputs"]  # removed with the rest when it goes stale
