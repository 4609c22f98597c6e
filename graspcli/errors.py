"""The one exception tree of graspcli.

Every failure a user can cause or meet is one of these; third-party exceptions
are wrapped (``raise ... from exc``) so none leaks to the command line.
"""
from __future__ import annotations

from collections.abc import Iterable, Sequence


class GraspcliError(Exception):
    """Base class of every graspcli error."""


#: C0 control characters and DEL as escapes: a file name may hold a newline, and a stderr line must stay one line.
_CONTROLS = {c: f"\\x{c:02x}" for c in (*range(0x20), 0x7F)} | {0x0A: "\\n", 0x0D: "\\r", 0x09: "\\t"}


def shown_path(path: str) -> str:
    """``path`` as a stderr line shows it: control characters (a newline in a file name) escaped, the rest as is."""
    return path.translate(_CONTROLS)


class Problem:
    """One located input problem: ``PATH: field.path: message``."""

    __slots__ = ("path", "field", "message")

    def __init__(self, path: str, field: str, message: str) -> None:
        self.path = path
        self.field = field
        self.message = message

    def line(self) -> str:
        parts = [p for p in (shown_path(self.path) if self.path else "", self.field) if p]
        return ": ".join([*parts, self.message])

    def __repr__(self) -> str:  # pragma: no cover - debugging aid
        return f"Problem({self.line()!r})"

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Problem) and self.line() == other.line()

    def __hash__(self) -> int:
        return hash(self.line())


def in_named_file(problems: list[Problem], spec_path: str, what: str) -> list[Problem]:
    """The problems of a file a spec names (a hand file, a posture table), each line also naming the spec.

    A line stays located in the file it is about; the spec at its end tells a
    batch whose specs share a broken file which of them it stopped
    (``h.yaml: fingers[0].tip: required key is missing (the hand file of a.yaml)``).
    """
    tail = f" ({what} of {shown_path(spec_path)})"
    return [Problem(p.path, p.field, p.message + tail) for p in problems]


class SpecError(GraspcliError):
    """Invalid input: a spec, hand file or a file they name.

    Carries one or more :class:`Problem` records, each with the file and the
    field path at fault, so that every problem is reported on its own line.
    """

    def __init__(self, problems: Problem | Sequence[Problem] | str, *, path: str = "", field: str = "") -> None:
        if isinstance(problems, str):
            problems = [Problem(path, field, problems)]
        elif isinstance(problems, Problem):
            problems = [problems]
        self.problems: list[Problem] = list(problems)
        super().__init__("\n".join(p.line() for p in self.problems))

    def with_path(self, path: str) -> "SpecError":
        """The same problems, with ``path`` filled in where it is missing."""
        return SpecError([Problem(p.path or path, p.field, p.message) for p in self.problems])

    @classmethod
    def collect(cls, problems: Iterable[Problem]) -> "SpecError | None":
        problems = list(problems)
        return cls(problems) if problems else None


class MeshError(SpecError):
    """A mesh that is missing, unreadable, empty or unusable.

    A mesh problem is an input problem (exit status 2), so this is a
    :class:`SpecError` too.
    """


class SolverError(GraspcliError):
    """A numerical backend failed in a way that is not a result.

    Non-convergence of a force program is *data* (``status: failed``); this is
    raised only for misuse, such as an unknown solver name.
    """


class RunError(GraspcliError):
    """A run that cannot start or finish as asked, though every spec may be fine.

    The output folder is a file, read-only or in use by another run; an
    optional extra is not installed; a scheduler is unreachable. Each is one
    line on stderr and exit status 2 (invalid input: the command line).
    """

    def __init__(self, lines: str | Sequence[str]) -> None:
        self.lines: tuple[str, ...] = (lines,) if isinstance(lines, str) else tuple(lines)
        super().__init__("\n".join(self.lines))
