"""The common shape of a spec's YAML read in Python, without libyaml's node tree.

Nearly every spec is a block mapping of ``key: value`` lines whose values are
plain words, plain decimal numbers, single-line flow collections of them, or
nested blocks (mappings, and sequences of entries such as
``- {position: [0.03, 0, 0], normal: [-1, 0, 0]}`` or ``- position: [...]``).
For such a text, building libyaml's node tree and then the document costs
several times what reading the lines does. :func:`read_subset` reads exactly
that subset and answers None for anything outside it — a quoted or
multi-line scalar, a tag, an anchor, a scalar with a space, a flow collection
over several lines, a duplicate key, a number in any but its plain decimal
form, an indentless sequence, a tab, a non-ASCII character — so that the
caller reads the text the general way, which gives the same document or the
located error. The subset is kept narrow on purpose: every construct in it
reads the same under YAML 1.1's rules, whoever parses it (the tests compare
it with the general path on thousands of random and mutated texts).
"""
from __future__ import annotations

import re
from collections.abc import Callable
from typing import Any

from graspcli.tol import MAX_YAML_DEPTH

_STR_TAG = "tag:yaml.org,2002:str"
_INT_TAG = "tag:yaml.org,2002:int"
_FLOAT_TAG = "tag:yaml.org,2002:float"
_BOOL_TAG = "tag:yaml.org,2002:bool"
_NULL_TAG = "tag:yaml.org,2002:null"

#: a plain word: characters that neither start an indicator nor end a plain scalar in either context
#: (a leading '-' only before another word character, where it cannot be a sequence entry); always the
#: longest run (the lookahead), so that a text splits into tokens one way only
_WORD = r"(?:[A-Za-z0-9_./+]|-(?=[A-Za-z0-9_./+-]))[A-Za-z0-9_./+-]*(?![A-Za-z0-9_./+-])"
#: anything but printable ASCII and the newline (tabs, carriage returns, other line breaks, BOMs: the general path)
_OUTSIDE = re.compile(r"[^\x20-\x7e\n]")
#: a plain decimal: an int that only the int resolver matches, or a float in the float resolver's first form
#: (both are built as ``int``/``float`` of the text, see :func:`plain_number`)
_DEC = r"[-+]?(?:[0-9]+\.[0-9]*(?:[eE][-+][0-9]+)?|0|[1-9][0-9]*)"
_DECIMAL = re.compile(_DEC)
#: a flat flow sequence of plain decimals (a position, a normal), read as one token
_FLAT = rf"\[ *{_DEC}(?: *, *{_DEC})* *\]"
#: a flow token (flat decimal sequences, words, flow indicators, ': ' for a mapping value) after its spaces
_FLOW_TOKEN = re.compile(rf" *({_FLAT}|[\[\]{{}},]|:(?= )|{_WORD})")
#: a block mapping entry: ``word:`` at the end of the line or before a space
_KEY = re.compile(rf"({_WORD}):(?: +|$)")
_INDICATORS = frozenset("[]{},:")
#: longest key read here: libyaml refuses a simple key of more than 1024 characters
_KEY_CHARS = 1000
_BOOLS = {"yes": True, "no": False, "true": True, "false": False, "on": True, "off": False}
_DIGITS = frozenset("0123456789")


class _Outside(Exception):
    """The text leaves the subset: the caller reads it the general way."""


def read_subset(text: str, tag_of: Callable[[str], str]) -> dict[str, Any] | None:
    """The document of ``text`` when it is a block mapping in the subset (see the module's docstring), else None.

    ``tag_of`` gives a plain scalar's tag from its text, as the loader's
    implicit resolvers do; a scalar whose tag is not str, bool, null, or a
    plain decimal int/float leaves the subset.
    """
    if _OUTSIDE.search(text) is not None:
        return None
    lines: list[tuple[int, str]] = []
    for raw in text.split("\n"):
        content = raw.lstrip(" ")
        if not content or content[0] == "#":
            continue  # blank and comment lines, at any indentation
        indent = len(raw) - len(content)
        hash_at = content.find("#")
        if hash_at > 0:  # no word holds '#': it starts a comment, which needs a space before it
            if content[hash_at - 1] != " ":
                return None
            content = content[:hash_at]
        content = content.rstrip(" ")
        if indent == 0 and content[:3] in ("---", "..."):  # document markers
            return None
        lines.append((indent, content))
    if not lines or lines[0][0] != 0:
        return None
    reader = _Reader(lines, tag_of)
    try:
        doc, end = reader.mapping(0, 0, 1)
    except (_Outside, IndexError, ValueError, OverflowError):  # ValueError: int() of too many digits
        return None
    return doc if end == len(lines) else None


class _Reader:
    """Block structure by indentation over ``(indent, content)`` lines; flow values by tokens."""

    __slots__ = ("lines", "tag_of")

    def __init__(self, lines: list[tuple[int, str]], tag_of: Callable[[str], str]) -> None:
        self.lines = lines
        self.tag_of = tag_of

    def block(self, i: int, depth: int) -> tuple[Any, int]:
        """The nested block starting at line ``i`` (deeper than its key's line)."""
        indent, content = self.lines[i]
        if content[:2] == "- ":
            return self.sequence(i, indent, depth)
        return self.mapping(i, indent, depth)

    def mapping(self, i: int, indent: int, depth: int) -> tuple[dict, int]:
        if depth > MAX_YAML_DEPTH:
            raise _Outside
        lines, n = self.lines, len(self.lines)
        out: dict = {}
        while i < n:
            ind, content = lines[i]
            if ind < indent:
                break
            if ind > indent:  # a continuation line, or an error: the general path says which
                raise _Outside
            m = _KEY.match(content)
            if m is None or m.end(1) > _KEY_CHARS:
                raise _Outside
            key = self.scalar(m.group(1))
            if key in out:  # a duplicate: the general path refuses it with its place
                raise _Outside
            rest = content[m.end():]
            i += 1
            if rest:
                out[key] = self.flow(rest, depth + 1)
            elif i < n and lines[i][0] > indent:
                out[key], i = self.block(i, depth + 1)
            else:
                out[key] = None  # ``key:`` with nothing below it
        return out, i

    def sequence(self, i: int, indent: int, depth: int) -> tuple[list, int]:
        if depth > MAX_YAML_DEPTH:
            raise _Outside
        lines, n = self.lines, len(self.lines)
        out: list = []
        while i < n:
            ind, content = lines[i]
            if ind < indent:
                break
            if ind > indent or content[:2] != "- ":
                raise _Outside
            rest = content[2:].lstrip(" ")
            if _KEY.match(rest):  # ``- key: value``: a mapping at the column of its first key
                lines[i] = (ind + len(content) - len(rest), rest)
                value, i = self.mapping(i, lines[i][0], depth + 1)
            else:
                value = self.flow(rest, depth + 1)
                i += 1
            out.append(value)
        return out, i

    def flow(self, text: str, depth: int) -> Any:
        """A value on one line: a word or a flow collection, with nothing after it.

        A collection at ``depth`` MAX_YAML_DEPTH or deeper leaves the subset (its
        items could pass the limit, and the general path gives the limit's error).
        """
        if depth >= MAX_YAML_DEPTH:
            raise _Outside
        tokens = _FLOW_TOKEN.findall(text)
        # the tokens are disjoint pieces of the text, each after its spaces: they cover it when what they
        # leave out is spaces only (the text ends in a non-space), i.e. when they hold all its other characters
        joined = "".join(tokens)
        if len(joined) - joined.count(" ") != len(text) - text.count(" "):
            raise _Outside
        value, end = self.flow_node(tokens, 0, depth)
        if end != len(tokens):
            raise _Outside
        return value

    def flow_node(self, tokens: list[str], pos: int, depth: int) -> tuple[Any, int]:
        t = tokens[pos]
        if t == "[":
            if depth >= MAX_YAML_DEPTH:
                raise _Outside
            items: list = []
            pos += 1
            if tokens[pos] == "]":
                return items, pos + 1
            while True:
                t = tokens[pos]
                if t == "[" or t == "{":
                    value, pos = self.flow_node(tokens, pos, depth + 1)
                else:  # a word or a flat sequence of decimals, inline
                    value = self.scalar(t)
                    pos += 1
                items.append(value)
                t = tokens[pos]
                if t == "]":
                    return items, pos + 1
                if t != ",":
                    raise _Outside
                pos += 1
        if t == "{":
            if depth >= MAX_YAML_DEPTH:
                raise _Outside
            out: dict = {}
            pos += 1
            if tokens[pos] == "}":
                return out, pos + 1
            while True:
                k = tokens[pos]
                if len(k) > _KEY_CHARS or tokens[pos + 1] != ":":
                    raise _Outside
                key = self.scalar(k)
                t = tokens[pos + 2]
                if t == "[" or t == "{":
                    value, pos = self.flow_node(tokens, pos + 2, depth + 1)
                else:
                    value = self.scalar(t)
                    pos += 3
                if key in out:
                    raise _Outside
                out[key] = value
                t = tokens[pos]
                if t == "}":
                    return out, pos + 1
                if t != ",":
                    raise _Outside
                pos += 1
        return self.scalar(t), pos + 1

    def scalar(self, text: str) -> Any:
        """The value of a plain word, as the safe constructors build it; an indicator leaves the subset."""
        value = _WORDS.get(text, _Outside)
        if value is not _Outside:
            return value
        if text[0] == "[":  # a flat sequence of decimals (its own token)
            return [float(x) if "." in x else int(x) for x in text[1:-1].split(",")]
        if _DECIMAL.fullmatch(text) is not None:  # what the float resolver (tried first) or else the int resolver matches
            return float(text) if "." in text else int(text)
        if text in _INDICATORS:
            raise _Outside
        tag = self.tag_of(text)
        if tag == _STR_TAG:
            value = text
        elif tag == _FLOAT_TAG or tag == _INT_TAG:
            value = plain_number(text, tag == _FLOAT_TAG)
            if value is None:
                raise _Outside
            return value  # numbers rarely repeat: not kept
        elif tag == _BOOL_TAG:
            value = _BOOLS[text.lower()]
        elif tag == _NULL_TAG:
            value = None
        else:
            raise _Outside  # a timestamp, ...
        if len(text) <= _WORD_CHARS and len(_WORDS) < _WORD_ENTRIES:
            _WORDS[text] = value
        return value


#: word → its value, for words that are not numbers (keys, model and metric names repeat across specs)
_WORDS: dict[str, Any] = {}
_WORD_CHARS = 64
_WORD_ENTRIES = 4096

def plain_number(text: str, is_float: bool) -> float | int | None:
    """A core-schema number written as a plain decimal (``-12``, ``0.25``, ``1.5e-3``); None for any other form.

    What the loader's constructors give for such text: the sign applied to
    ``float``/``int`` of the rest, which is ``float``/``int`` of the whole
    (negation is exact). The other forms (``1_000``, ``0x1f``, octal ``017``,
    sexagesimal ``1:30``, ``.inf``, ``.nan``) go to the constructors.
    """
    body = text[1:] if text[:1] in "+-" else text
    if not body:
        return None
    if is_float:
        if "_" in text or ":" in text or not (body[-1] in _DIGITS or body[-1] == "."):
            return None
        return float(text)
    if not _DIGITS.issuperset(body) or (body[0] == "0" and body != "0"):
        return None
    return int(text)
