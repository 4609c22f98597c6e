"""A progress bar on stderr (rich), only where a person is watching."""
from __future__ import annotations

import sys
from typing import Any

from graspcli.tol import PROGRESS_MIN_SECONDS


class NoProgress:
    """Plain lines on stderr: for logs, pipes and --quiet."""

    def __init__(self, quiet: bool) -> None:
        self.quiet = quiet

    def __enter__(self) -> "NoProgress":
        return self

    def __exit__(self, *exc: Any) -> None:
        pass

    def line(self, text: str) -> None:
        print(text, file=sys.stderr, flush=True)

    def ok(self, text: str) -> None:
        if not self.quiet:
            self.line(text)

    def advance(self, state: str) -> None:
        pass


class BarProgress:
    """Units done, failed, rate and ETA, redrawn in place; messages scroll above it."""

    def __init__(self, total: int, label: str) -> None:
        from rich.console import Console
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

        self.console = Console(stderr=True)
        self.bar = Progress(
            TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
            TextColumn("{task.fields[failed]} failed"), TextColumn("{task.fields[rate]}"), TimeRemainingColumn(),
            console=self.console, transient=False,
        )
        self.total, self.label, self.done, self.failed = total, label, 0, 0
        self.task = None

    def __enter__(self) -> "BarProgress":
        import time

        self.t0 = time.perf_counter()
        self.bar.__enter__()
        self.task = self.bar.add_task(self.label, total=self.total, failed=0, rate="")
        return self

    def __exit__(self, *exc: Any) -> None:
        self.bar.__exit__(*exc)

    def line(self, text: str) -> None:
        self.bar.console.print(text, markup=False, highlight=False, soft_wrap=True)

    def ok(self, text: str) -> None:
        pass  # the bar says it

    def advance(self, state: str) -> None:
        import time

        self.done += 1
        self.failed += state != "ok"
        rate = self.done / max(time.perf_counter() - self.t0, PROGRESS_MIN_SECONDS)
        self.bar.update(self.task, advance=1, failed=self.failed, rate=f"{rate:.1f}/s")


def progress_for(total: int, label: str, *, quiet: bool, enabled: bool | None = None):
    """A bar when stderr is a terminal and not --quiet, else plain lines."""
    if enabled is None:
        enabled = not quiet and sys.stderr.isatty()
    return BarProgress(total, label) if enabled else NoProgress(quiet)
