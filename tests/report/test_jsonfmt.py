"""Canonical JSON and atomic writes."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from graspcli.report import canonical, dumps_json, write_atomic, write_csv


def test_canonical_json():
    text = dumps_json({"b": np.float64(1 / 3), "a": [-0.0, np.int64(2), True, None], "c": np.array([1e-300, 2.5])})
    assert text == json.dumps(json.loads(text), sort_keys=True, indent=2) + "\n"
    data = json.loads(text)
    assert list(data) == ["a", "b", "c"]
    assert data["a"] == [0.0, 2, True, None] and math.copysign(1, data["a"][0]) == 1.0
    assert data["b"] == float(f"{1/3:.12g}")


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -float("inf")])
def test_non_finite_numbers_are_refused(bad):
    with pytest.raises(ValueError, match="non-finite"):
        dumps_json({"grasps": [{"value": bad}]})


def test_write_atomic_leaves_no_temporaries(tmp_path):
    f = tmp_path / "sub" / "x.json"
    write_atomic(f, "one\n")
    write_atomic(f, "two\n")
    assert f.read_text() == "two\n"
    assert [p.name for p in f.parent.iterdir()] == ["x.json"]


def test_write_atomic_keeps_the_old_file_when_writing_fails(tmp_path, monkeypatch):
    f = tmp_path / "x.json"
    write_atomic(f, "old\n")
    import os

    def fail(*a, **k):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", fail)
    with pytest.raises(OSError):
        write_atomic(f, "new\n")
    assert f.read_text() == "old\n"
    assert [p.name for p in tmp_path.iterdir()] == ["x.json"]


def test_csv_cells():
    text = write_csv([{"spec": "a.yaml", "force_closure": True, "value": 1 / 3, "message": None}], ("spec", "force_closure", "value", "message"))
    assert text.splitlines() == ["spec,force_closure,value,message", f"a.yaml,true,{float(f'{1/3:.12g}')},"]


def test_canonical_refuses_unknown_types():
    with pytest.raises(TypeError):
        canonical({"x": object()})


def test_written_files_have_the_usual_permissions(tmp_path):
    import os
    import stat

    f = tmp_path / "x.json"
    write_atomic(f, "{}\n")
    mask = os.umask(0)
    os.umask(mask)
    assert stat.S_IMODE(f.stat().st_mode) == 0o666 & ~mask
