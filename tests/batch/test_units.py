"""The batch parent's cheap look into specs: report name and candidate count, without a full load."""
from __future__ import annotations

import pytest

from graspcli.pipeline import peek_unit as _peek
from graspcli.errors import SpecError
from graspcli.spec.yamlio import load_yaml, peek_scalars

from conftest import SPECS


@pytest.mark.parametrize("path", sorted(SPECS.rglob("*.yaml")), ids=lambda p: p.name)
def test_peek_agrees_with_a_full_load_on_every_shipped_spec(path):
    raw = load_yaml(path)
    sampling = raw.get("sampling")
    expected = 0
    if isinstance(sampling, dict):
        expected = sampling.get("candidates", 1000)
    assert _peek(str(path)) == (raw.get("name") or path.stem, expected)


def test_peek_cases(tmp_path):
    def peek(text):
        p = tmp_path / "s.yaml"
        p.write_text(text)
        return _peek(str(p))

    assert peek("name: a\nsampling: {method: antipodal}\n") == ("a", 1000)  # the schema's default
    assert peek("name: a\nsampling: {candidates: 37}\n") == ("a", 37)
    assert peek("name: a\nsampling: 5\n") == ("a", 0)  # not a mapping: the worker rejects it
    assert peek("sampling: {candidates: true}\n") == ("s", 0)  # no name: the file's stem
    assert peek("name: [1, 2]\n") == ("s", 0)
    assert peek("- 1\n- 2\n") == (None, 0)
    assert peek("name: a\n  bad: [\n") == (None, 0)  # malformed: the worker reports it


def test_peek_scalars_constructs_only_safe_scalars(tmp_path):
    p = tmp_path / "s.yaml"
    p.write_text("name: !!python/name:os.system\n")
    with pytest.raises(SpecError, match="python/name"):
        peek_scalars(p, ("name",))
    p.write_text("name: !!python/object/apply:os.system ['echo no']\n")
    assert peek_scalars(p, ("name",)) == {("name",): True}  # not a scalar: never constructed
    p.write_text("a: {b: 2.5e-3}\nc: x\n")
    assert peek_scalars(p, ("a", "b"), ("c",), ("d",)) == {("a",): True, ("a", "b"): 2.5e-3, ("c",): "x"}
