"""The command line's standard streams: diagnostics that cannot fail a batch, results that cannot vanish.

stderr carries progress and problems, which are for a person: a log pipe
whose reader has exited (``2>&1 >/dev/null | head -2``) or a closed stderr
(``2>&-``) must not cost a single spec its result. :func:`guard_stderr`
makes every later write to it that fails a no-op, and points file
descriptor 2 at ``/dev/null`` so that the interpreter's own last writes
fail no more. A closed stderr at start-up is the same: Python then sets
``sys.stderr`` to None, and ``print(..., file=None)`` writes to *stdout*,
which with ``-o -`` carries the reports.

stdout carries results with ``-o -``, so a stdout that is closed cannot run
the command (:func:`stdout_closed`), and one whose reader goes away
mid-run stops it (the writer raises :class:`StdoutGone`).
"""
from __future__ import annotations

import io
import os
import sys
from typing import Any

#: The errors a write to a closed stream or a pipe without a reader raises (ValueError: a closed file object).
WRITE_ERRORS = (OSError, ValueError)


class StdoutGone(Exception):
    """stdout cannot be written any more: ``broken`` when its reader closed the pipe, else why (ENOSPC, EBADF, ...)."""

    def __init__(self, reason: str, broken: bool) -> None:
        super().__init__(reason)
        self.broken = broken


class Forgiving:
    """A text stream whose failed writes are dropped: the first failure marks it lost, and it writes nothing more.

    Everything but ``write``, ``writelines`` and ``flush`` is the wrapped
    stream's (``isatty``, ``fileno``, ``encoding``, ... for rich and the
    interpreter).
    """

    def __init__(self, stream: Any) -> None:
        self.stream = stream
        self.lost = False

    def write(self, text: str) -> int:
        if not self.lost:
            try:
                return self.stream.write(text)
            except WRITE_ERRORS:
                self._lose()
        return len(text)

    def writelines(self, lines) -> None:
        for line in lines:
            self.write(line)

    def flush(self) -> None:
        if not self.lost:
            try:
                self.stream.flush()
            except WRITE_ERRORS:
                self._lose()

    def _lose(self) -> None:
        self.lost = True
        to_null(self.stream)

    def __getattr__(self, name: str) -> Any:
        return getattr(self.stream, name)


def to_null(stream: Any) -> None:
    """Point ``stream``'s file descriptor at /dev/null (best effort): what is still buffered then goes nowhere, quietly.

    Without it the interpreter's final flush of a stream whose pipe has no
    reader fails at exit ("Exception ignored ... BrokenPipeError") and turns
    the exit status into 120.
    """
    try:
        fd = os.open(os.devnull, os.O_WRONLY)
        try:
            os.dup2(fd, stream.fileno())
        finally:
            os.close(fd)
    except WRITE_ERRORS:
        pass


def guard_stderr() -> None:
    """Make ``sys.stderr`` forgiving (:class:`Forgiving`), or a sink when it is closed; idempotent."""
    if sys.stderr is None:  # fd 2 closed: the diagnostics go nowhere, and never into stdout
        sys.stderr = Forgiving(open(os.devnull, "w", encoding="utf-8"))  # noqa: SIM115 - lives as long as the process
    elif not isinstance(sys.stderr, Forgiving):
        sys.stderr = Forgiving(sys.stderr)


def stdout_closed() -> bool:
    """Whether stdout cannot take a single line: closed at start-up (``>&-``), or not a usable descriptor."""
    out = sys.stdout
    if out is None:
        return True
    try:
        fd = out.fileno()
    except (AttributeError, io.UnsupportedOperation):  # a stream in memory (a caller capturing it): it takes lines
        return False
    except WRITE_ERRORS:  # a closed file object
        return True
    try:
        os.fstat(fd)
    except OSError:
        return True
    return False


def write_stdout(text: str) -> None:
    """Write ``text`` to stdout and flush it; raises :class:`StdoutGone` when stdout cannot take it.

    stdout is then pointed at /dev/null (:func:`to_null`), so that nothing
    later fails on it.
    """
    out = sys.stdout
    if out is None:
        raise StdoutGone("stdout is closed", broken=False)
    try:
        out.write(text)
        out.flush()
    except WRITE_ERRORS as exc:
        to_null(out)
        raise StdoutGone(getattr(exc, "strerror", None) or str(exc), broken=isinstance(exc, BrokenPipeError)) from None


__all__ = ["Forgiving", "StdoutGone", "WRITE_ERRORS", "guard_stderr", "stdout_closed", "to_null", "write_stdout"]
