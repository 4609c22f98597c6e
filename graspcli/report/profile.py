"""Hardware profiles out: ``NAME.profile.yaml`` (contract §5).

The profile is plain YAML (core schema only, so any YAML reader loads it)
with a ``format`` version key first. Numbers go through the same canonical
rounding as the JSON reports (12 significant digits, no NaN or infinity) and
keys keep the order the profile is built in (a controller's joint order is
meaningful), so the same grasp always gives byte-identical files. Lists of
numbers are written on one line (``[0.1, 0.2]``), everything else in block
style.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from graspcli.report.atomic import write_atomic
from graspcli.report.jsonfmt import canonical


class _ProfileDumper(yaml.SafeDumper):
    """SafeDumper writing flat lists of scalars in flow style."""


def _represent_list(dumper: yaml.SafeDumper, data: list) -> yaml.Node:
    flat = all(v is None or isinstance(v, (int, float, str, bool)) for v in data)
    return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flat and bool(data))


_ProfileDumper.add_representer(list, _represent_list)


def dumps_profile(profile: dict[str, Any]) -> str:
    """Deterministic YAML text of a profile dict (must start with its ``format`` key)."""
    if next(iter(profile), None) != "format":
        raise ValueError("a profile starts with its 'format' version key")
    return yaml.dump(canonical(profile), Dumper=_ProfileDumper, sort_keys=False, allow_unicode=True,
                     default_flow_style=False, width=1000)


def write_profile(path: str | Path, profile: dict[str, Any]) -> None:
    """Write a profile atomically (temporary file + rename)."""
    write_atomic(path, dumps_profile(profile))
