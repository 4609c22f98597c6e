"""Messages that say what is wrong with the value given, not with another value."""
from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from graspcli.errors import SpecError
from graspcli.spec import load_spec

from conftest import SPECS


def _problems(tmp_path: Path, edit) -> list[str]:
    raw = yaml.safe_load((SPECS / "mls-soft-box.yaml").read_text())
    edit(raw)
    p = tmp_path / "s.yaml"
    p.write_text(yaml.safe_dump(raw))
    with pytest.raises(SpecError) as err:
        load_spec(p)
    return [f"{q.field}: {q.message}" for q in err.value.problems]


def test_a_nul_in_a_name_is_a_control_character_not_a_slash(tmp_path):
    got = _problems(tmp_path, lambda raw: raw.update(name="x\0y"))
    assert got == ["name: expected a name without control characters (line breaks, tabs...), got 'x\\x00y'"]


def test_a_normal_too_short_to_be_a_direction_says_where_the_line_is(tmp_path):
    got = _problems(tmp_path, lambda raw: raw["contacts"][0].update(normal=[0, 1e-13, 0]))
    assert got == ["contacts[0].normal: expected a direction longer than 1e-12 (a vector that short counts as zero), "
                   "got [0, 1e-13, 0]"]
    got = _problems(tmp_path, lambda raw: raw["contacts"][0].update(normal=[0, 0, 0]))
    assert got == ["contacts[0].normal: expected a non-zero 3-vector, got [0, 0, 0]"]
