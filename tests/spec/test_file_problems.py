"""A hand file or mesh that is not a regular file says what it is, not "not found"."""
from __future__ import annotations

import os
from pathlib import Path

import pytest
import yaml

import graspcli
from graspcli.errors import SpecError

SPECS = Path(__file__).resolve().parents[2] / "specs"


def _targets(tmp_path: Path) -> dict[str, tuple[str, str]]:
    os.symlink("loop", tmp_path / "loop")
    (tmp_path / "folder").mkdir()
    return {"missing": (str(tmp_path / "nothing.yaml"), "not found"),
            "device": ("/dev/null", "is a character device, not a regular file"),
            "folder": (str(tmp_path / "folder"), "is a directory, not a regular file"),
            "loop": (str(tmp_path / "loop"), "cannot be read (Too many levels of symbolic links)")}


@pytest.mark.parametrize("which", ["missing", "device", "folder", "loop"])
def test_a_hand_file_that_is_not_a_file_says_what_it_is(tmp_path, which):
    doc = yaml.safe_load((SPECS / "mls-scara-box.yaml").read_text())
    target, words = _targets(tmp_path)[which]
    doc["hand"] = target
    with pytest.raises(SpecError, match=f"hand: hand file {__import__('re').escape(words)}: "):
        graspcli.load_spec(doc, base=SPECS)


@pytest.mark.parametrize("which", ["missing", "device", "folder", "loop"])
def test_a_mesh_that_is_not_a_file_says_what_it_is(tmp_path, which):
    target, words = _targets(tmp_path)[which]
    doc = {"object": {"mesh": target}, "contacts": [{"position": [0, 0, 0.05], "normal": [0, 0, -1]}]}
    with pytest.raises(SpecError, match=f"object.mesh: mesh file {__import__('re').escape(words)}: "):
        graspcli.load_spec(doc)
