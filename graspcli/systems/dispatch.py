"""The dispatcher: a validated spec's record → the system module that computes it → its :class:`SystemResult`.

Each system module is imported the first time a spec of it runs: they pull in
different parts of the numerical core (a cable robot's workspace scan, a
sampled grasp's collision checks, the kinematics), and a batch of grasps
should not pay for the others' imports at start-up.
"""
from __future__ import annotations

from collections.abc import Callable, Sequence
from importlib import import_module
from types import ModuleType
from typing import Any

from graspcli.errors import Problem, SpecError
from graspcli.systems.result import SystemResult, Table

#: The commands each system runs under; any other is refused with one line naming them.
COMMANDS: dict[str, tuple[str, ...]] = {
    "grasp": ("analyze", "optimize"),
    "legged": ("analyze", "optimize"),
    "cable": ("analyze", "optimize"),
    "kinematics": ("kinematics",),
}

_PACKAGE = __package__  # the system modules are this module's siblings

#: Every system module, by the last part of its name.
MODULES: tuple[str, ...] = ("grasp", "sampled", "synthesized", "legged", "cable", "kinematics")


def module_name(spec: Any) -> str:
    """The name of the module that computes ``spec`` (``graspcli.systems.grasp``, ``...sampled``, ...).

    A grasp spec goes to :mod:`~graspcli.systems.grasp` (explicit contacts),
    :mod:`~graspcli.systems.sampled` (``sampling:``) or
    :mod:`~graspcli.systems.synthesized` (``synthesis:``); the other systems
    to the module of their name.
    """
    if spec.system == "grasp":
        if spec.contacts is not None:
            return f"{_PACKAGE}.grasp"
        return f"{_PACKAGE}.sampled" if spec.sampling is not None else f"{_PACKAGE}.synthesized"
    return f"{_PACKAGE}.{spec.system}"


def load_all() -> None:
    """Import every system module now (a pool worker, while its parent still reads the batch)."""
    for name in MODULES:
        import_module(f"{_PACKAGE}.{name}")


def module_for(spec: Any) -> ModuleType:
    """The system module that computes ``spec``, imported on first use."""
    return import_module(module_name(spec))


def runner(spec: Any) -> Callable[..., SystemResult]:
    """The ``run(spec, *, command, seed, ...)`` of the module that computes ``spec``."""
    return module_for(spec).run


def check_command(spec: Any, command: str) -> None:
    """Raise :class:`SpecError` when ``spec``'s system does not run under ``command``.

    An input error: the line names the command that runs it.
    """
    allowed = COMMANDS[spec.system]
    if command not in allowed:
        runs = " or ".join(f"'graspcli {c}'" for c in allowed)
        raise SpecError(Problem(spec.source.path, "system",
                                f"a {spec.system!r} spec runs with {runs}, not 'graspcli {command}'"))


def run(spec: Any, *, command: str = "analyze", seed: int | None = None, **extra: Any) -> SystemResult:
    """The :class:`SystemResult` of ``spec`` for ``command`` (``analyze``, ``optimize`` or ``kinematics``).

    ``extra`` carries system-specific inputs of a split run (the candidate
    ``evaluations`` of a sampled grasp spec).

    Raises
    ------
    SpecError
        When the spec's system does not run under ``command`` (an input
        error: the line names the command that runs it).
    """
    check_command(spec, command)
    return runner(spec)(spec, command=command, seed=seed, **extra)


def run_many(specs: Sequence[Any], *, command: str = "analyze",
             seeds: Sequence[int | None] | None = None) -> list[SystemResult | Exception]:
    """Each spec's :class:`SystemResult`, or the exception its own run raised, in input order.

    Specs are grouped by the module that computes them, keeping their order
    within a group; a module with ``run_many(specs, *, command, seeds)``
    computes its group in one batched call (its kernels then see the whole
    stack), any other runs its specs one by one. Per-spec failures stay
    per-spec: a spec whose system does not run under ``command`` gets its
    :class:`SpecError`, and when a batched call raises, its group is rerun
    one spec at a time so that each spec gets exactly what
    :func:`run` would have given (or raised) — one bad spec never fails its
    neighbours. Never raises but for ``KeyboardInterrupt`` and ``SystemExit``.

    Parameters
    ----------
    specs : validated spec records.
    command : ``analyze``, ``optimize`` or ``kinematics``.
    seeds : one sampling-seed override per spec (None: the specs' own).
    """
    seeds = [None] * len(specs) if seeds is None else list(seeds)
    if len(seeds) != len(specs):
        raise ValueError(f"run_many: {len(specs)} specs but {len(seeds)} seeds")
    out: list[SystemResult | Exception | None] = [None] * len(specs)
    groups: dict[str, list[int]] = {}
    for i, spec in enumerate(specs):
        try:
            check_command(spec, command)
            groups.setdefault(module_name(spec), []).append(i)
        except Exception as exc:
            out[i] = exc
    for name, members in groups.items():
        try:
            module = import_module(name)
        except Exception as exc:  # a broken install: every spec of the group says so
            for i in members:
                out[i] = exc
            continue
        batched = getattr(module, "run_many", None)
        if batched is not None and len(members) > 1:
            try:
                results = batched([specs[i] for i in members], command=command, seeds=[seeds[i] for i in members])
                if len(results) != len(members):
                    raise RuntimeError(f"{name}.run_many returned {len(results)} results for {len(members)} specs")
            except Exception:  # rerun one by one: each spec gets its own result or its own error
                pass
            else:
                for i, res in zip(members, results):
                    out[i] = res
                continue
        for i in members:
            try:
                out[i] = module.run(specs[i], command=command, seed=seeds[i])
            except Exception as exc:
                out[i] = exc
    return out  # type: ignore[return-value]  # every slot is filled above


__all__ = ["COMMANDS", "MODULES", "check_command", "load_all", "module_for", "module_name", "run", "run_many", "runner"]
