"""The spec arguments of a command: files, folders (recursively) and ``-`` (a spec on stdin).

A folder stands for every ``*.yaml`` and ``*.yml`` file below it, in sorted
order of their paths, so ``graspcli analyze specs/`` runs the same batch on
every machine; the run's own output folder and the hardware profiles graspcli
writes are not specs, and are left out. ``-`` reads one spec from stdin into a private temporary
folder as ``stdin.yaml``: its report name is ``stdin`` unless the spec sets
``name:``, and a relative file path in it would be taken from that folder, so
a spec on stdin names meshes and hands by absolute paths (or uses primitive
shapes). Problems with it are reported as ``-: field: message``.
"""
from __future__ import annotations

import os
import shutil
import sys
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

STDIN = "-"
SPEC_SUFFIXES = (".yaml", ".yml")


@dataclass(frozen=True)
class SpecArgs:
    """The spec files a command runs on, and the problems of arguments that name none.

    Attributes
    ----------
    paths : tuple of str
        Spec files in argument order (a folder's files in sorted order at its place).
    problems : tuple of str
        One stderr line per argument that holds no spec (a folder without YAML files or with only specs
        another command runs, a second ``-``).
    stdin_path : str or None
        The file that holds the spec read from stdin, if ``-`` was given.
    notes : tuple of str
        Stderr lines (not problems): the specs of a folder left to another command.
    """

    paths: tuple[str, ...]
    problems: tuple[str, ...] = ()
    stdin_path: str | None = None
    notes: tuple[str, ...] = ()


#: The first bytes of a hardware profile graspcli writes (``NAME.profile.yaml``; the format is
#: :data:`graspcli.systems.hand_grasp.PROFILE_FORMAT`): an output, never a spec.
PROFILE_HEAD = b"format: graspcli-profile/"


def is_written_profile(path: Path) -> bool:
    """Whether ``path`` is a hardware profile graspcli wrote (by its name and first line), not a spec."""
    if not path.name.endswith(".profile.yaml"):
        return False
    try:
        with open(path, "rb") as f:
            return f.read(len(PROFILE_HEAD)) == PROFILE_HEAD
    except OSError:
        return False


def folder_specs(folder: Path, skip: Path | None = None) -> list[Path]:
    """Every ``*.yaml``/``*.yml`` regular file below ``folder``, sorted by path (hidden folders skipped).

    Left out: the folder ``skip`` (the run's own output folder, when it lies below ``folder``) and the
    hardware profiles graspcli writes, so that a second run over a folder that holds its outputs reads
    its specs, not the first run's ``NAME.profile.yaml``.
    """
    skipped = None
    if skip is not None:
        try:
            skipped = os.stat(skip)
        except OSError:
            pass
    found = []
    for root, dirs, files in os.walk(folder):
        dirs[:] = sorted(d for d in dirs if not d.startswith(".") and not _same(Path(root) / d, skipped))
        found.extend(p for f in files if f.endswith(SPEC_SUFFIXES) and not f.startswith(".")
                     and not is_written_profile(p := Path(root) / f))
    return sorted(found, key=lambda p: p.parts)


def _same(path: Path, st: os.stat_result | None) -> bool:
    if st is None:
        return False
    try:
        return os.path.samestat(os.stat(path), st)
    except OSError:
        return False


def commands_of(path: Path) -> tuple[str, ...] | None:
    """The commands that run the spec at ``path`` (by its ``system`` key, peeked); None when unsure.

    Unsure: the file cannot be peeked, or its ``system`` is none graspcli knows (loading it says what is wrong).
    """
    from graspcli.errors import SpecError
    from graspcli.spec.yamlio import peek_scalars
    from graspcli.systems.dispatch import COMMANDS

    try:
        top = peek_scalars(path, ("system",))
    except SpecError:
        return None
    system = (top or {}).get(("system",), "grasp")
    return COMMANDS.get(system) if isinstance(system, str) else None


def runs_under(path: Path, command: str) -> bool:
    """Whether the spec at ``path`` is one ``command`` runs (its ``system`` key, peeked); True when unsure.

    A folder holds specs of every system; ``graspcli analyze specs/`` runs the
    grasp, legged and cable specs in it and leaves the kinematics ones to
    ``graspcli kinematics`` (the table of :data:`graspcli.systems.dispatch.COMMANDS`).
    A file that cannot be peeked is kept: loading it says what is wrong.
    """
    from graspcli.systems.dispatch import COMMANDS

    if command not in {c for cs in COMMANDS.values() for c in cs}:
        return True
    commands = commands_of(path)
    return commands is None or command in commands


def _other_commands(paths: list[Path]) -> str:
    """``'graspcli kinematics'`` (or ``'graspcli analyze' or 'graspcli optimize'``): what runs the specs ``paths``."""
    names: list[str] = []
    for p in paths:
        for c in commands_of(p) or ():
            if c not in names:
                names.append(c)
    return " or ".join(f"'graspcli {c}'" for c in names)


@contextmanager
def expand_specs(args: list[Path], label: str, command: str | None = None,
                 out: Path | None = None) -> Iterator[SpecArgs]:
    """The spec files ``args`` name (see the module's text); the stdin copy is removed on exit.

    With ``command``, a folder contributes only the specs that command runs
    (:func:`runs_under`); a note says how many it left to another command, and a
    folder that holds none that ``command`` runs is a problem, as a folder without YAML is.
    A folder never contributes the output folder ``out`` or the profiles
    graspcli wrote (:func:`folder_specs`).
    """
    paths: list[str] = []
    problems: list[str] = []
    notes: list[str] = []
    tmp: str | None = None
    stdin_path: str | None = None
    try:
        for a in args:
            s = str(a)
            if s == STDIN:
                if stdin_path is not None:
                    problems.append(f"{label}: -: stdin holds one spec; '-' was given more than once")
                    continue
                from graspcli.tol import MAX_SPEC_BYTES  # (imports numpy: only when a spec comes on stdin)

                tmp = tempfile.mkdtemp(prefix="graspcli-stdin-")
                stdin_path = os.path.join(tmp, "stdin.yaml")
                data = sys.stdin.buffer.read(MAX_SPEC_BYTES + 1)
                with open(stdin_path, "wb") as f:  # over the limit: the loader names the limit, as for a file
                    f.write(data)
                paths.append(stdin_path)
            elif a.is_dir():
                found = folder_specs(a, skip=out)
                if not found:
                    problems.append(f"{s}: a folder without *.yaml or *.yml files")
                if command is not None and found:
                    kept = [p for p in found if runs_under(p, command)]
                    if not kept:  # nothing to run is an input error, as a folder without YAML is, even with -q
                        n = len(found)
                        problems.append(f"{s}: a folder holding only specs of another command ({n} spec"
                                        f"{'s' if n != 1 else ''}, run with {_other_commands(found)}); "
                                        f"nothing for 'graspcli {command}'")
                    elif len(kept) < len(found):
                        n = len(found) - len(kept)
                        notes.append(f"{label}: {s}: {n} spec{'s' if n != 1 else ''} of another command left out "
                                     f"(kinematics specs run with 'graspcli kinematics', the others with "
                                     f"'graspcli analyze' or 'optimize')")
                    found = kept
                paths.extend(str(p) for p in found)
            else:  # a file, or a path that does not exist: loading the spec says what is wrong
                paths.append(s)
        yield SpecArgs(tuple(paths), tuple(problems), stdin_path, tuple(notes))
    finally:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
