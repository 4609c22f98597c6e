"""The subset reader gives libyaml's document for every text it reads, and leaves every other text (and every error) to it."""
from __future__ import annotations

import random
from pathlib import Path

import pytest

from graspcli.errors import SpecError
from graspcli.spec import yamlio
from graspcli.spec.yamlsubset import read_subset
from graspcli.tol import MAX_YAML_DEPTH
from tests.spec.test_yamlio_plain import _general  # the document as libyaml's node tree builds it

ROOT = Path(__file__).resolve().parents[2]


def _outcome(text: str):
    """repr of the general document (types included: 1, 1.0 and True differ), or the error's class."""
    try:
        return repr(_general(text))
    except Exception as exc:  # noqa: BLE001 - any failure: the subset must then have left the text alone
        return type(exc).__name__


def _check(text: str) -> bool:
    """Whether the subset read ``text``; when it did, its document is the general one."""
    doc = read_subset(text, yamlio.plain_tag)
    if doc is None:
        return False
    assert repr(doc) == _outcome(text), text
    return True


# words the resolvers treat in every way: strings, bools, nulls, numbers in every form, timestamps
WORDS = ["a", "box", "mu", "point", "soft-linear", "x_1", "a/b.stl", "-a", "a-", "--", "-.5x", ".", "..", "+", "+a",
         "yes", "No", "ON", "off", "true", "False", "null", "Null", "NULL", "nULL", "~", "y", "n", "Yes1",
         "0", "-0", "+0", "00", "01", "017", "0o17", "0x1f", "0b101", "1_000", "12", "-12", "+7", "1:30", "-1:30",
         "0.25", "-0.0300", "1.", "-1.", ".5", "-.5", "1.5e-3", "1.5E+3", "1.5e3", "1e5", "1e-5", "1.5e-", "0.5.5",
         ".inf", "-.Inf", ".nan", ".NaN", "2001-12-14", "2001-12-14 21:59:43.10", "1_0.5", "9" * 40, "1.0" + "0" * 30,
         "=", "<<", "!x", "&a", "*a", "%x", "@x", "`x", "?x", "a:b", "a#b", "a b", "'q'", '"q"', "|", ">", "a\tb"]


#: words the subset reads (the rest of WORDS sends a text to the general path)
COMMON = [w for w in WORDS[:56] if w not in ("~", "1_000", "1:30", "-1:30", "0x1f", "0b101", "0o17", "017", "00", "01")]


def _word(rng: random.Random) -> str:
    r = rng.random()
    if r < 0.3:
        return f"{rng.uniform(-1, 1):.{rng.randint(0, 6)}f}"
    return rng.choice(COMMON) if r < 0.97 else rng.choice(WORDS)


def _flow(rng: random.Random, depth: int) -> str:
    r = rng.random()
    sp = lambda: " " * rng.choice((0, 0, 0, 1, 1, 2))  # noqa: E731
    if depth > 3 or r < 0.45:
        return _word(rng)
    if r < 0.75:
        items = [_flow(rng, depth + 1) for _ in range(rng.randint(0, 4))]
        return "[" + sp() + (sp() + "," + rng.choice(("", " ", " "))).join(items) + sp() + "]"
    pairs = [f"{_word(rng)}{':' if rng.random() < 0.97 else ' :'}{' ' if rng.random() < 0.95 else rng.choice(('  ', ''))}"
             f"{_flow(rng, depth + 1)}"
             for _ in range(rng.randint(0, 4))]
    return "{" + sp() + ("," + rng.choice(("", " ", " "))).join(pairs) + sp() + "}"


def _block(rng: random.Random, indent: int, depth: int) -> list[str]:
    """Lines of a block mapping or sequence at ``indent``."""
    pad = " " * indent
    lines = []
    seq = depth > 1 and rng.random() < 0.35
    for _ in range(rng.randint(1, 4)):
        if rng.random() < 0.1:
            lines.append(rng.choice(("", "  ", "# note", pad + "# note: [x]", "   #")))
        comment = rng.choice(("",) * 12 + (" # c", "  #c: d", "#c"))
        if seq:
            lead = pad + "-" + " " * (rng.choice((1, 1, 1, 2)) if rng.random() < 0.97 else 0)
            if rng.random() < 0.4:  # ``- key: value`` and more keys at its column
                col = " " * len(lead)
                first = f"{_word(rng)}: {_flow(rng, depth)}"
                lines.append(lead + first + comment)
                for _ in range(rng.randint(0, 2)):
                    lines.append(col + f"{_word(rng)}: {_flow(rng, depth)}")
            else:
                lines.append(lead + _flow(rng, depth) + comment)
            continue
        key = _word(rng)
        sep = ":" if rng.random() < 0.97 else " :"
        if depth < 4 and rng.random() < 0.3:
            lines.append(pad + key + sep + (comment if comment.startswith(" ") else ""))
            deeper = indent + rng.choice((2, 2, 2, 4, 1)) if rng.random() < 0.97 else indent
            lines.extend(_block(rng, deeper, depth + 1))
        elif rng.random() < 0.05:
            lines.append(pad + key + sep)  # an empty value: null
        else:
            lines.append(pad + key + sep + " " * (rng.choice((1, 1, 1, 2)) if rng.random() < 0.97 else 0)
                         + _flow(rng, depth) + comment)
    return lines


def _document(rng: random.Random) -> str:
    lines = _block(rng, 0, 1)
    text = "\n".join(lines)
    return text + "\n" if rng.random() < 0.8 else text


PALETTE = [" ", " ", ":", "-", "#", ",", "[", "]", "{", "}", "\n", "\n  ", "a", "1", ".", "'", "\t", "*", "&", "!",
           "?", "|", ">", "~", "\r", "\u2028", "é", "..."]


def _mutated(rng: random.Random, text: str) -> str:
    for _ in range(rng.randint(1, 3)):
        i = rng.randrange(len(text) + 1)
        r = rng.random()
        if r < 0.4:
            text = text[:i] + rng.choice(PALETTE) + text[i:]
        elif r < 0.7:
            text = text[:i] + text[i + 1:]
        else:
            text = text[:i] + rng.choice(PALETTE) + text[i + 1:]
    return text


def test_random_documents_read_as_libyaml_reads_them():
    rng = random.Random(19)
    read = sum(_check(_document(rng)) for _ in range(4000))
    assert read > 1000  # the subset is what a spec is made of: many of these are read by it


def test_mutated_documents_read_as_libyaml_reads_them_or_are_left_to_it():
    rng = random.Random(1916)
    read = 0
    for _ in range(4000):
        base = _document(rng)
        read += _check(_mutated(rng, base))
    assert read > 200


def test_mutated_shipped_specs_read_as_libyaml_reads_them_or_are_left_to_it():
    rng = random.Random(2026)
    texts = [p.read_text() for d in ("specs", "hands") for p in sorted((ROOT / d).rglob("*.yaml"))]
    texts = [t for t in texts if read_subset(t, yamlio.plain_tag) is not None]
    assert texts
    read = sum(_check(_mutated(rng, rng.choice(texts))) for _ in range(3000))
    assert read > 100


@pytest.mark.parametrize("path", sorted(p for d in ("specs", "hands") for p in (ROOT / d).rglob("*.yaml")),
                         ids=lambda p: str(p.relative_to(ROOT)))
def test_every_shipped_file_reads_as_before(path):
    text = path.read_text()
    _check(text)
    assert repr(yamlio.parse_yaml(text, str(path))) == repr(_general(text))


def test_the_benchmark_spec_shape_is_in_the_subset():
    text = ("name: g\nobject: {shape: {box: [0.06, 0.06, 0.06]}, mass: 0.3}\ndefaults: {model: point, mu: 0.5000}\n"
            "contacts:\n  - {position: [0.03, 0.0100, -0.0200], normal: [-1, 0, 0]}\n"
            "  - position: [-0.03, 0, 0]\n    normal: [1, 0, 0]  # inward\n"
            "task: {gravity: [0, 0, -9.81]}\nanalysis: {quality: [epsilon_l1], cone_edges: 8}\n")
    assert _check(text)


@pytest.mark.parametrize("text", [
    "a: 1\na: 2\n",                       # a duplicate key: libyaml's error, with its place
    "a: {x: 1, x: 2}\n",
    "a: [1,\n  2]\n",                     # a flow collection over two lines
    "a: b\n  c\n",                        # a multi-line plain scalar
    "a: b c\n",                           # a scalar with a space
    "a:\n- 1\n",                          # an indentless sequence
    "a: 1\n---\nb: 2\n",                  # a second document
    "- 1\n",                              # not a mapping at the top
    "  a: 1\n",                           # an indented top
    "a: 0x1f\n",                          # a number in a form other than plain decimal
    "a: 2001-12-14\n",                    # a timestamp
    "a: 'q'\n",
    "a: [1, 2,]\n",
    "k" * 1100 + ": 1\n",                 # a key longer than libyaml's simple keys
])
def test_texts_outside_the_subset_are_left_to_the_general_path(text):
    assert read_subset(text, yamlio.plain_tag) is None


def test_a_document_at_the_depth_limit_is_left_to_the_general_path():
    deep = "a: " + "[" * MAX_YAML_DEPTH + "]" * MAX_YAML_DEPTH + "\n"
    assert read_subset(deep, yamlio.plain_tag) is None
    with pytest.raises(SpecError, match="nesting deeper"):
        yamlio.parse_yaml("a: " + "[" * (MAX_YAML_DEPTH + 1) + "]" * (MAX_YAML_DEPTH + 1) + "\n", "x.yaml")
