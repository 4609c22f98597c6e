"""``graspcli warmup``: compile the solver kernels ahead, so that no later run stalls on them."""
from __future__ import annotations

import os
import sys

import typer

from graspcli.cli.options import Quiet


def _cores() -> int:
    """The cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def warmup(quiet: Quiet = False,
           verbose: bool = typer.Option(False, "-v", "--verbose", help="List every kernel and what was done with it.")) -> None:
    """Compile every numba kernel now, then the kernels' ahead-of-time module (idempotent); exit 0.

    Prints what was compiled and how long it took; the kernels are cached on
    disk, so runs after this one start without compiling, and the
    ahead-of-time module lets them start without loading numba.
    """
    from graspcli.batch.warmup import warm

    def say(line: str) -> None:
        if not quiet:
            print(line, file=sys.stderr, flush=True)

    say("graspcli warmup: compiling the solver kernels (or loading them from their cache)...")
    result = warm(aot=True, processes=min(2, _cores()))
    for line in result.problems:  # a workload spec that did not run: its kernels may still compile on first use
        print(f"graspcli warmup: {line}", file=sys.stderr, flush=True)
    if verbose and not quiet:
        for k in result.kernels:
            what = (f"compiled {k.compiled} signature{'s' if k.compiled != 1 else ''}" if k.compiled
                    else f"loaded from the cache ({k.cached})" if k.cached else "no signature of its own (inlined into its callers)")
            say(f"  {k.qualname}: {what}")
    compiled, reached = len(result.compiled), len(result.kernels)
    if compiled:
        where = " here, and the LMI methods' in a second process," if result.shared else ""
        say(f"graspcli warmup: compiled {compiled} of {reached} kernels{where} in {result.seconds:.1f} s; "
            "they are cached on disk for every later run")
    else:
        say(f"graspcli warmup: all {reached} kernels were already compiled (loaded from the cache in "
            f"{result.seconds:.1f} s)")
    built = result.aot
    if built is not None and built.skipped:
        say("graspcli warmup: the ahead-of-time module is built already; nothing to do")
    elif built is not None and built.problem is None:
        say(f"graspcli warmup: built the ahead-of-time module ({built.exports} exports) in {built.seconds:.1f} s; "
            "runs load it without numba")
    elif built is not None:  # no C compiler, say: every run still works, through numba's cache
        print(f"graspcli warmup: the ahead-of-time module was not built ({built.problem}); the kernels run "
              "through numba's cache, which adds about a second to each run's start", file=sys.stderr, flush=True)
    raise typer.Exit(0)
