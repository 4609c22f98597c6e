"""A serial batch's load takes the document its plan's peek read, only when it reads the very same bytes again."""
from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from graspcli.batch.runner import RunOptions, run_batch
from graspcli.spec import yamlio

ROOT = Path(__file__).resolve().parents[2]
SPEC = ROOT / "specs" / "cube-four-point.yaml"


@pytest.fixture(autouse=True)
def _empty():
    yamlio.drop_kept()
    yield
    yamlio.drop_kept()


def _parses(monkeypatch) -> list[str]:
    """The paths :func:`yamlio.parse_yaml` is called for from now on."""
    seen: list[str] = []
    real = yamlio.parse_yaml

    def counted(text, path=""):
        seen.append(path)
        return real(text, path)

    monkeypatch.setattr(yamlio, "parse_yaml", counted)
    return seen


def test_the_load_takes_the_peeked_document_once(tmp_path, monkeypatch):
    spec = tmp_path / "a.yaml"
    shutil.copy(SPEC, spec)
    fresh = yamlio.load_yaml_digest(spec)
    parses = _parses(monkeypatch)
    assert yamlio.peek_scalars(spec, ("name",), keep=True) == {("name",): fresh[0]["name"]}
    assert yamlio.load_yaml_digest(spec) == fresh
    assert parses == []  # the kept document, not a second parse
    assert yamlio.load_yaml_digest(spec) == fresh
    assert parses == [str(spec)]  # taken once: the next load parses


def test_a_spec_changed_after_the_peek_is_parsed_again(tmp_path, monkeypatch):
    spec = tmp_path / "a.yaml"
    shutil.copy(SPEC, spec)
    yamlio.peek_scalars(spec, ("name",), keep=True)
    spec.write_text(SPEC.read_text().replace("name: cube-four-point", "name: changed"))
    parses = _parses(monkeypatch)
    doc, sha = yamlio.load_yaml_digest(spec)
    assert doc["name"] == "changed" and parses == [str(spec)]
    assert not yamlio._KEPT


def test_without_keep_nothing_is_kept_and_the_store_is_bounded(tmp_path, monkeypatch):
    paths = []
    for i in range(4):
        paths.append(tmp_path / f"s{i}.yaml")
        shutil.copy(SPEC, paths[-1])
    yamlio.peek_scalars(paths[0], ("name",))
    assert not yamlio._KEPT
    monkeypatch.setattr(yamlio, "_KEPT_ENTRIES", 2)
    for p in paths:
        yamlio.peek_scalars(p, ("name",), keep=True)
    assert list(yamlio._KEPT) == [str(paths[0]), str(paths[1])]


def test_a_text_off_the_common_shape_is_not_kept(tmp_path):
    spec = tmp_path / "a.yaml"
    spec.write_text(SPEC.read_text().replace("name: cube-four-point", "name: 'quoted'"))
    assert yamlio.peek_scalars(spec, ("name",), keep=True) == {("name",): "quoted"}
    assert not yamlio._KEPT


@pytest.mark.parametrize("jobs", [1, 2])
def test_a_batch_leaves_nothing_kept_and_its_reports_are_the_same(tmp_path, monkeypatch, jobs):
    specs = tmp_path / "specs"
    specs.mkdir()
    for i in range(3):
        (specs / f"s{i}.yaml").write_text(SPEC.read_text().replace("name: cube-four-point", f"name: s{i}"))
    (specs / "dup.yaml").write_text(SPEC.read_text().replace("name: cube-four-point", "name: s0"))  # rejected
    paths = sorted(str(p) for p in specs.glob("*.yaml"))
    parses = _parses(monkeypatch)
    res = run_batch(paths, RunOptions(command="analyze", out_dir=tmp_path / "out", jobs=jobs))
    assert [o.state for o in res.outcomes] == ["ok", "invalid", "ok", "ok"]  # s0.yaml repeats dup.yaml's name
    assert not yamlio._KEPT
    if jobs == 1:
        # every loaded spec took its peeked document; dup.yaml, the first of the two that name s0, is loaded once
        # more by the plan, which gives the name to the first of them that is valid (graspcli.batch.units.plan)
        assert parses == [paths[0]]
    monkeypatch.setattr(yamlio, "_KEPT_ENTRIES", 0)  # the reference: every load parses afresh
    ref = run_batch(paths, RunOptions(command="analyze", out_dir=tmp_path / "ref", jobs=1))
    assert [o.state for o in ref.outcomes] == [o.state for o in res.outcomes]
    for f in sorted((tmp_path / "ref").glob("*.report.json")):
        assert (tmp_path / "out" / f.name).read_bytes() == f.read_bytes()


def test_a_shard_keeps_only_the_documents_it_loads(tmp_path, monkeypatch):
    from graspcli.batch.units import parse_shard

    specs = tmp_path / "specs"
    specs.mkdir()
    for i in range(4):
        (specs / f"s{i}.yaml").write_text(SPEC.read_text().replace("name: cube-four-point", f"name: s{i}"))
    paths = sorted(str(p) for p in specs.glob("*.yaml"))
    kept_sizes = []
    real = yamlio._take_kept

    def take(path, data):  # how many documents are kept when each load starts
        kept_sizes.append(len(yamlio._KEPT))
        return real(path, data)

    monkeypatch.setattr(yamlio, "_take_kept", take)
    parses = _parses(monkeypatch)
    res = run_batch(paths, RunOptions(command="analyze", out_dir=tmp_path / "out", shard=parse_shard("1/2")))
    assert [o.state for o in res.outcomes] == ["ok", "ok"]
    assert parses == [] and kept_sizes == [2, 1]  # the two this shard owns, none of the other's
    assert not yamlio._KEPT
