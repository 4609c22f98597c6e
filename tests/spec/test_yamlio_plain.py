"""The plain construction of a spec's YAML gives the loader's own document, and leaves every error to it."""
from __future__ import annotations

from pathlib import Path

import pytest

from graspcli.errors import SpecError
from graspcli.spec import yamlio

ROOT = Path(__file__).resolve().parents[2]


def _general(text: str):
    """The document as the general construction builds it (before the plain path existed)."""
    loader = yamlio._UniqueKeyLoader(text)
    try:
        root = yamlio._compose(text, loader)
        return None if root is None else loader.construct_document(root)
    finally:
        loader.dispose()


PLAIN = [
    "a: 1\nb: {x: [1, 2.5, true, null, ~, 0x1f, 0o17, 1e3, .inf, -.inf, '3', \"q\\tq\"]}\n",
    "a: yes\nb: No\nc: on\nd: OFF\n",
    "- a\n- {b: c}\n- [[], {}]\n",
    "null: 1\n3: three\n2.5: x\ntrue: t\n",
    "x: &anchor 1\ny: 2\n",  # an anchor without an alias is plain
    "",
    "# only a comment\n",
    "when: 2001-12-14\n",  # a timestamp: not plain, built by the loader
    "b: !!binary aGVsbG8=\n",
]


@pytest.mark.parametrize("text", PLAIN)
def test_plain_documents_are_the_loaders(text):
    assert repr(yamlio.parse_yaml(text, "x.yaml")) == repr(_general(text))


@pytest.mark.parametrize("path", sorted(p for d in ("specs", "hands") for p in (ROOT / d).rglob("*.yaml")),
                         ids=lambda p: str(p.relative_to(ROOT)))
def test_every_shipped_file_reads_as_before(path):
    text = path.read_text()
    assert repr(yamlio.parse_yaml(text, str(path))) == repr(_general(text))


@pytest.mark.parametrize("text, message", [
    ("a: 1\na: 2\n", "duplicate key 'a'"),
    ("1: a\n1.0: b\n", "duplicate key 1.0"),
    ("null: 1\n~: 2\n", "duplicate key None"),
    ("? [1]\n: 2\n", "unhashable"),
    ("a: " + "9" * 5000 + "\n", "cannot build a value"),
    ("base: &b {x: 1}\nspec:\n  <<: *b\n  x: 2\n  x: 3\n", "duplicate key 'x'"),
])
def test_errors_are_the_general_constructions(text, message):
    with pytest.raises(SpecError, match=message):
        yamlio.parse_yaml(text, "x.yaml")


def test_a_merge_key_still_merges():
    doc = yamlio.parse_yaml("base: &b {x: 1, y: 2}\nspec:\n  <<: *b\n  y: 3\n", "x.yaml")
    assert doc["spec"] == {"x": 1, "y": 3}
