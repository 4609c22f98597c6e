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


def test_a_symlinked_spec_resolves_its_paths_in_the_links_folder(tmp_path):
    """As the docs say: the folder of the path given, not the link's target (a shell's view of the link)."""
    (tmp_path / "real").mkdir()
    (tmp_path / "links").mkdir()
    doc = yaml.safe_load((SPECS / "mls-scara-box.yaml").read_text())
    doc["hand"] = "scara.yaml"
    (tmp_path / "real" / "s.yaml").write_text(yaml.safe_dump(doc))
    (tmp_path / "real" / "scara.yaml").write_text((SPECS.parent / "hands" / "mls-scara.yaml").read_text())
    os.symlink("../real/s.yaml", tmp_path / "links" / "s.yaml")
    assert graspcli.load_spec(tmp_path / "real" / "s.yaml") is not None  # beside its target the hand is found
    with pytest.raises(SpecError, match=f"hand: hand file not found: {__import__('re').escape(str(tmp_path / 'links' / 'scara.yaml'))}"):
        graspcli.load_spec(tmp_path / "links" / "s.yaml")
