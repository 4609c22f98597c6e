"""Plain YAML in: ``yaml.safe_load`` semantics, duplicate keys rejected.

No tag beyond YAML's core schema is ever constructed, so a ``!!python/...``
tag is an input error and is never executed.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from graspcli.errors import Problem, SpecError


# libyaml's parser when present (about ten times faster on batches of small
# specs); the constructor, and so the safe semantics, are the same.
_Base = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class _UniqueKeyLoader(_Base):  # type: ignore[misc, valid-type]
    """Safe loader that refuses duplicate mapping keys (the last would win silently)."""


def _construct_mapping(loader: _UniqueKeyLoader, node: yaml.MappingNode, deep: bool = False) -> dict:
    loader.flatten_mapping(node)
    out: dict = {}
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=deep)
        try:
            hash(key)
        except TypeError:
            raise yaml.constructor.ConstructorError(
                None, None, "found an unhashable mapping key", key_node.start_mark
            ) from None
        if key in out:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {key!r}", key_node.start_mark
            )
        out[key] = loader.construct_object(value_node, deep=deep)
    return out


_UniqueKeyLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def _mark(exc: yaml.YAMLError) -> str:
    mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
    return f"line {mark.line + 1}, column {mark.column + 1}: " if mark is not None else ""


def load_yaml(path: str | Path) -> dict[str, Any]:
    """Read a YAML mapping from ``path``.

    Raises
    ------
    SpecError
        File missing or unreadable, malformed YAML, a non-core tag, duplicate
        keys, or a top level that is not a mapping.
    """
    p = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise SpecError(Problem(p, "", "file not found")) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise SpecError(Problem(p, "", f"cannot read file: {exc}")) from None
    try:
        data = yaml.load(text, Loader=_UniqueKeyLoader)  # noqa: S506 - SafeLoader subclass
    except yaml.constructor.ConstructorError as exc:
        problem = str(exc.problem or exc)
        if "could not determine a constructor for the tag" in problem:
            tag = problem.split("tag", 1)[1].strip().strip("'")
            problem = f"unsupported YAML tag {tag!r} (plain YAML only; tags are never executed)"
        raise SpecError(Problem(p, "yaml", f"{_mark(exc)}{problem}")) from None
    except yaml.YAMLError as exc:
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise SpecError(Problem(p, "yaml", f"{_mark(exc)}{problem}")) from None
    if data is None:
        raise SpecError(Problem(p, "", "expected a mapping of spec keys, got an empty file"))
    if not isinstance(data, dict):
        raise SpecError(Problem(p, "", f"expected a mapping of spec keys at the top level, got {type(data).__name__}"))
    return data


def peek_scalars(path: str | Path, *keys: tuple[str, ...]) -> dict[tuple[str, ...], Any] | None:
    """Values of a few scalar keys (paths of mapping keys) without loading the whole file.

    Builds the node tree only and constructs just the scalars asked for (safe
    semantics). For each path, every mapping on the way is recorded under its
    prefix as ``True``; a missing key (or one under a non-mapping) is absent
    from the result. None when the
    top level is not a mapping.

    Raises
    ------
    SpecError
        File missing or unreadable, or malformed YAML.
    """
    p = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise SpecError(Problem(p, "", f"cannot read file: {exc}")) from None
    loader = _UniqueKeyLoader(text)
    try:
        root = loader.get_single_node()
        if not isinstance(root, yaml.MappingNode):
            return None
        out: dict[tuple[str, ...], Any] = {}
        for path_keys in keys:
            node = root
            for depth, key in enumerate(path_keys):
                if not isinstance(node, yaml.MappingNode):
                    break
                found = next((v for k, v in node.value if isinstance(k, yaml.ScalarNode) and k.value == key), None)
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
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise SpecError(Problem(p, "yaml", f"{_mark(exc)}{problem}")) from None
    finally:
        loader.dispose()
