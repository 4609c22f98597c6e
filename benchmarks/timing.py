"""Timing shared by the benchmark scripts: CPU time, medians of repeats.

CPU time (time.process_time) disturbs less than wall time on a loaded
machine, and the median of a few repeats drops the odd preempted one; every
script reports ratios against a baseline measured in the same run.
"""
from __future__ import annotations

import statistics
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
