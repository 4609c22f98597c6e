"""Plain YAML in: ``yaml.safe_load`` semantics, duplicate keys rejected, bounded.

No tag beyond YAML's core schema is ever constructed, so a ``!!python/...``
tag is an input error and is never executed. A spec or hand file
(:func:`load_yaml_digest`, :func:`peek_scalars`) may not hold a number in
one of the two YAML 1.1 forms whose value is not what their digits say,
base 60 (``1:30`` is 90) and a leading-zero octal (``017`` is 15): each is
refused at its field (:func:`refuse_yaml11_numbers`).

Every read is bounded before it costs anything (limits in
:mod:`graspcli.tol`): only regular files are opened (a FIFO would block, a
device such as ``/dev/zero`` never ends; symlinks are followed and the
target checked), at most ``MAX_SPEC_BYTES`` are read, and the document may
expand to at most ``MAX_YAML_NODES`` nodes (aliases counted at their full
expansion, so an alias bomb is refused while it is counted) nested at most
``MAX_YAML_DEPTH`` deep. Each breach is one :class:`~graspcli.errors.SpecError`.
"""
from __future__ import annotations

import errno
import hashlib
import os
import re
import stat
from pathlib import Path
from typing import Any

import yaml

from graspcli.errors import Problem, SpecError
from graspcli.spec.yamlsubset import plain_number, read_subset
from graspcli.tol import MAX_SPEC_BYTES, MAX_YAML_DEPTH, MAX_YAML_NODES, YAML_FAST_BYTES

# libyaml's parser when present (about ten times faster on batches of small
# specs); the constructor, and so the safe semantics, are the same.
_Base = getattr(yaml, "CSafeLoader", yaml.SafeLoader)

_MERGE_TAG = "tag:yaml.org,2002:merge"
_STR_TAG = "tag:yaml.org,2002:str"


class _UniqueKeyLoader(_Base):  # type: ignore[misc, valid-type]
    """Safe loader that refuses duplicate mapping keys (the last would win silently).

    Merge keys (``<<: *base``) follow YAML's rule: a key written in the
    mapping overrides a merged one, and of several merged mappings the first
    listed wins; only a key written twice in one mapping is a duplicate.
    """

    def resolve(self, kind: type, value: Any, implicit: tuple[bool, bool]) -> str:
        """The tag of a node, as the safe resolver gives it, with less work per plain scalar (see :func:`plain_tag`)."""
        if kind is yaml.ScalarNode and implicit[0]:
            return plain_tag(value)
        return super().resolve(kind, value, implicit)

    def flatten_mapping(self, node: yaml.MappingNode) -> None:
        """Merge ``<<`` keys in place; record how many leading pairs were merged in (``node.merged_pairs``)."""
        if hasattr(node, "merged_pairs"):  # already flattened (a node shared through an alias)
            return
        explicit = [k for k, _ in node.value if k.tag != _MERGE_TAG]
        seen: set[tuple[str, str]] = set()
        for k in explicit:
            if isinstance(k, yaml.ScalarNode):
                if (k.tag, k.value) in seen:
                    raise yaml.constructor.ConstructorError(None, None, f"duplicate key {_shown(k.value)}", k.start_mark)
                seen.add((k.tag, k.value))
        super().flatten_mapping(node)
        node.merged_pairs = len(node.value) - len(explicit)


assert not _UniqueKeyLoader.yaml_path_resolvers  # what _UniqueKeyLoader.resolve relies on

#: plain scalar text → its tag (see _UniqueKeyLoader.resolve), for texts of at most _RESOLVED_CHARS
#: characters, up to _RESOLVED_ENTRIES of them (the distinct words of many specs, not their numbers)
_RESOLVED: dict[str, str] = {}
_RESOLVED_CHARS = 64
_RESOLVED_ENTRIES = 4096
_NUMBER_START = frozenset("+-.0123456789")
#: first character of a plain scalar → the implicit resolvers (tag, regexp) to try, in the loader's order
_IMPLICIT: dict[str, list] = {}


def plain_tag(value: str) -> str:
    """The tag the safe resolver gives a plain scalar of text ``value``.

    It is the first implicit resolver whose regular expression matches the
    text, else ``str`` (this loader has no path resolvers, so the text alone
    decides). The resolvers to try are kept per first character, and the
    tags of short words (keys, model names: they repeat across contacts and
    files) in :data:`_RESOLVED`.
    """
    tag = _RESOLVED.get(value)
    if tag is not None:
        return tag
    first = value[:1]
    resolvers = _IMPLICIT.get(first)
    if resolvers is None:
        table = _UniqueKeyLoader.yaml_implicit_resolvers
        resolvers = _IMPLICIT[first] = table.get(first, []) + table.get(None, [])
    for tag, regexp in resolvers:
        if regexp.match(value):
            break
    else:
        tag = _UniqueKeyLoader.DEFAULT_SCALAR_TAG
    if first not in _NUMBER_START and len(value) <= _RESOLVED_CHARS and len(_RESOLVED) < _RESOLVED_ENTRIES:
        _RESOLVED[value] = tag  # numbers rarely repeat
    return tag


def _shown(key: Any) -> str:
    text = repr(key)
    return text if len(text) <= 80 else text[:80] + "..."


def _construct_mapping(loader: _UniqueKeyLoader, node: yaml.MappingNode, deep: bool = False) -> dict:
    loader.flatten_mapping(node)
    merged = getattr(node, "merged_pairs", 0)
    out: dict = {}
    written: set = set()
    for i, (key_node, value_node) in enumerate(node.value):
        key = loader.construct_object(key_node, deep=deep)
        try:
            hash(key)
        except TypeError:
            raise yaml.constructor.ConstructorError(
                None, None, "found an unhashable mapping key", key_node.start_mark
            ) from None
        if i >= merged:  # written in this mapping: once only, and over any merged value
            if key in written:
                raise yaml.constructor.ConstructorError(
                    None, None, f"duplicate key {_shown(key)}", key_node.start_mark
                )
            written.add(key)
        out[key] = loader.construct_object(value_node, deep=deep)
    return out


_UniqueKeyLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def _mark(exc: yaml.YAMLError) -> str:
    mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
    return f"line {mark.line + 1}, column {mark.column + 1}: " if mark is not None else ""


def _event_mark(event: Any) -> str:
    mark = getattr(event, "start_mark", None)
    return f"line {mark.line + 1}, column {mark.column + 1}: " if mark is not None else ""


# -- YAML 1.1 numbers --------------------------------------------------------

#: what a text holding a base-60 or leading-zero octal plain number must contain: a ':' with a digit or '_' before
#: it and a digit after it (``1:30``, ``1_:3``), or a '0' that no word character or point comes before and an octal
#: digit or '_' after it (``017``, ``-0_17``). Only a text that holds one is composed again to look (some comments
#: and words do). Each pattern starts with its one character, which the search skips to (some µs a spec).
_BASE_60_CANDIDATE = re.compile(r":(?<=[0-9_]:)[0-9]")
_OCTAL_CANDIDATE = re.compile(r"0(?<![0-9A-Za-z_.]0)[0-7_]")


def yaml11_form(node: yaml.ScalarNode) -> str | None:
    """``'base-60'`` or ``'octal'`` when YAML 1.1 reads the int or float scalar ``node`` in that form, else None.

    The forms as the safe constructors read them (underscores dropped, then
    the sign): a ``:`` makes a base-60 number (``1:30`` is 90, ``1:30.5`` is
    90.5), a leading zero before more digits an octal int (``017`` is 15).
    YAML 1.2 reads the first as text and the second as 17: a spec that writes
    either almost certainly meant neither. Hexadecimal ``0x1F``, binary
    ``0b11`` and digit groups ``1_000`` say their value.
    """
    if node.tag == _FLOAT_TAG:
        return "base-60" if ":" in node.value else None
    if node.tag != _INT_TAG:
        return None
    if ":" in node.value:
        return "base-60"
    body = node.value.replace("_", "").lstrip("+-")
    return "octal" if len(body) > 1 and body[0] == "0" and body[1] not in "bx" else None


def _first_yaml11_number(root: yaml.Node | None) -> tuple[yaml.ScalarNode, tuple[Any, ...], str] | None:
    """The first scalar of ``root``'s tree in document order with a :func:`yaml11_form`: (node, its location, form).

    The location is the keys and indexes down to it, as the schema's field
    paths are made (:func:`~graspcli.spec.schema.field_path`); a mapping key
    is located at its mapping. A node shared through aliases is looked at once.
    """
    todo: list[tuple[yaml.Node, tuple[Any, ...]]] = [] if root is None else [(root, ())]
    seen: set[int] = set()
    while todo:
        node, loc = todo.pop()
        if id(node) in seen:
            continue
        seen.add(id(node))
        if isinstance(node, yaml.ScalarNode):
            form = yaml11_form(node)
            if form is not None:
                return node, loc, form
        elif isinstance(node, yaml.SequenceNode):
            todo.extend((child, (*loc, i)) for i, child in reversed(list(enumerate(node.value))))
        elif isinstance(node, yaml.MappingNode):
            for key, value in reversed(node.value):
                todo.append((value, (*loc, key.value if isinstance(key, yaml.ScalarNode) else "?")))
                todo.append((key, loc))
    return None


def refuse_yaml11_numbers(text: str, path: str = "") -> None:
    """Refuse the first base-60 or leading-zero octal number of ``text`` (see :func:`yaml11_form`) at its field.

    A text without the characters such a number needs (nearly every spec:
    :data:`_BASE_60_CANDIDATE`, :data:`_OCTAL_CANDIDATE`) is not looked at
    further; any other is composed (the limits checked as for the load) and
    its scalars read in document order.

    Raises
    ------
    SpecError
        ``PATH: object.mass: '1:30' is a YAML 1.1 base-60 number (90); write
        the number itself (or quote it for text)``, or ``'017' is a YAML 1.1
        octal number (15); write it without the leading zero (or quote it for
        text)``; or, for a text that is not YAML, the load's error.
    """
    if _BASE_60_CANDIDATE.search(text) is None and _OCTAL_CANDIDATE.search(text) is None:
        return
    from graspcli.spec.schema import _fmt, field_path

    loader = _UniqueKeyLoader(text)
    try:
        found = _first_yaml11_number(_compose(text, loader))
        if found is None:
            return
        node, loc, form = found
        value = loader.construct_object(node)
    except yaml.YAMLError as exc:
        raise _yaml_problem(path, exc) from None
    except (ValueError, OverflowError, RecursionError) as exc:  # e.g. int('9' * 5000 + ':30')
        raise SpecError(Problem(path, "yaml", f"cannot build a value: {_one_line(str(exc))}")) from None
    finally:
        loader.dispose()
    advice = "write the number itself" if form == "base-60" else "write it without the leading zero"
    raise SpecError(Problem(path, field_path(loc), f"{_fmt(node.value, 60)} is a YAML 1.1 {form} number "
                                                   f"({_fmt(value)}); {advice} (or quote it for text)"))


# -- reading ----------------------------------------------------------------

def _kind(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "a directory"
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISCHR(mode):
        return "a character device"
    if stat.S_ISBLK(mode):
        return "a block device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def file_problem(path: str | Path) -> str | None:
    """Why ``path`` is not a regular file one can open, as words after "… file" (None: it is one).

    ``not found``, ``is a directory, not a regular file`` (or a FIFO, a device, …), or ``cannot be read
    (Too many levels of symbolic links)`` and the like: a spec's hand file and mesh say which.
    """
    try:
        st = os.stat(path)
    except FileNotFoundError:
        return "not found"
    except OSError as exc:
        return f"cannot be read ({exc.strerror or exc})"
    if not stat.S_ISREG(st.st_mode):
        kind = _kind(st.st_mode)
        return kind if kind == "not a regular file" else f"is {kind}, not a regular file"
    return None


class Unreadable(Exception):
    """Why :func:`read_regular` read nothing: ``kind`` is ``open``, ``not_regular``, ``too_large`` (``size`` the
    file's, None when it grew past the limit while read) or ``read``; ``detail`` the OS's words or the file kind."""

    def __init__(self, kind: str, detail: str = "", size: int | None = None) -> None:
        super().__init__(kind, detail)
        self.kind, self.detail, self.size = kind, detail, size


def read_regular(path: str | Path, limit: int) -> bytes:
    """The bytes of the regular file ``path`` of at most ``limit`` bytes, read once; :class:`Unreadable` else.

    The open file is checked (``fstat``), so a path swapped for a FIFO after a caller's check cannot block
    the read (it is opened non-blocking). The file is read in one call as a rule (no copy to join), then
    the read that finds its end; a file that grows past ``limit`` meanwhile is refused.
    """
    try:
        fd = os.open(str(path), os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    except OSError as exc:
        raise Unreadable("open", exc.strerror or str(exc)) from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise Unreadable("not_regular", _kind(st.st_mode))
        if st.st_size > limit:
            raise Unreadable("too_large", size=st.st_size)
        chunks, total = [], 0
        while True:
            chunk = os.read(fd, min(limit + 1 - total, max(st.st_size + 1 - total, 1 << 20)))
            if not chunk:
                break
            chunks.append(chunk)
            total += len(chunk)
            if total > limit:
                raise Unreadable("too_large")
    except OSError as exc:
        if exc.errno == errno.EAGAIN:  # pragma: no cover - a regular file never blocks
            raise Unreadable("read", "it would block") from None
        raise Unreadable("read", exc.strerror or str(exc)) from None
    finally:
        os.close(fd)
    return chunks[0] if len(chunks) == 1 else b"".join(chunks)


def read_spec_bytes(path: str | Path, *, limit: int = MAX_SPEC_BYTES) -> bytes:
    """The bytes of a spec-like input file, read only if it is a bounded regular file.

    The file (or a symlink's target) must be a regular file of at most
    ``limit`` bytes: FIFOs, devices (``/dev/zero``), sockets and directories
    are refused before they are opened, and the open file is checked again
    (:func:`read_regular`), so a file swapped for a FIFO after the check
    cannot block the read either. This is the one function to read a spec, a
    hand file or a ``run.json`` with.

    Raises
    ------
    SpecError
        Missing, not a regular file, larger than ``limit``, or unreadable;
        the field is empty and the message one line.
    """
    p = str(path)
    try:
        st = os.stat(p)
    except FileNotFoundError:
        raise SpecError(Problem(p, "", "file not found")) from None
    except OSError as exc:
        raise SpecError(Problem(p, "", f"cannot read file: {exc.strerror or exc}")) from None
    if not stat.S_ISREG(st.st_mode):
        raise SpecError(Problem(p, "", f"expected a regular file, got {_kind(st.st_mode)}"))
    try:
        return read_regular(p, limit)
    except Unreadable as why:
        if why.kind == "not_regular":
            message = f"expected a regular file, got {why.detail}"
        elif why.kind == "too_large":
            size = "" if why.size is None else f" of {why.size} bytes"
            message = f"file{size} exceeds the limit of {limit} bytes for a spec file"
        else:
            message = f"cannot read file: {why.detail}"
        raise SpecError(Problem(p, "", message)) from None


def _decode(data: bytes, p: str) -> str:
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise SpecError(Problem(p, "", f"cannot read file: not UTF-8 text (byte 0x{data[exc.start]:02x} "
                                       f"at offset {exc.start}, line {line})")) from None


# -- bounded composition -----------------------------------------------------

class _Frame:
    __slots__ = ("anchor", "count", "depth")

    def __init__(self, anchor: str | None) -> None:
        self.anchor = anchor
        self.count = 1  # the collection node itself
        self.depth = 1  # of the subtree below and including it


def _count_events(text: str) -> None:
    """Check the expanded node count and depth on the event stream, before any node is built.

    Each anchor's expansion (nodes and depth) is recorded when its node
    ends; an alias adds that expansion to its parent. An alias to a
    collection still open (a recursive document) is refused.

    Raises
    ------
    yaml.YAMLError
        A parse error (the caller locates it), or ``_LimitError`` for a
        breached limit.
    """
    loader = _Base(text)
    sizes: dict[str, tuple[int, int]] = {}
    stack: list[_Frame] = [_Frame(None)]
    stack[0].count = 0
    total = 0
    try:
        while loader.check_event():
            ev = loader.get_event()
            if isinstance(ev, (yaml.SequenceStartEvent, yaml.MappingStartEvent)):
                if len(stack) > MAX_YAML_DEPTH:
                    raise _LimitError(f"{_event_mark(ev)}nesting deeper than {MAX_YAML_DEPTH} levels")
                stack.append(_Frame(ev.anchor))
                total += 1
            elif isinstance(ev, (yaml.SequenceEndEvent, yaml.MappingEndEvent)):
                f = stack.pop()
                if f.anchor is not None:
                    sizes[f.anchor] = (f.count, f.depth)
                top = stack[-1]
                top.count += f.count
                top.depth = max(top.depth, f.depth + 1)
            elif isinstance(ev, yaml.ScalarEvent):
                if ev.anchor is not None:
                    sizes[ev.anchor] = (1, 0)
                stack[-1].count += 1
                total += 1
            elif isinstance(ev, yaml.AliasEvent):
                if ev.anchor not in sizes:
                    if any(f.anchor == ev.anchor for f in stack):
                        raise _LimitError(f"{_event_mark(ev)}recursive alias *{ev.anchor} (a collection containing itself)")
                    continue  # undefined: the composer reports it with its place
                n, dep = sizes[ev.anchor]
                if len(stack) - 1 + dep > MAX_YAML_DEPTH:
                    raise _LimitError(f"{_event_mark(ev)}alias *{ev.anchor} nests deeper than {MAX_YAML_DEPTH} levels")
                stack[-1].count += n
                top = stack[-1]
                top.depth = max(top.depth, dep + 1)
                total += n
            else:
                continue
            if total > MAX_YAML_NODES:
                raise _LimitError(f"{_event_mark(ev)}the document expands to more than {MAX_YAML_NODES} nodes "
                                  "(aliases counted at their full expansion)")
    finally:
        loader.dispose()


class _LimitError(yaml.YAMLError):
    """A YAML document beyond the stated size limits."""


def _tree_depth(root: yaml.Node) -> int:
    """Collection levels of an alias-free node tree (iterative: never recursion-limited)."""
    best = 0
    todo: list[tuple[yaml.Node, int]] = [(root, 1)]
    while todo:
        node, d = todo.pop()
        if isinstance(node, yaml.CollectionNode):
            best = max(best, d)
        if isinstance(node, yaml.SequenceNode):
            todo.extend((c, d + 1) for c in node.value)
        elif isinstance(node, yaml.MappingNode):
            todo.extend((c, d + 1) for kv in node.value for c in kv)
    return best


def _compose(text: str, loader: _UniqueKeyLoader, check_depth: bool = True) -> yaml.Node | None:
    """The root node of ``text`` with the limits checked first (see the module's docstring).

    ``check_depth=False`` leaves the nesting of a small alias-free text to the
    caller (the plain construction checks it on its way down, see :func:`_plain`).
    """
    if len(text) > YAML_FAST_BYTES or "*" in text:
        _count_events(text)
        return loader.get_single_node()
    root = loader.get_single_node()
    if check_depth:
        _check_depth(root)
    return root


def _check_depth(root: yaml.Node | None) -> None:
    if root is not None and _tree_depth(root) > MAX_YAML_DEPTH:
        raise _LimitError(f"nesting deeper than {MAX_YAML_DEPTH} levels")


def _yaml_problem(p: str, exc: yaml.YAMLError) -> SpecError:
    if isinstance(exc, _LimitError):
        return SpecError(Problem(p, "yaml", str(exc)))
    if isinstance(exc, yaml.constructor.ConstructorError):
        problem = str(exc.problem or exc)
        if "could not determine a constructor for the tag" in problem:
            tag = problem.split("tag", 1)[1].strip().strip("'")
            problem = f"unsupported YAML tag {tag!r} (plain YAML only; tags are never executed)"
        return SpecError(Problem(p, "yaml", f"{_mark(exc)}{_one_line(problem)}"))
    problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
    return SpecError(Problem(p, "yaml", f"{_mark(exc)}{_one_line(problem)}"))


def _one_line(text: str) -> str:
    from graspcli.spec.schema import shorten

    return shorten(" ".join(str(text).split()))


_INT_TAG = "tag:yaml.org,2002:int"
_FLOAT_TAG = "tag:yaml.org,2002:float"
_BOOL_TAG = "tag:yaml.org,2002:bool"
_NULL_TAG = "tag:yaml.org,2002:null"
_SEQ_TAG = "tag:yaml.org,2002:seq"
_MAP_TAG = "tag:yaml.org,2002:map"


class _NotPlain(Exception):
    """A node the plain construction leaves to the full constructor."""


def _plain(loader: _UniqueKeyLoader, node: yaml.Node, depth: int = 1) -> Any:
    """The document of a plain node tree: core scalars, lists and mappings only.

    A spec is nearly always this: the loader's general construction (state
    generators, merge flattening, per-node bookkeeping) then costs more than
    parsing. Anything else — another tag, a duplicate or unhashable key, a
    scalar that cannot be built — raises _NotPlain, and the caller constructs
    the document the general way, which gives the same value or the same
    error. A collection deeper than ``MAX_YAML_DEPTH`` (``depth`` counts the
    collection levels, the root's being 1) raises the limit's error on the
    way down, which is the error the separate depth check gives first. The
    scalars are built by the loader's own constructors, but for decimal
    numbers in their plain form (:func:`~graspcli.spec.yamlsubset.plain_number`).
    """
    cls = type(node)  # the composer makes these three classes exactly; anything else is not plain
    if cls is yaml.ScalarNode:
        tag = node.tag
        if tag == _STR_TAG:
            return node.value
        if tag == _FLOAT_TAG or tag == _INT_TAG:
            value = plain_number(node.value, tag == _FLOAT_TAG)
            if value is not None:
                return value
            return loader.construct_yaml_float(node) if tag == _FLOAT_TAG else loader.construct_yaml_int(node)
        if tag == _BOOL_TAG:
            return loader.construct_yaml_bool(node)
        if tag == _NULL_TAG:
            return None
        raise _NotPlain
    if depth > MAX_YAML_DEPTH and isinstance(node, yaml.CollectionNode):
        raise _LimitError(f"nesting deeper than {MAX_YAML_DEPTH} levels")
    if cls is yaml.SequenceNode and node.tag == _SEQ_TAG:
        return [_plain(loader, child, depth + 1) for child in node.value]
    if cls is yaml.MappingNode and node.tag == _MAP_TAG:
        out: dict = {}
        for key_node, value_node in node.value:
            if type(key_node) is not yaml.ScalarNode:
                raise _NotPlain
            key = _plain(loader, key_node, depth + 1)
            if key in out:  # a duplicate: the general construction says where
                raise _NotPlain
            out[key] = _plain(loader, value_node, depth + 1)
        return out
    raise _NotPlain


def _construct(loader: _UniqueKeyLoader, root: yaml.Node, text: str) -> Any:
    """The document of ``root``: the plain construction when the text can only be plain, else the general one.

    The nesting depth is checked here (by the plain construction, or before
    the general one) unless :func:`_compose` checked it already.
    """
    if _plain_text(text):  # no merge keys, tags or aliases
        try:
            return _plain(loader, root)
        except (_NotPlain, ValueError, OverflowError, RecursionError, TypeError):
            pass  # the general construction gives the value or the located error
        _check_depth(root)
    return loader.construct_document(root)


def _plain_text(text: str) -> bool:
    """Whether ``text`` can only hold a plain document (no merge keys, tags or aliases)."""
    return "<<" not in text and "!" not in text and "*" not in text


def _subset_document(text: str) -> dict[str, Any] | None:
    """The document of a small plain ``text`` of the common shape, without the node tree; None: libyaml's way."""
    if len(text) <= YAML_FAST_BYTES and _plain_text(text):
        return read_subset(text, plain_tag)
    return None


#: Documents :func:`peek_scalars` read whole with ``keep=True``, by path, with the bytes they were read from: a
#: serial batch peeks every spec when it plans and then loads each in the same process, and the load takes the
#: kept document when it reads the same bytes again, instead of parsing them twice. Each is taken once; at most
#: _KEPT_ENTRIES are held (a larger batch parses the rest when it loads them).
_KEPT: dict[str, tuple[bytes, dict[str, Any]]] = {}
_KEPT_ENTRIES = 4096


def _take_kept(path: str, data: bytes) -> dict[str, Any] | None:
    """The document kept for ``path`` if it was read from exactly ``data`` (it is dropped either way)."""
    kept = _KEPT.pop(path, None)
    return kept[1] if kept is not None and kept[0] == data else None


def drop_kept() -> None:
    """Forget every kept document (the end of a batch that did not load all it peeked)."""
    _KEPT.clear()


def parse_yaml(text: str, path: str = "") -> Any:
    """The document of ``text`` (bounded, safe, duplicate keys refused).

    Raises
    ------
    SpecError
        Malformed YAML, a non-core tag, duplicate keys, a breached limit, or
        a scalar that cannot be built (an integer of more than 4300 digits).
    """
    doc = _subset_document(text)
    if doc is not None:
        return doc
    loader = _UniqueKeyLoader(text)
    try:
        root = _compose(text, loader, check_depth=not _plain_text(text))  # a plain text's depth: see _construct
        return None if root is None else _construct(loader, root, text)
    except yaml.YAMLError as exc:
        raise _yaml_problem(path, exc) from None
    except (ValueError, OverflowError, RecursionError) as exc:  # e.g. int('9' * 5000)
        raise SpecError(Problem(path, "yaml", f"cannot build a value: {_one_line(str(exc))}")) from None
    finally:
        loader.dispose()


def load_yaml_digest(path: str | Path) -> tuple[dict[str, Any], str]:
    """Read a YAML mapping from ``path`` and the sha256 of the bytes read (one read).

    Raises
    ------
    SpecError
        See :func:`read_spec_bytes` and :func:`parse_yaml`; a base-60 or
        leading-zero octal number (:func:`refuse_yaml11_numbers`); also an
        empty file or a top level that is not a mapping.
    """
    p = str(path)
    data = read_spec_bytes(path)
    sha = hashlib.sha256(data).hexdigest()
    doc = _take_kept(p, data) if _KEPT else None  # a kept document was looked at by its peek
    if doc is None:
        text = _decode(data, p)
        doc = parse_yaml(text, p)
        refuse_yaml11_numbers(text, p)
    if doc is None:
        raise SpecError(Problem(p, "", "expected a mapping of spec keys, got an empty file"))
    if not isinstance(doc, dict):
        raise SpecError(Problem(p, "", f"expected a mapping of spec keys at the top level, got {type(doc).__name__}"))
    return doc, sha


def load_yaml(path: str | Path) -> dict[str, Any]:
    """Read a YAML mapping from ``path``.

    Raises
    ------
    SpecError
        File missing, not a regular file, too large or unreadable, malformed
        YAML, a non-core tag, duplicate keys, a breached size limit, or a top
        level that is not a mapping.
    """
    return load_yaml_digest(path)[0]


def _find(loader: _UniqueKeyLoader, node: yaml.MappingNode, key: str) -> yaml.Node | None:
    """The value node of ``key`` as the full load sees it: merge keys applied, duplicates refused.

    After flattening (what the full load does first), the full load assigns
    the pairs in order, so the last pair with the key is its value.
    """
    loader.flatten_mapping(node)
    found = None
    for k, v in node.value:
        if isinstance(k, yaml.ScalarNode) and k.tag == _STR_TAG and k.value == key:
            found = v
    return found


def _peek_document(doc: dict[str, Any], keys: tuple[tuple[str, ...], ...]) -> dict[tuple[str, ...], Any]:
    """:func:`peek_scalars`' answer read from the constructed document: the same entries as from its nodes."""
    out: dict[tuple[str, ...], Any] = {}
    for path_keys in keys:
        node: Any = doc
        for depth, key in enumerate(path_keys):
            if not isinstance(node, dict) or key not in node:
                break
            node = node[key]
            prefix = path_keys[: depth + 1]
            if depth + 1 < len(path_keys):
                if isinstance(node, dict):
                    out[prefix] = True
            else:
                out[prefix] = True if isinstance(node, (dict, list)) else node
    return out


def peek_scalars(path: str | Path, *keys: tuple[str, ...], keep: bool = False) -> dict[tuple[str, ...], Any] | None:
    """Values of a few scalar keys (paths of mapping keys) without loading the whole file.

    A text of the common shape (:mod:`graspcli.spec.yamlsubset`) is read
    whole, which costs less than libyaml's node tree alone; any other text
    builds the node tree only (with the same limits as the full load) and
    constructs just the scalars asked for (safe semantics), resolving merge
    keys (``<<``) as the full load does. Either way a peeked value is the
    loaded one. For each path, every mapping on the way is recorded under its
    prefix as ``True``; a missing key (or one under a non-mapping) is absent
    from the result. None when the top level is not a mapping. With ``keep``,
    a document read whole is kept for the next :func:`load_yaml_digest` of
    ``path`` (see :data:`_KEPT`).

    Raises
    ------
    SpecError
        File missing or unreadable, malformed YAML, a breached limit, a key
        on a peeked path given twice, or a base-60 or leading-zero octal
        number anywhere in the file (the full load refuses both too).
    """
    p = str(path)
    data = read_spec_bytes(path)
    text = _decode(data, p)
    refuse_yaml11_numbers(text, p)
    doc = _subset_document(text)  # the whole document, cheaper than libyaml's node tree alone
    if doc is not None:
        if keep and len(_KEPT) < _KEPT_ENTRIES:
            _KEPT[p] = (data, doc)
        return _peek_document(doc, keys)
    loader = _UniqueKeyLoader(text)
    try:
        root = _compose(text, loader)
        if not isinstance(root, yaml.MappingNode):
            return None
        out: dict[tuple[str, ...], Any] = {}
        for path_keys in keys:
            node = root
            for depth, key in enumerate(path_keys):
                if not isinstance(node, yaml.MappingNode):
                    break
                found = _find(loader, node, key)
                if found is None:
                    break
                node = found
                prefix = path_keys[: depth + 1]
                if depth + 1 < len(path_keys):
                    if isinstance(node, yaml.MappingNode):
                        out[prefix] = True
                elif isinstance(node, yaml.ScalarNode):
                    out[prefix] = loader.construct_object(node)
                else:
                    out[prefix] = True
        return out
    except yaml.YAMLError as exc:
        raise _yaml_problem(p, exc) from None
    except (ValueError, OverflowError, RecursionError) as exc:
        raise SpecError(Problem(p, "yaml", f"cannot build a value: {_one_line(str(exc))}")) from None
    finally:
        loader.dispose()
