"""A report name taken from the spec file's stem passes the checks of a ``name:`` value, in every spec kind."""
from __future__ import annotations

import hashlib
import re
from pathlib import Path

import pytest
import yaml

from graspcli.errors import SpecError
from graspcli.spec import SYSTEMS, load_spec

from conftest import SPECS

#: one shipped spec of each system, read without its ``name:`` so that the stem names the report
KINDS = {"grasp": "mls-soft-box.yaml", "legged": "quadruped-stand.yaml", "cable": "planar-four-cable.yaml",
         "kinematics": "kinematics/sphere-on-plane.yaml"}
#: stems a ``name:`` may not hold: a line break, a tab, '.' (the file ``..yaml``), a format character
BAD_STEMS = ["a\nb", "tab\tx", ".", "zero\u200bwidth"]


def _unnamed(system: str) -> dict:
    raw = yaml.safe_load((SPECS / KINDS[system]).read_text())
    raw.pop("name", None)
    return raw


def _write(folder: Path, stem: str, raw: dict) -> Path:
    path = folder / f"{stem}.yaml"
    path.write_text(yaml.safe_dump(raw))
    return path


@pytest.mark.parametrize("system", list(KINDS))
@pytest.mark.parametrize("stem", BAD_STEMS)
def test_a_stem_that_cannot_be_a_name_makes_the_spec_invalid(tmp_path, system, stem):
    path = _write(tmp_path, stem, _unnamed(system))
    assert Path(path).stem == stem
    with pytest.raises(SpecError) as info:
        load_spec(path)
    (problem,) = info.value.problems
    assert problem.field == "name"
    assert "the file name cannot be a report name" in problem.message and "give 'name:' in the spec" in problem.message
    assert "\n" not in problem.line() and "\t" not in problem.line()  # one stderr line


@pytest.mark.parametrize("system", list(KINDS))
@pytest.mark.parametrize("stem", BAD_STEMS)
def test_each_kinds_loader_checks_the_stem_too(system, stem):
    # the loaders behind load_spec (what a mapping or a caller of SYSTEMS reaches) check it themselves
    raw = _unnamed(system)
    path = str(SPECS / Path(KINDS[system]).parent / f"{stem}.yaml")  # relative files resolve as for the shipped spec
    with pytest.raises(SpecError, match=re.escape("the file name cannot be a report name")):
        SYSTEMS[system](raw, path, hashlib.sha256(b"").hexdigest())


@pytest.mark.parametrize("system", list(KINDS))
def test_a_normal_stem_is_the_report_name_unchanged(tmp_path, system):
    assert load_spec(_write(tmp_path, "my spec-1.v2", _unnamed(system))).name == "my spec-1.v2"
    named = _unnamed(system) | {"name": "given"}
    assert load_spec(_write(tmp_path, "..", named)).name == "given"  # a name: makes any stem fine


def test_a_long_stem_still_says_so(tmp_path):
    with pytest.raises(SpecError, match="stem is too long.*give 'name:' in the spec"):
        load_spec(_write(tmp_path, "s" * 240, _unnamed("grasp")))
