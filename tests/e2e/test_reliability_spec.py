"""Spec files as an adversary writes them: every attack is one located line, fast, bounded.

Bad bytes, alias bombs, deep nesting, huge numbers, FIFOs, devices and
symlinks to them, files beyond the size limit, merge-key names that dodge the
batch's duplicate-name check, long names, the limits of counts, the
attribution of shared keys, the literature's contact-model names, planar
primitives and the robust metrics' defaults.
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from contextlib import contextmanager
from pathlib import Path

import pytest

from graspcli import tol
from graspcli.errors import SpecError
from graspcli.spec import load_spec
from graspcli.spec.yamlio import load_yaml, peek_scalars, read_spec_bytes

from conftest import SPECS

ROOT = Path(__file__).resolve().parents[2]

GRASP = """\
object: {shape: {sphere: 0.05}%(obj)s}
contacts:
  - {position: [0, -0.05, 0], normal: [0, 1, 0]%(c0)s}
  - {position: [0, 0.05, 0], normal: [0, -1, 0]}
"""


def grasp(obj: str = "", c0: str = "", head: str = "", tail: str = "") -> str:
    return head + GRASP % {"obj": obj, "c0": c0} + tail


def write(tmp_path: Path, text: str | bytes, name: str = "s.yaml") -> Path:
    p = tmp_path / name
    if isinstance(text, bytes):
        p.write_bytes(text)
    else:
        p.write_text(text)
    return p


@contextmanager
def deadline(seconds: int):
    """Fail (instead of hanging the suite) when the body blocks for ``seconds``."""

    def boom(signum, frame):
        raise TimeoutError(f"blocked for more than {seconds} s")

    old = signal.signal(signal.SIGALRM, boom)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def problems(path: Path, seconds: int = 10) -> list[str]:
    """The lines a spec's load gives (asserting it fails with a SpecError, quickly)."""
    t0 = time.perf_counter()
    with deadline(seconds), pytest.raises(SpecError) as info:
        load_spec(path)
    assert time.perf_counter() - t0 < seconds
    lines = [p.line() for p in info.value.problems]
    assert lines and all("\n" not in ln for ln in lines), lines
    assert all(len(ln) < 600 for ln in lines), [len(ln) for ln in lines]
    return lines


def one(path: Path, field: str, fragment: str, seconds: int = 10) -> str:
    lines = problems(path, seconds)
    prefix = f"{path}: {field}: " if field else f"{path}: "
    assert any(ln.startswith(prefix) and fragment in ln for ln in lines), lines
    return next(ln for ln in lines if ln.startswith(prefix) and fragment in ln)


def test_the_written_fix_of_a_text_number_reads_as_that_number():
    """Every form YAML 1.1 leaves as text (no point, or an unsigned exponent) gets a fix that reads as the same float."""
    import random

    import yaml

    from graspcli.spec.schema import _text_number_fix

    rng = random.Random(3)
    for _ in range(2000):
        sign = rng.choice(["", "-", "+"])
        whole = rng.choice(["", "0", "5", "12", "007"])
        frac = rng.choice(["", ".", ".5", ".25"]) if whole else rng.choice([".5", ".25"])
        text = f"{sign}{whole}{frac}{rng.choice('eE')}{rng.choice(['', '-', '+'])}{rng.randint(0, 30)}"
        fix = _text_number_fix(text)
        assert fix is not None, text
        read = yaml.safe_load(text)
        if isinstance(read, str):  # YAML left it as text: the fix is a plain number of the same value
            written = fix.rsplit("write ", 1)[1]
            assert isinstance(yaml.safe_load(written), float), (text, written)
            assert yaml.safe_load(written) == float(text), (text, written)
        else:  # a number unquoted: only quotes could have made it a string
            assert "without quotes" in fix, (text, fix)
    assert _text_number_fix("left") is None and _text_number_fix(3.0) is None


# -- bytes ------------------------------------------------------------------

def test_bad_bytes_are_one_line(tmp_path):
    one(write(tmp_path, grasp().encode() + b"# \xff\xfe\n"), "", "not UTF-8 text (byte 0xff")
    one(write(tmp_path, b"name: a\x00b\n" + grasp().encode(), "nul.yaml"), "yaml", "")
    one(write(tmp_path, b"", "empty.yaml"), "", "empty file")


# -- alias bombs ------------------------------------------------------------

def _bomb(levels: int = 9, width: int = 10) -> str:
    out = "bomb0: &a0 [" + ", ".join(["1"] * width) + "]\n"
    for i in range(1, levels + 1):
        out += f"bomb{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * width) + "]\n"
    return out


@pytest.mark.parametrize("where", ["name", "contact", "com", "top"])
def test_alias_bomb_is_refused_while_counted(tmp_path, where):
    """10⁹ nodes from ~600 bytes: refused at the YAML level in well under a second."""
    if where == "name":
        text = _bomb() + "name: *a9\n" + grasp()
    elif where == "contact":
        text = _bomb() + grasp(c0=", mu: *a9")
    elif where == "com":
        text = _bomb() + grasp(obj=", center_of_mass: *a9")
    else:
        text = _bomb() + grasp()
    p = write(tmp_path, text)
    assert p.stat().st_size < 1000
    line = one(p, "yaml", f"more than {tol.MAX_YAML_NODES} nodes", seconds=5)  # expanded, it would never end
    assert "line " in line  # located


def test_small_alias_use_is_fine(tmp_path):
    text = "c: &c {model: point, mu: 0.4}\n".replace("c: ", "defaults: ") + grasp()
    assert load_spec(write(tmp_path, text)).contacts[0].mu == 0.4
    text = grasp(c0=", mu: &m 0.3").replace("[0, -1, 0]}", "[0, -1, 0], mu: *m}")
    spec = load_spec(write(tmp_path, text, "b.yaml"))
    assert [c.mu for c in spec.contacts] == [0.3, 0.3]


def test_recursive_alias(tmp_path):
    one(write(tmp_path, grasp(obj=", center_of_mass: &r [1, *r]")), "yaml", "recursive alias *r")


# -- nesting ----------------------------------------------------------------

@pytest.mark.parametrize("depth", [40, 990, 100_000])
def test_deep_nesting(tmp_path, depth):
    """990 levels reached Python's recursion limit; 60,000 crashed libyaml's composer."""
    text = grasp(obj=", center_of_mass: " + "[" * depth + "]" * depth)
    lines = problems(write(tmp_path, text))
    # the project's bound, or, when libyaml's scanner reads that far ahead before the first events come (PyYAML
    # >= 6.0.5 bundles a libyaml with its own limit of 1000 levels), libyaml's: either way one located line
    ours, libyamls = f"nesting deeper than {tol.MAX_YAML_DEPTH} levels", "exceeded maximum nesting depth"
    path = tmp_path / "s.yaml"
    assert len(lines) == 1 and lines[0].startswith(f"{path}: yaml: "), lines
    assert ours in lines[0] or (depth > 1000 and libyamls in lines[0]), lines


def test_deep_nesting_through_aliases(tmp_path):
    inner = "[" * 20 + "]" * 20  # 20 levels, then 15 more around each use: 35 > 32
    text = f"a: &d0 {inner}\n" + grasp(obj=", center_of_mass: " + "[" * 15 + "*d0" + "]" * 15)
    one(write(tmp_path, text), "yaml", "nests deeper than")


# -- numbers ----------------------------------------------------------------

def test_big_integers(tmp_path):
    one(write(tmp_path, grasp(obj=", mass: " + "9" * 400)), "object.mass", "an integer of 400 digits")
    # beyond Python's int-from-string limit (4300 digits): the YAML constructor itself fails
    one(write(tmp_path, grasp(obj=", mass: " + "9" * 5000), "b.yaml"), "yaml", "cannot build a value")
    one(write(tmp_path, grasp(c0=", position: [" + "9" * 400 + ", 0, 0]").replace("position: [0, -0.05, 0], ", ""),
              "c.yaml"), "contacts[0].position", "magnitude at most")


def test_absurd_magnitudes(tmp_path):
    one(write(tmp_path, grasp(obj=", mass: 1.0e+308")), "object.mass", f"at most {tol.MAX_MASS:g} kg")
    one(write(tmp_path, grasp(c0=", mu: 1.0e+300"), "m.yaml"), "contacts[0].mu", "numerically a half-space")
    one(write(tmp_path, grasp(obj=", torque_length: 1.0e+9"), "t.yaml"), "object.torque_length", "at most 1e+06 m")
    one(write(tmp_path, grasp(obj=", scale: 1.0e+8"), "sc.yaml"), "object.scale", "at most 1e+06")
    one(write(tmp_path, grasp(c0=", mu: 1e300"), "s.yaml"), "contacts[0].mu", "write 1.0e+3")  # YAML 1.1: a string
    one(write(tmp_path, grasp(c0=", mu: 1.0e-300"), "lo.yaml"), "contacts[0].mu", "use model 'frictionless'")
    one(write(tmp_path, grasp(obj=", scale: 1.0e-9"), "tiny.yaml"), "object.shape.sphere", "after scale, got 5e-11 m")
    one(write(tmp_path, grasp(c0=", model: soft, mu_torsion: 1.0e-300"), "mt.yaml"), "contacts[0].mu_torsion",
        "use model 'point'")
    text = grasp().replace("[0, -0.05, 0]", "[1.0e+7, 0, 0]")
    one(write(tmp_path, text, "p.yaml"), "contacts[0].position", "magnitude at most 1e+06")


def test_numbers_yaml_reads_as_text_say_how_to_write_them(tmp_path):
    """YAML 1.1 reads 5e-3 (no point in the mantissa) as a string, in a vector or a weight as in a scalar."""
    line = one(write(tmp_path, grasp().replace("[0, -0.05, 0]", "[5e-3, -0.05, 0]")), "contacts[0].position",
               "write 5.0e-3")
    assert "'5e-3' is a string: YAML reads 5e-3 as text" in line
    # quoted, the number is text whatever its form: the quotes are what to remove
    line = one(write(tmp_path, grasp().replace("[0, -0.05, 0]", "['0.01', -0.05, 0]"), "q.yaml"),
               "contacts[0].position", "write it without quotes")
    one(write(tmp_path, grasp(tail="forces: {objective: barrier, Wp: 1e3}\n"), "w.yaml"), "forces.Wp", "write 1.0e+3")
    one(write(tmp_path, grasp(tail="forces: {objective: barrier, Wb: [1, 2e2, 1, 1, 1, 1]}\n"), "d.yaml"), "forces.Wb",
        "'2e2' is a string")
    # a string that is no number gets no hint
    line = one(write(tmp_path, grasp().replace("[0, -0.05, 0]", "[left, -0.05, 0]"), "x.yaml"), "contacts[0].position",
               "expected a vector of numbers")
    assert "1.0e+3" not in line


def test_sane_magnitudes_pass(tmp_path):
    spec = load_spec(write(tmp_path, grasp(obj=", mass: 1000.0", c0=", mu: 100")))
    assert spec.mass == 1000.0 and spec.contacts[0].mu == 100.0
    spec = load_spec(write(tmp_path, grasp(c0=f", mu: {tol.MIN_MU:.1e}, model: soft, mu_torsion: {tol.MIN_MU_TORSION:.1e}"), "b.yaml"))
    assert spec.contacts[0].mu == tol.MIN_MU and spec.contacts[0].mu_torsion == tol.MIN_MU_TORSION


# -- files that are not regular files ---------------------------------------

def test_fifo_does_not_block(tmp_path):
    fifo = tmp_path / "pipe.yaml"
    os.mkfifo(fifo)
    one(fifo, "", "expected a regular file, got a FIFO", seconds=5)
    link = tmp_path / "link.yaml"
    link.symlink_to(fifo)
    one(link, "", "a FIFO", seconds=5)
    with deadline(5), pytest.raises(SpecError):
        peek_scalars(fifo, ("name",))


@pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="no /dev/zero")
def test_devices_and_symlinks_to_them(tmp_path):
    one(Path("/dev/zero"), "", "a character device", seconds=5)
    link = tmp_path / "zero.yaml"
    link.symlink_to("/dev/zero")
    one(link, "", "a character device", seconds=5)
    one(tmp_path, "", "a directory")
    with pytest.raises(SpecError, match="character device"):
        read_spec_bytes(link)


def test_size_limit_checked_before_reading(tmp_path, monkeypatch):
    p = tmp_path / "huge.yaml"
    with open(p, "wb") as fh:  # sparse: nothing is written, nothing must be read
        fh.truncate(tol.MAX_SPEC_BYTES + 1)
    read, real = [], os.read

    def counted(fd, n):
        data = real(fd, n)
        read.append(len(data))
        return data

    monkeypatch.setattr(os, "read", counted)
    one(p, "", f"exceeds the limit of {tol.MAX_SPEC_BYTES} bytes")
    monkeypatch.undo()
    assert sum(read) == 0
    assert len(read_spec_bytes(write(tmp_path, "a: 1\n", "ok.yaml"))) == 5


def test_many_nodes_without_aliases(tmp_path, monkeypatch):
    """A big flat file is stopped by the node count on the event stream, before nodes are built."""
    from graspcli.spec import yamlio

    def no_nodes(self):
        raise AssertionError("the composer built the document's nodes")

    monkeypatch.setattr(yamlio._UniqueKeyLoader, "get_single_node", no_nodes)
    n = tol.MAX_YAML_NODES + 10
    text = grasp(tail="analysis: {task_wrenches: [" + ", ".join(["1"] * n) + "]}\n")
    one(write(tmp_path, text), "yaml", "more than")


# -- merge keys and the batch's name peek ------------------------------------

ADVERSARIAL = [
    "<<: {name: victim}\n",
    "base: &b {name: victim}\n<<: *b\n",
    "<<: [{name: victim}, {name: other}]\n",
    "x: &b {name: victim, sampling: {candidates: 7}}\n<<: *b\n",
    "sampling: {<<: {candidates: 9}, method: surface}\n",
    "s: &s {candidates: 11}\nsampling: *s\n",
    "'name': quoted\n",
    "!!str name: tagged\n",
    "? name\n: complex-key\n",
    "name: &n alias-name\nother: *n\n",
    "<<: {name: merged}\nname: explicit\n",  # YAML: the written key overrides the merged one
    "name: explicit\n<<: {name: merged}\n",
    "<<: [{name: first}, {name: second}]\n",  # of several merged mappings the first wins
    "b: &b {<<: {name: inner}, name: outer}\n<<: *b\nx: *b\n",  # a flattened node shared twice
    "name: a\nname: b\n",  # a duplicate: both refuse it
    "<<: {name: a, name: b}\n",  # a duplicate inside a merged mapping
    "sampling: {candidates: 5, <<: {candidates: 6}}\n",
    "<<: 5\n",  # not a mapping to merge
    "name: [not, a, scalar]\n",
    "name: 12\n",
]


def _walk(raw, keys):
    out = {}
    for path in keys:
        node = raw
        for depth, key in enumerate(path):
            if not isinstance(node, dict) or key not in node:
                break
            node = node[key]
            prefix = path[: depth + 1]
            if depth + 1 < len(path):
                if isinstance(node, dict):
                    out[prefix] = True
            elif isinstance(node, (dict, list)):
                out[prefix] = True
            else:
                out[prefix] = node
    return out


@pytest.mark.parametrize("doc", ADVERSARIAL)
def test_peek_equals_full_load(tmp_path, doc):
    p = write(tmp_path, doc)
    keys = (("name",), ("sampling", "candidates"))
    try:
        raw = load_yaml(p)
    except SpecError:
        with pytest.raises(SpecError):
            peek_scalars(p, *keys)
        return
    assert peek_scalars(p, *keys) == _walk(raw, keys)


def test_merge_keys_follow_yaml(tmp_path):
    assert load_yaml(write(tmp_path, "<<: {name: merged, planar: true}\nname: explicit\n"))["name"] == "explicit"
    assert load_yaml(write(tmp_path, "<<: [{name: first}, {name: second}]\n"))["name"] == "first"
    for doc in ("name: a\nname: b\n", "<<: {name: a, name: b}\n"):
        with pytest.raises(SpecError, match="duplicate key 'name'"):
            load_yaml(write(tmp_path, doc))


def test_merge_key_name_cannot_overwrite_a_neighbour(tmp_path):
    from graspcli.batch.units import plan

    victim = write(tmp_path, grasp(head="name: victim\n"), "victim.yaml")
    attacker = write(tmp_path, grasp(head="<<: {name: victim}\n"), "attacker.yaml")
    assert load_spec(attacker).name == "victim"  # the full load takes the merged name ...
    _, rejected = plan([str(victim), str(attacker)])
    assert list(rejected) == [1] and "already used" in rejected[1][0]  # ... and so does the peek


# -- names ------------------------------------------------------------------

def test_long_and_odd_names(tmp_path):
    one(write(tmp_path, grasp(head=f"name: {'n' * 256}\n")), "name", f"at most {tol.MAX_NAME_BYTES} bytes")
    one(write(tmp_path, grasp(head="name: \"two\\nlines\"\n"), "b.yaml"), "name", "control characters")
    long_stem = write(tmp_path, grasp(), "s" * 240 + ".yaml")
    one(long_stem, "name", "stem is too long")
    assert load_spec(write(tmp_path, grasp(head=f"name: {'é' * 100}\n"), "c.yaml")).name == "é" * 100


def test_huge_values_give_short_lines(tmp_path):
    line = one(write(tmp_path, grasp(head=f"name: [{', '.join(['x' * 50] * 2000)}]\n")), "name", "non-empty name")
    assert len(line) < 400
    line = one(write(tmp_path, grasp(c0=", model: " + "q" * 100_000), "b.yaml"), "contacts[0].model", "expected one of")
    assert len(line) < 400
    line = one(write(tmp_path, grasp(tail="analysis: {quality: [" + "q" * 3000 + "]}\n"), "c.yaml"),
               "analysis.quality[0]", "unknown metric")
    assert len(line) < 600
    one(write(tmp_path, grasp(tail="forces: {method: " + "m" * 5000 + "}\n"), "d.yaml"), "forces.method",
        "at most 4096 characters")


def test_fmt_is_bounded_on_shared_structure():
    from graspcli.spec.schema import _fmt

    x: list = [1.5] * 10
    for _ in range(9):
        x = [x] * 10  # 10⁹ leaves, 100 lists
    with deadline(10):  # walking the 10⁹ leaves would take hours
        s = _fmt(x)
    assert len(s) <= tol.MAX_SHOWN_CHARS + 3


# -- limits of counts -------------------------------------------------------

SAMPLED = """\
object: {shape: {box: [0.1, 0.06, 0.04]}}
sampling: {%s}
"""


@pytest.mark.parametrize("text, field, fragment", [
    (SAMPLED % f"candidates: {tol.MAX_CANDIDATES + 1}", "sampling.candidates", f"at most {tol.MAX_CANDIDATES}"),
    (SAMPLED % "candidates: 1.0e+7", "sampling.candidates", "at most"),
    (SAMPLED % f"fingers: {tol.MAX_CONTACTS + 1}", "sampling.fingers", f"at most {tol.MAX_CONTACTS}"),
    (SAMPLED % f"max_draws: {tol.MAX_DRAWS + 1}", "sampling.max_draws", "at most"),
    (SAMPLED % "seed: -1", "sampling.seed", ">= 0"),
    (SAMPLED % f"seed: {2 ** 70}", "sampling.seed", "64-bit"),
    (grasp(tail=f"analysis: {{cone_edges: {tol.MAX_CONE_EDGES + 1}}}\n"), "analysis.cone_edges", f"at most {tol.MAX_CONE_EDGES}"),
    (grasp(tail=f"analysis: {{robust: {{samples: {tol.MAX_ROBUST_SAMPLES + 1}}}}}\n"), "analysis.robust.samples", "at most"),
])
def test_count_limits(tmp_path, text, field, fragment):
    one(write(tmp_path, text), field, fragment)


def test_list_limits_stop_early(tmp_path):
    # The count is refused before any entry is read: every entry below is malformed, and the one problem
    # reported is the count (validating the entries first would report thousands of lines).
    n = tol.MAX_TASK_WRENCHES + 1
    text = grasp(tail="analysis: {task_wrenches: [" + ", ".join(["[0, 0, 1]"] * n) + "]}\n")
    path = write(tmp_path, text)
    assert problems(path) == [f"{path}: analysis.task_wrenches: expected at most {tol.MAX_TASK_WRENCHES} entries, got {n}"]
    c = "  - {position: [0, -0.05], normal: [0, 1, 0, 5]}\n"
    text = "object: {shape: {sphere: 0.05}}\ncontacts:\n" + c * (tol.MAX_CONTACTS + 1)
    path = write(tmp_path, text, "c.yaml")
    assert problems(path) == [f"{path}: contacts: expected at most {tol.MAX_CONTACTS} entries, got {tol.MAX_CONTACTS + 1}"]


def test_workspace_axis_limit(tmp_path):
    text = (SPECS / "planar-four-cable.yaml").read_text()
    grid = "grid: {x: [-0.9, 0.9, 19], y: [-0.9, 0.9, 19]}"
    assert grid in text
    text = text.replace(grid, f"grid: {{x: [-0.1, 0.1, {tol.MAX_WORKSPACE_POINTS + 1}]}}")
    one(write(tmp_path, text), "workspace.grid.x", f"at most {tol.MAX_WORKSPACE_POINTS}")
    text = text.replace(f"{tol.MAX_WORKSPACE_POINTS + 1}]", "3]").replace("[-0.1, 0.1", "[-1.0e+9, 0.1")
    one(write(tmp_path, text, "b.yaml"), "workspace.grid.x", "magnitude at most")


def test_legged_and_cable_bounds(tmp_path):
    text = (SPECS / "quadruped-stand.yaml").read_text().replace("mass: 12.0", "mass: 1.0e+308")
    assert "1.0e+308" in text
    one(write(tmp_path, text), "body.mass", "at most")


DATA = Path(__file__).parents[1] / "data"
GOOD = sorted(SPECS.rglob("*.yaml")) + sorted(DATA.glob("*.yaml")) + sorted((DATA / "reference").glob("*.yaml"))


@pytest.mark.parametrize("path", GOOD, ids=lambda p: p.name)
def test_every_shipped_spec_is_within_the_limits(path):
    load_spec(path)


# -- attribution and hints --------------------------------------------------

def test_defaults_are_blamed_on_defaults(tmp_path):
    text = grasp(head="defaults: {model: soft, mu: 0.5}\n")
    lines = problems(write(tmp_path, text))
    assert len(lines) == 1 and ": defaults.mu_torsion: " in lines[0], lines
    text = grasp(head="defaults: {model: soft, mu: 0.5, mu_torsion: 0}\n")
    lines = problems(write(tmp_path, text, "b.yaml"))
    assert len(lines) == 1 and ": defaults.mu_torsion: " in lines[0], lines
    # a contact's own model without mu_torsion anywhere: the contact is at fault
    lines = problems(write(tmp_path, grasp(c0=", model: soft"), "c.yaml"))
    assert len(lines) == 1 and ": contacts[0].mu_torsion: " in lines[0], lines
    # planar: the torsion model of the defaults
    text = ("planar: true\ndefaults: {model: soft, mu_torsion: 0.01}\nobject: {shape: {disk: 0.05}}\n"
            "contacts:\n  - {position: [0, -0.05], normal: [0, 1]}\n  - {position: [0, 0.05], normal: [0, -1]}\n")
    lines = problems(write(tmp_path, text, "d.yaml"))
    assert len(lines) == 1 and ": defaults.model: " in lines[0], lines


def test_unknown_metric_with_a_hand(tmp_path):
    """An unknown metric in a spec with a hand is still one line (its hint once broke the hand's path)."""
    text = (SPECS / "sampling" / "mug-parallel-jaw.yaml").read_text()
    assert "quality: [epsilon_l1," in text and "../../" in text
    text = text.replace("../../", f"{ROOT}/").replace("quality: [epsilon_l1,", "quality: [eBsilon_l1,")
    one(write(tmp_path, text), "analysis.quality[0]", "did you mean 'epsilon_l1'?")


def test_unknown_keys_name_the_spec_keys_not_internal_ones(tmp_path):
    line = one(write(tmp_path, "object: {shape: {cube: 0.1}}\ncontacts: []\n"), "object.shape.cube", "unknown key")
    assert "sphere" in line and "rectangle" in line and "contacts" not in line and "object_" not in line
    line = one(write(tmp_path, grasp(obj=", objekt: 1"), "b.yaml"), "object.objekt", "unknown key")
    assert "object_" not in line and "mass" in line
    line = one(write(tmp_path, grasp().replace("object:", "objct:"), "c.yaml"), "objct", "unknown key")
    assert "did you mean 'object'?" in line


@pytest.mark.parametrize("alias, canonical", [
    ("soft_finger", "soft"), ("soft finger", "soft"), ("Soft-Finger", "soft"), ("SFC", "soft"),
    ("hard finger", "point"), ("hard_finger", "point"), ("hard-finger", "point"), ("PCWF", "point"),
    ("frictionless point", "frictionless"), ("FPC", "frictionless"), ("soft_linear", "soft-linear"),
])
def test_contact_model_aliases(tmp_path, alias, canonical):
    spec = load_spec(write(tmp_path, grasp(head=f"defaults: {{model: '{alias}', mu_torsion: 0.01}}\n")))
    assert {c.model.value for c in spec.contacts} == {canonical}


def test_model_near_miss_suggests_the_canonical_name(tmp_path):
    line = one(write(tmp_path, grasp(c0=", model: soft_fingr")), "contacts[0].model", "did you mean 'soft'?")
    assert "soft-linear" not in line.split("did you mean")[1]


# -- planar primitives ------------------------------------------------------

PLANAR = """\
planar: true
object: {shape: {%s}}
defaults: {model: point, mu: 0.4}
contacts:
  - {position: [0.0, -0.04], normal: [0, 1]}
  - {position: [0.0, 0.04], normal: [0, -1]}
"""


@pytest.mark.parametrize("shape, same", [
    ("disk: 0.04", "sphere: 0.04"),
    ("rectangle: [0.1, 0.08]", "box: [0.1, 0.08]"),
    ("ellipse: [0.06, 0.04]", "ellipsoid: [0.06, 0.04]"),
])
def test_planar_primitives_of_the_readme(tmp_path, shape, same):
    a = load_spec(write(tmp_path, PLANAR % shape, "a.yaml"))
    b = load_spec(write(tmp_path, PLANAR % same, "b.yaml"))
    assert a.body == b.body and a.planar
    assert a.torque_length == b.torque_length


def test_planar_shapes_refused_in_space(tmp_path):
    one(write(tmp_path, grasp().replace("sphere: 0.05", "disk: 0.05")), "object.shape.disk", "planar shape")
    one(write(tmp_path, (PLANAR % "cylinder: [0.04, 0.1]"), "c.yaml"), "object.shape.cylinder", "rectangle, disk or ellipse")


# -- robust metrics ---------------------------------------------------------

def test_robust_metrics_perturb_by_default(tmp_path):
    spec = load_spec(write(tmp_path, grasp(tail="analysis: {quality: [robust_epsilon_l1]}\n")))
    r = spec.robust
    assert (r.mu_sigma, r.position_sigma, r.normal_sigma) == (
        tol.ROBUST_MU_SIGMA, tol.ROBUST_POSITION_SIGMA, tol.ROBUST_NORMAL_SIGMA)
    assert min(r.mu_sigma, r.position_sigma, r.normal_sigma) > 0
    spec = load_spec(write(tmp_path, grasp(tail="analysis: {robust: {mu_sigma: 0}}\n"), "b.yaml"))
    assert spec.robust.mu_sigma == 0 and spec.robust.normal_sigma == tol.ROBUST_NORMAL_SIGMA


# -- the command line: one line per problem, exit 2 --------------------------

@pytest.mark.parametrize("command", ["validate", "analyze"])
def test_cli_load_failures_are_invalid_not_failed(tmp_path, command):
    bad = [
        write(tmp_path, grasp(obj=", mass: " + "9" * 400), "bigint.yaml"),
        write(tmp_path, grasp(obj=", mass: 1.0e+308"), "hugemass.yaml"),
        write(tmp_path, grasp(obj=", center_of_mass: " + "[" * 990 + "]" * 990), "deep.yaml"),
        write(tmp_path, _bomb() + grasp(), "bomb.yaml"),
        write(tmp_path, grasp().encode() + b"\xff", "bytes.yaml"),
    ]
    fifo = tmp_path / "fifo.yaml"
    os.mkfifo(fifo)
    bad.append(fifo)
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    out = ["-o", str(tmp_path / "out")] if command == "analyze" else []
    r = subprocess.run([sys.executable, "-m", "graspcli", command, *map(str, bad), *out], capture_output=True,
                       text=True, timeout=60, env=env, cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    assert "Traceback" not in r.stderr
    lines = [ln for ln in r.stderr.splitlines() if ln.strip() and not ln.startswith("graspcli ")]
    for p in bad:
        mine = [ln for ln in lines if ln.startswith(f"{p}: ")]
        assert len(mine) == 1, (p, lines)
    assert all(any(ln.startswith(f"{p}: ") for p in bad) for ln in lines), lines
    if command == "analyze":  # invalid input writes no report
        assert not list((tmp_path / "out").glob("*.report.json"))
