"""``--format parquet`` gives ``summary.csv`` its twin ``summary.parquet``: the same cells, typed by the data dictionary.

For every command that writes a summary, for shards (``summary.shard-I-of-N.parquet``), for ``--resume``
runs; ``graspcli merge`` writes CSV tables only, and removes an earlier ``summary.parquet`` as it removes
the other tables' twins; a run without ``--format parquet`` removes one too.
"""
from __future__ import annotations

import csv
import errno
import os
from pathlib import Path

import pytest
from typer.testing import CliRunner

from graspcli.cli.app import app
from graspcli.report.tables import data_dictionary

from conftest import SHARD_SPEC, SPECS, shard_specs

pd = pytest.importorskip("pandas")
pq = pytest.importorskip("pyarrow.parquet")

runner = CliRunner()

#: The Arrow type each data-dictionary dtype is written as.
ARROW = {"string": "string", "int64": "int64", "float64": "double", "bool": "bool"}


def _run(*args: str, code: int = 0):
    r = runner.invoke(app, [*args, "-q"])
    assert r.exit_code == code, r.output
    return r


def _cell(text: str, dtype: str):
    """What a CSV cell of column type ``dtype`` holds, as a Python value (None: empty)."""
    if text == "":
        return None
    if dtype == "float64":
        return float(text)
    if dtype == "int64":
        return int(text)
    if dtype == "bool":
        assert text in ("true", "false"), text
        return text == "true"
    return text


def assert_twin(summary: Path) -> list[dict]:
    """``summary``'s Parquet twin holds exactly its cells, with the data dictionary's types; its rows."""
    twin = summary.with_suffix(".parquet")
    assert twin.is_file(), f"{twin.name} is missing beside {summary.name}"
    with summary.open(newline="", encoding="utf-8") as fh:
        header, *lines = list(csv.reader(fh))
    table = pq.read_table(twin)
    dtypes = {c: e["dtype"] for c, e in data_dictionary().items() if "summary" in e["tables"]}
    assert table.schema.names == header and set(header) == set(dtypes)  # the CSV's columns, in its order
    assert [str(table.schema.field(c).type) for c in header] == [ARROW[dtypes[c]] for c in header]
    rows = table.to_pylist()
    assert len(rows) == len(lines)
    for line, row in zip(lines, rows):
        for c, text in zip(header, line):
            want = _cell(text, dtypes[c])
            assert row[c] == want and type(row[c]) is type(want), (summary.name, c, text, row[c])
    # and pandas reads the numbers, booleans and integers of both files alike
    df_csv = pd.read_csv(summary, keep_default_na=False, na_values=[""])
    df_pq = pd.read_parquet(twin)
    assert list(df_pq.columns) == list(df_csv.columns) and len(df_pq) == len(df_csv)
    for c in header:
        if dtypes[c] != "string" and df_csv[c].notna().all():
            assert df_pq[c].dtype == df_csv[c].dtype, c
            assert df_pq[c].tolist() == df_csv[c].tolist(), c
    return rows


def test_analyze_writes_summary_parquet_with_the_csv_cells(tmp_path, monkeypatch):
    """Grasp rows, a legged row (no grasp id), a failed row (most cells empty) and a spec that does not load."""
    import graspcli.systems.grasp as grasp

    real = grasp.analyze_jobs

    def boom(jobs, **kw):  # a stack holding the spec "huge" raises; the pipeline reruns its specs one by one
        if any(job.spec.name == "huge" for job in jobs):
            raise RuntimeError("simulated solver crash")
        return real(jobs, **kw)

    monkeypatch.setattr(grasp, "analyze_jobs", boom)
    specs = shard_specs(tmp_path / "specs", 2)
    huge = tmp_path / "specs" / "huge.yaml"
    huge.write_text(SHARD_SPEC.format(name="huge", mass=0.5))  # fails while running: a failed report
    broken = tmp_path / "specs" / "broken.yaml"
    broken.write_text("name: [\n")  # invalid: no row
    out = tmp_path / "out"
    _run("analyze", *specs, str(huge), str(broken), str(SPECS / "quadruped-stand.yaml"), "-o", str(out),
         "--format", "parquet", code=2)
    rows = assert_twin(out / "summary.csv")
    assert [(r["name"], r["status"]) for r in rows] == [("s0", "ok"), ("s1", "ok"), ("huge", "failed"),
                                                        ("quadruped-stand", "ok")]
    assert rows[0]["grasp"] == 0 and rows[0]["force_closure"] is True and rows[3]["grasp"] is None
    assert rows[2]["message"] and rows[2]["value"] is None
    assert not [p for p in out.iterdir() if p.name.endswith((".partial", ".tmp"))]


@pytest.mark.parametrize("command, spec", [("optimize", SPECS / "mls-soft-box.yaml"),
                                           ("kinematics", SPECS / "kinematics" / "sphere-on-plane.yaml")])
def test_optimize_and_kinematics_write_summary_parquet(tmp_path, command, spec):
    out = tmp_path / "out"
    _run(command, str(spec), "-o", str(out), "--format", "parquet")
    (row,) = assert_twin(out / "summary.csv")
    assert row["status"] == "ok" and row["spec"] == str(spec)


def test_shards_write_their_summary_parquet_and_merge_leaves_none_stale(tmp_path):
    specs = shard_specs(tmp_path / "specs", 3)
    out = tmp_path / "out"
    _run("analyze", *specs, "-o", str(out), "--format", "parquet")  # an earlier whole run into the same folder
    assert (out / "summary.parquet").is_file()
    for i in (1, 2):
        _run("analyze", *specs, "-o", str(out), "--format", "parquet", "--shard", f"{i}/2")
        rows = assert_twin(out / f"summary.shard-{i}-of-2.csv")
        assert [r["name"] for r in rows] == (["s0", "s2"] if i == 1 else ["s1"])
    # merge writes the tables as CSV only (no --format): the whole run's Parquet twins would pass for the merge's
    r = runner.invoke(app, ["merge", str(out), "-o", str(out), "-q"])
    assert r.exit_code == 0, r.output
    assert not (out / "summary.parquet").exists() and not (out / "contacts.parquet").exists()
    assert (out / "summary.shard-1-of-2.parquet").is_file() and (out / "summary.shard-2-of-2.parquet").is_file()
    assert [r["name"] for r in csv.DictReader((out / "summary.csv").open(newline=""))] == ["s0", "s1", "s2"]


def test_resume_rebuilds_summary_parquet(tmp_path):
    specs = shard_specs(tmp_path / "specs", 2)
    out = tmp_path / "out"
    _run("analyze", *specs, "-o", str(out), "--format", "parquet")
    (out / "summary.parquet").unlink()  # as after an interrupted run
    Path(specs[1]).write_text(SHARD_SPEC.format(name="s1", mass=0.7))  # one spec changed: computed again
    r = runner.invoke(app, ["analyze", *specs, "-o", str(out), "--format", "parquet", "--resume"])
    assert r.exit_code == 0 and r.output.count(": reused") == 1, r.output
    rows = assert_twin(out / "summary.csv")
    assert [r["name"] for r in rows] == ["s0", "s1"]


def test_a_run_without_parquet_removes_an_earlier_summary_parquet(tmp_path):
    (spec,) = shard_specs(tmp_path / "specs", 1)
    out = tmp_path / "out"
    _run("analyze", spec, "-o", str(out), "--format", "parquet")
    assert_twin(out / "summary.csv")
    Path(spec).write_text(SHARD_SPEC.format(name="s0", mass=0.9))
    _run("analyze", spec, "-o", str(out), "--format", "json")
    assert (out / "summary.csv").is_file() and not (out / "summary.parquet").exists()


def test_a_summary_parquet_that_cannot_be_written_is_one_line_and_leaves_no_earlier_one(tmp_path, monkeypatch):
    (spec,) = shard_specs(tmp_path / "specs", 1)
    out = tmp_path / "out"
    _run("analyze", spec, "-o", str(out), "--format", "parquet")
    Path(spec).write_text(SHARD_SPEC.format(name="s0", mass=0.9))  # new numbers

    def full(real):
        def place(src, dst, *a, **kw):
            if Path(dst).name == "summary.parquet":
                raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(dst))
            return real(src, dst, *a, **kw)
        return place

    # a file gets its name by a rename, or by a link where the file system has unnamed files (O_TMPFILE)
    monkeypatch.setattr(os, "replace", full(os.replace))
    monkeypatch.setattr(os, "link", full(os.link))
    r = runner.invoke(app, ["analyze", spec, "-o", str(out), "--format", "parquet", "-q"])
    assert r.exit_code == 1, r.output
    (line,) = r.output.strip().splitlines()
    assert "summary.parquet: not written" in line and "No space left" in line
    assert (out / "summary.csv").is_file() and not (out / "summary.parquet").exists()  # never the earlier run's
    assert not [p for p in out.iterdir() if p.name.endswith((".partial", ".tmp"))]
