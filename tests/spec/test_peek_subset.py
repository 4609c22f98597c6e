"""peek_scalars reads a text of the common shape through the subset reader, with the node path's answers."""
from __future__ import annotations

import random

import pytest

from graspcli.errors import SpecError
from graspcli.spec import yamlio
from graspcli.spec.yamlsubset import read_subset
from tests.spec.test_yamlsubset import ROOT, _document, _mutated

KEYS = (("name",), ("sampling", "candidates"), ("object",), ("contacts",), ("object", "shape", "box"),
        ("defaults", "mu"), ("a",), ("a", "b"), ("mu",), ("box", "a", "x_1"))


def _peek(path, general: bool):
    """peek_scalars' answer (or its error's text), through the node path alone when ``general``."""
    real = yamlio.read_subset
    if general:
        yamlio.read_subset = lambda text, tag_of: None
    try:
        return repr(yamlio.peek_scalars(path, *KEYS))
    except SpecError as exc:
        return f"SpecError: {exc}"
    finally:
        yamlio.read_subset = real


def _texts():
    rng = random.Random(2217)
    shipped = [p.read_text() for d in ("specs", "hands") for p in sorted((ROOT / d).rglob("*.yaml"))]
    out = list(shipped)
    out += [_document(rng) for _ in range(1500)]
    out += [_mutated(rng, _document(rng)) for _ in range(1500)]
    out += [_mutated(rng, rng.choice(shipped)) for _ in range(1000)]
    return out


def test_peek_through_the_subset_is_the_node_paths_peek(tmp_path):
    path = tmp_path / "s.yaml"
    read = 0
    for text in _texts():
        path.write_text(text)
        assert _peek(path, general=False) == _peek(path, general=True), text
        read += read_subset(text, yamlio.plain_tag) is not None
    assert read > 500  # the fast path was taken often


@pytest.mark.parametrize("text, expected", [
    ("name: g\nsampling: {candidates: 40}\n", {("name",): "g", ("sampling",): True, ("sampling", "candidates"): 40}),
    ("name: 12\nsampling:\n", {("name",): 12, ("sampling",): None}),
    ("sampling: 5\nobject: {shape: {box: [1, 2, 3]}}\n",
     {("sampling",): 5, ("object",): True, ("object", "shape"): True, ("object", "shape", "box"): True}),
])
def test_peek_answers(tmp_path, text, expected):
    path = tmp_path / "s.yaml"
    path.write_text(text)
    assert read_subset(text, yamlio.plain_tag) is not None
    keys = tuple(dict.fromkeys(k for k in expected if len(k) == max(len(j) for j in expected if j[0] == k[0])))
    assert yamlio.peek_scalars(path, *keys) == expected
