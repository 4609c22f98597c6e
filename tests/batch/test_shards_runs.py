"""``graspcli merge`` takes the shards of one run: one command, one ``--seed``; ``--format csv`` shards merge too."""
from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from typer.testing import CliRunner

from graspcli.batch import RunOptions, run_batch
from graspcli.batch.shards import manifest, merge
from graspcli.batch.units import Shard
from graspcli.cli.app import app

from conftest import SPECS, shard_specs

M1, M2 = "manifest.shard-1-of-2.json", "manifest.shard-2-of-2.json"


def _specs(d: Path) -> list[str]:
    """Three grasps, a legged spec (feet.csv) and a spec whose YAML does not parse (invalid, no name)."""
    paths = shard_specs(d / "specs", 3)
    (d / "specs" / "broken.yaml").write_text("name: [\n")
    return paths[:2] + [str(d / "specs" / "broken.yaml"), str(SPECS / "quadruped-stand.yaml"), paths[2]]


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> tuple[Path, list[str]]:
    """The batch run whole and as two shards into one folder, each with --format json and --format csv."""
    d = tmp_path_factory.mktemp("shard-runs")
    paths = _specs(d)
    for fmt in ("json", "csv"):
        assert run_batch(paths, RunOptions(out_dir=d / f"whole-{fmt}", formats=(fmt,))).exit_code == 2
        for i in (1, 2):
            res = run_batch(paths, RunOptions(out_dir=d / f"sh-{fmt}", shard=Shard(i, 2), formats=(fmt,)))
            assert res.exit_code == (2 if i == 1 else 0)  # shard 1 has the spec that does not parse
    return d, paths


@pytest.fixture
def json_shards(runs, tmp_path) -> Path:
    shutil.copytree(runs[0] / "sh-json", tmp_path / "sh")
    return tmp_path / "sh"


def _edit(folder: Path, name: str, **fields) -> None:
    doc = json.loads((folder / name).read_text())
    for k, v in fields.items():
        if v is ...:
            doc.pop(k, None)
        else:
            doc[k] = v
    (folder / name).write_text(json.dumps(doc))


def _tables(folder: Path) -> dict[str, bytes]:
    """summary.csv and the run's other tables (not the shards' parts, the per-spec files or run records)."""
    return {p.name: p.read_bytes() for p in sorted(folder.glob("*.csv"))
            if ".shard-" not in p.name and not p.name.startswith(("s0.", "s1.", "s2.", "quadruped-stand."))}


# -- one command ---------------------------------------------------------------------------------


def test_shards_of_different_commands_are_refused(runs, tmp_path):
    d, paths = runs
    out = tmp_path / "sh"
    assert run_batch(paths, RunOptions(out_dir=out, shard=Shard(1, 2))).exit_code == 2
    assert run_batch(paths, RunOptions(out_dir=out, shard=Shard(2, 2), command="optimize")).exit_code == 0
    res = merge([out])
    assert res.exit_code == 2 and res.rows == ()
    assert res.problems == (f"{out / M2}: command: this shard ran 'optimize', shard 1/2 ({out / M1}) ran 'analyze'; "
                            "merge takes the shards of one run (one command, one --seed)",)


def test_cli_refuses_mixed_commands_with_one_line_and_writes_nothing(json_shards, tmp_path):
    _edit(json_shards, M2, command="optimize")
    r = CliRunner().invoke(app, ["merge", str(json_shards), "-o", str(tmp_path / "m")])
    assert r.exit_code == 2 and isinstance(r.exception, SystemExit)
    assert len(r.output.strip().splitlines()) == 1 and "command: this shard ran 'optimize'" in r.output
    assert not (tmp_path / "m" / "summary.csv").exists()


# -- one seed ------------------------------------------------------------------------------------


def test_manifest_records_the_seed_when_given():
    shard = Shard(1, 2)
    assert manifest(shard, "analyze", 4, "0" * 64, [], seed=7)["seed"] == 7
    assert manifest(shard, "analyze", 4, "0" * 64, [], seed=None)["seed"] is None  # no --seed: the specs' own
    assert "seed" not in manifest(shard, "analyze", 4, "0" * 64, [])  # not given: unknown, as in older manifests


def test_a_run_writes_its_seed_into_the_manifest(runs, tmp_path):
    d, paths = runs
    assert run_batch(paths, RunOptions(out_dir=tmp_path / "a", shard=Shard(1, 2), seed=7)).exit_code == 2
    assert run_batch(paths, RunOptions(out_dir=tmp_path / "b", shard=Shard(2, 2))).exit_code == 0
    assert json.loads((tmp_path / "a" / M1).read_text())["seed"] == 7
    assert json.loads((tmp_path / "b" / M2).read_text())["seed"] is None
    res = merge([tmp_path / "a", tmp_path / "b"])
    assert res.exit_code == 2 and len(res.problems) == 1 and "seed: this shard ran with no --seed" in res.problems[0]


@pytest.mark.parametrize("s1, s2, shown", [(1, 2, "--seed 2"), (1, None, "no --seed"), (None, 3, "--seed 3")])
def test_shards_with_different_seeds_are_refused(json_shards, s1, s2, shown):
    _edit(json_shards, M1, seed=s1)
    _edit(json_shards, M2, seed=s2)
    res = merge([json_shards])
    assert res.exit_code == 2
    first = "no --seed" if s1 is None else f"--seed {s1}"
    assert res.problems == (f"{json_shards / M2}: seed: this shard ran with {shown}, shard 1/2 ({json_shards / M1}) "
                            f"with {first}; merge takes the shards of one run (one command, one --seed)",)


def test_a_manifest_without_a_seed_is_unknown_not_a_conflict(json_shards):
    _edit(json_shards, M1, seed=5)
    _edit(json_shards, M2, seed=...)  # written before manifests recorded the seed
    assert merge([json_shards]).exit_code == 2 and merge([json_shards]).problems == ()  # 2: the batch's invalid spec


@pytest.mark.parametrize("field, value", [("seed", "7"), ("seed", -1), ("seed", True), ("command", ""), ("command", 3)])
def test_a_malformed_seed_or_command_gets_a_located_line(json_shards, field, value):
    _edit(json_shards, M1, **{field: value})
    (p,) = merge([json_shards]).problems
    assert p.startswith(f"{json_shards / M1}: {field}: expected ")


# -- --format csv shards -------------------------------------------------------------------------


@pytest.mark.parametrize("fmt", ["csv", "json"])
def test_shards_merge_to_the_tables_of_one_run(runs, tmp_path, fmt):
    """summary.csv and every table, byte for byte, including an invalid spec that never got a name."""
    d, _ = runs
    out = tmp_path / "m"
    r = CliRunner().invoke(app, ["merge", str(d / f"sh-{fmt}"), "-o", str(out)])
    assert r.exit_code == 2, r.output  # the batch's own status: one spec is invalid
    assert r.output.strip().splitlines() == [f"graspcli merge: 5 specs: 4 ok, 1 invalid, 0 failed; summary in "
                                             f"{out / 'summary.csv'}"]
    merged, whole = _tables(out), _tables(d / f"whole-{fmt}")
    assert {"summary.csv", "contacts.csv", "feet.csv", "summary.grasp.csv", "summary.legged.csv"} <= set(whole)
    assert merged == whole
    assert merged["summary.csv"] == _tables(d / "whole-json")["summary.csv"]


@pytest.fixture
def csv_shards(runs, tmp_path) -> Path:
    shutil.copytree(runs[0] / "sh-csv", tmp_path / "sh")
    return tmp_path / "sh"


def test_a_csv_shard_without_its_report_csv_says_what_is_missing(csv_shards):
    (csv_shards / "s0.report.csv").unlink()
    (p,) = merge([csv_shards]).problems
    assert p == (f"{csv_shards / M1}: units[0].report: null for a spec that ran (state ok), and no NAME.report.json, "
                 "nor NAME.report.csv with NAME.run.json (--format csv), beside the manifest: its summary row would "
                 "be lost")


def test_a_csv_shard_whose_files_belong_to_another_spec_is_refused(csv_shards):
    shutil.copy(csv_shards / "s1.report.csv", csv_shards / "s0.report.csv")
    (p,) = merge([csv_shards]).problems
    assert p.startswith(f"{csv_shards / M1}: units[0].report: ") and "is not the summary of 's0'" in p
    shutil.copy(csv_shards / "s1.run.json", csv_shards / "s0.run.json")
    shutil.copy(csv_shards / "s1.report.csv", csv_shards / "s0.report.csv")
    rec = json.loads((csv_shards / "s0.run.json").read_text())
    rows = (csv_shards / "s0.report.csv").read_text().replace(",s1,", ",s0,")
    (csv_shards / "s0.report.csv").write_text(rows)
    (p,) = merge([csv_shards]).problems
    assert "is not the run record of" in p and rec["spec"].endswith("s1.yaml")


# -- a spec invalid before it had a name ----------------------------------------------------------


def test_an_invalid_spec_without_a_name_does_not_block_the_merge(json_shards):
    doc = json.loads((json_shards / M1).read_text())
    assert [u["name"] for u in doc["units"] if u["state"] == "invalid"] == [None]  # broken.yaml: no name known
    res = merge([json_shards])
    assert res.problems == () and res.exit_code == 2 and res.counts == {"ok": 4, "invalid": 1, "failed": 0}
    doc["units"][0]["name"] = None  # a spec that ran still needs its name (its report is named after it)
    (json_shards / M1).write_text(json.dumps(doc))
    assert any(p.startswith(f"{json_shards / M1}: units[0].name: expected a non-empty string")
               for p in merge([json_shards]).problems)


def test_the_manifests_seed_bound_is_the_specs():
    # two constants, since the batch layer imports no spec module: they must not drift apart
    from graspcli.batch import shards
    from graspcli.spec.schema import MAX_SEED

    assert shards.MAX_SEED == MAX_SEED
