"""Timing shared by the benchmark scripts: CPU time, medians of repeats.

CPU time (time.process_time) disturbs less than wall time on a loaded
machine, and the median of a few repeats drops the odd preempted one; every
script reports ratios against a baseline measured in the same run.
"""
from __future__ import annotations

import resource
import statistics
import subprocess
import time
from collections.abc import Callable
from typing import Any


def cpu(fn: Callable[[], Any], repeats: int) -> tuple[float, Any]:
    """(median CPU seconds, last value) of ``fn()`` over ``repeats`` calls."""
    times, value = [], None
    for _ in range(repeats):
        t = time.process_time()
        value = fn()
        times.append(time.process_time() - t)
    return statistics.median(times), value


def child_cpu(args: list[str], **run: Any) -> tuple[float, subprocess.CompletedProcess]:
    """(CPU seconds, result) of one child process ``args`` run to its end (``subprocess.run(args, **run)``).

    User plus system time of the child, from ``getrusage``, which counts in
    microseconds: ``os.times`` counts children's time in clock ticks (10 ms
    on Linux), as coarse as the start-up differences measured with it.
    """
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    result = subprocess.run(args, **run)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime), result
