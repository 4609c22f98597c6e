"""YAML 1.1 number forms whose value is not what their digits say are refused at their field, not read silently.

PyYAML reads ``1:30`` as the base-60 number 90 and ``017`` as the octal 15;
a spec that writes either almost certainly meant something else (YAML 1.2
reads ``1:30`` as text and ``017`` as 17). Every file a spec run reads (the
spec, its hand file) refuses them with the field's path; the other forms
keep the value they say (``1_000``, ``0x1F``, ``0b11``, ``yes``), or were
refused already (``.inf``, ``.nan``, ``y``).
"""
from __future__ import annotations

import random
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from graspcli.errors import SpecError
from graspcli.spec import load_spec, yamlio

ROOT = Path(__file__).resolve().parents[2]

GRASP = """\
name: {name}
object:
  shape: {{box: [0.1, 0.1, 0.1]}}
  mass: {mass}
contacts:
  - {{position: [0, -0.05, 0], normal: [0, 1, 0], model: soft, mu: 0.6, mu_torsion: 0.01}}
  - {{position: [0, 0.05, 0], normal: [0, -1, 0], model: soft, mu: 0.6, mu_torsion: {torsion}}}
task: {{gravity: [0, 0, -9.81]}}
"""


def _grasp(tmp_path: Path, name: str = "box", mass: str = "0.5", torsion: str = "0.01") -> Path:
    p = tmp_path / "s.yaml"
    p.write_text(GRASP.format(name=name, mass=mass, torsion=torsion))
    return p


def _lines(path: Path) -> list[str]:
    with pytest.raises(SpecError) as err:
        load_spec(path)
    return [f"{q.field}: {q.message}" for q in err.value.problems]


BASE_60 = "is a YAML 1.1 base-60 number ({}); write the number itself (or quote it for text)"
OCTAL = "is a YAML 1.1 octal number ({}); write it without the leading zero (or quote it for text)"


@pytest.mark.parametrize("field, text, message", [
    ("mass", "1:30", f"object.mass: '1:30' {BASE_60.format(90)}"),
    ("mass", "-1:30", f"object.mass: '-1:30' {BASE_60.format(-90)}"),
    ("mass", "1:30.5", f"object.mass: '1:30.5' {BASE_60.format(90.5)}"),
    ("mass", "190:20:30", f"object.mass: '190:20:30' {BASE_60.format(685230)}"),
    ("mass", "017", f"object.mass: '017' {OCTAL.format(15)}"),
    ("mass", "0_17", f"object.mass: '0_17' {OCTAL.format(15)}"),
    ("mass", "+00", f"object.mass: '+00' {OCTAL.format(0)}"),
    ("torsion", "[1:0]", f"contacts[1].mu_torsion[0]: '1:0' {BASE_60.format(60)}"),
    ("name", "1:30", f"name: '1:30' {BASE_60.format(90)}"),
])
def test_a_yaml11_only_number_is_refused_at_its_field(tmp_path, field, text, message):
    assert _lines(_grasp(tmp_path, **{field: text})) == [message]


def test_the_command_line_says_so_in_one_line(tmp_path):
    p = _grasp(tmp_path, mass="1:30")
    r = subprocess.run([sys.executable, "-m", "graspcli", "analyze", str(p), "-o", "-", "-q"],
                       capture_output=True, text=True)
    assert r.returncode == 2, r.stderr
    assert r.stdout == ""
    assert f"{p}: object.mass: '1:30' {BASE_60.format(90)}" in r.stderr.splitlines(), r.stderr
    assert "Traceback" not in r.stderr


@pytest.mark.parametrize("old, new, message", [
    ("anchor: [1.0, 1.0]", "anchor: [1:0, 1.0]", f"cables[1].anchor[0]: '1:0' {BASE_60.format(60)}"),
    ("x: [-0.9, 0.9, 19]", "x: [-0.9, 0.9, 023]", f"workspace.grid.x[2]: '023' {OCTAL.format(19)}"),
])
def test_a_vector_element_and_a_workspace_count_are_located(tmp_path, old, new, message):
    doc = (ROOT / "specs" / "planar-four-cable.yaml").read_text()
    assert old in doc
    p = tmp_path / "c.yaml"
    p.write_text(doc.replace(old, new, 1))
    assert _lines(p) == [message]


def test_a_hand_file_refuses_them_too(tmp_path):
    for d in ("specs", "hands"):
        shutil.copytree(ROOT / d, tmp_path / d)
    hand = tmp_path / "hands" / "three-finger.yaml"
    hand.write_text(hand.read_text().replace("radius: 0.012", "radius: 012", 1))
    with pytest.raises(SpecError) as err:
        load_spec(tmp_path / "specs" / "three-finger-cylinder.yaml")
    spec = tmp_path / "specs" / "three-finger-cylinder.yaml"
    assert [pr.line() for pr in err.value.problems] == [f"{hand}: fingers[0].radius: '012' {OCTAL.format(10)} "
                                                        f"(the hand file of {spec})"]


def test_a_peek_refuses_them_as_the_load_does(tmp_path):
    p = _grasp(tmp_path, name="1:30")
    with pytest.raises(SpecError) as err:
        yamlio.peek_scalars(p, ("name",))
    assert [pr.line() for pr in err.value.problems] == [f"{p}: name: '1:30' {BASE_60.format(90)}"]
    p.write_text("system: grasp\nobject: {mass: 017}\n")  # not a peeked key: the load would refuse it next
    with pytest.raises(SpecError, match="object.mass: '017' is a YAML 1.1 octal"):
        yamlio.peek_scalars(p, ("system",))
    p.write_text("system: grasp\nname: '017'  # 12:30, quoted\n")  # text, and a comment
    assert yamlio.peek_scalars(p, ("system",), ("name",)) == {("system",): "grasp", ("name",): "017"}


@pytest.mark.parametrize("text, value", [
    ("1_000", 1000), ("1_0.5", 10.5), ("0x1F", 31), ("0b11", 3), ("0", 0), ("-0", 0), ("0.5", 0.5), ("00.5", 0.5),
    ("0:15", "0:15"), ("0o17", "0o17"), ("yes", True), ("off", False), ("y", "y"),
])
def test_the_other_forms_keep_their_values(tmp_path, text, value):
    p = tmp_path / "k.yaml"
    p.write_text(f"k: {text}\nl: [{text}]\n")
    doc = yamlio.load_yaml(p)
    assert doc == {"k": value, "l": [value]} and type(doc["k"]) is type(value)


@pytest.mark.parametrize("text, message", [
    (".inf", "object.mass: expected a finite number, got inf"),
    (".nan", "object.mass: expected a finite number, got nan"),
    ("yes", "object.mass: expected a number, got True"),
    ("2001-12-14", "object.mass: expected a number, got <date>"),
])
def test_values_of_other_types_were_and_are_refused_by_the_field(tmp_path, text, message):
    assert _lines(_grasp(tmp_path, mass=text)) == [message]


def _safe(text: str):
    return yaml.load(text, Loader=yaml.SafeLoader)


def _strict(text: str, path: str = "w.yaml"):
    """The document a spec file of ``text`` loads to."""
    doc = yamlio.parse_yaml(text, path)
    yamlio.refuse_yaml11_numbers(text, path)
    return doc


def test_every_refused_word_is_one_the_safe_loader_reads_as_base_60_or_octal():
    """The spec loads read every other plain word as the safe loader does; the refused ones only differ."""
    rng = random.Random(11)
    chars = "0123456789.-+_:xob"
    words = ["0", "-0", "00", "07", "08", "017", "0_", "0x1F", "0b101", "1_000", "1:30", "1:60", "190:20:30.15",
             "-1:3", "1:3:5", ".inf", "1.5", "0.0_1"]
    words += ["".join(rng.choice(chars) for _ in range(rng.randint(1, 8))) for _ in range(3000)]
    refused = 0
    for w in words:
        text = f"k: {w}\nl: [{w}, {w}]\nm:\n  - {w}\n  - {{x: {w}}}\n"
        try:
            expected = _safe(text)
        except (yaml.YAMLError, ValueError):
            continue
        tag = yamlio.plain_tag(w)
        body = w.lstrip("+-").replace("_", "")
        yaml11 = (tag.endswith((":int", ":float")) and ":" in w) or (
            tag.endswith(":int") and body[:1] == "0" and body != "0" and body[1:2] not in ("b", "x"))
        try:
            got = _strict(text)
        except SpecError as exc:
            assert yaml11, (w, exc.problems[0].line())
            assert exc.problems[0].field == "k" and ("base-60" in exc.problems[0].message) == (":" in w), w
            refused += 1
            continue
        assert not yaml11, w
        assert repr(got) == repr(expected), w
    assert refused > 50


def test_every_shipped_file_reads_as_before():
    for path in sorted(p for d in ("specs", "hands") for p in (ROOT / d).rglob("*.yaml")):
        text = path.read_text()
        assert repr(_strict(text, str(path))) == repr(_safe(text)), path
