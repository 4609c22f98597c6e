"""Executors: run work units serially, in a process pool, or on a Dask cluster.

All three take the same unit function and yield ``(unit, outcome)`` as units
finish. Submission is a sliding window over the batch order: at most
``in_flight`` units run at once and none more than ``window`` positions ahead
of the oldest unfinished one, so memory is bounded by the work in flight and
results can be written in input order as they arrive.
"""
from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from typing import Any

from graspcli.batch.units import WorkUnit
from graspcli.errors import Problem

UnitFn = Callable[[str, Any], Any]


class _Window:
    """Which unit may be submitted next under the sliding-window rule."""

    def __init__(self, units: Sequence[WorkUnit], in_flight: int, window: int) -> None:
        self.units = list(units)
        self.in_flight = max(1, in_flight)
        self.window = max(self.in_flight, window)
        self.done = [False] * len(self.units)
        self.base = 0  # first position not finished
        self.next = 0  # next position to submit
        self.running = 0

    def may_submit(self) -> bool:
        return self.next < len(self.units) and self.running < self.in_flight and self.next < self.base + self.window

    def submit(self) -> tuple[int, WorkUnit]:
        pos = self.next
        self.next += 1
        self.running += 1
        return pos, self.units[pos]

    def finish(self, pos: int) -> None:
        self.running -= 1
        self.done[pos] = True
        while self.base < len(self.done) and self.done[self.base]:
            self.base += 1


def _failed(unit: WorkUnit, exc: BaseException):
    from graspcli.batch.runner import SpecOutcome

    return SpecOutcome(unit.path, unit.name, "failed", (Problem(unit.path, "", f"worker failed: {type(exc).__name__}: {exc}").line(),))


def run_serial(fn: UnitFn, units: Sequence[WorkUnit], options: Any) -> Iterator[tuple[WorkUnit, Any]]:
    for u in units:
        yield u, fn(u.path, options)


def run_pool(fn: UnitFn, units: Sequence[WorkUnit], options: Any, jobs: int, window: int) -> Iterator[tuple[WorkUnit, Any]]:
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

    win = _Window(units, 2 * jobs, window)
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        pending: dict = {}
        while True:
            while win.may_submit():
                pos, u = win.submit()
                pending[pool.submit(fn, u.path, options)] = (pos, u)
            if not pending:
                return
            finished, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in sorted(finished, key=lambda f: pending[f][0]):
                pos, u = pending.pop(fut)
                try:
                    out = fut.result()
                except Exception as exc:  # the worker died (killed, out of memory): this unit failed
                    out = _failed(u, exc)
                win.finish(pos)
                yield u, out


def run_dask(fn: UnitFn, units: Sequence[WorkUnit], options: Any, *, scheduler: str | None, jobs: int,
             window: int, client: Any = None) -> Iterator[tuple[WorkUnit, Any]]:
    """On a Dask cluster: ``scheduler`` address, or a LocalCluster of ``jobs`` processes on 127.0.0.1."""
    from distributed import Client, LocalCluster, wait

    own_cluster = own_client = None
    if client is None:
        if scheduler:
            client = own_client = Client(scheduler)
        else:
            own_cluster = LocalCluster(n_workers=jobs, threads_per_worker=1, processes=True, host="127.0.0.1",
                                       dashboard_address=None, silence_logs=40)
            client = own_client = Client(own_cluster)
    try:
        workers = max(1, len(client.scheduler_info().get("workers", {})) or jobs)
        win = _Window(units, 2 * workers, window)
        pending: dict = {}
        while True:
            while win.may_submit():
                pos, u = win.submit()
                # pure=False: every unit runs even when two specs hash alike
                pending[client.submit(fn, u.path, options, pure=False, key=f"graspcli-{pos}-{u.index}")] = (pos, u)
            if not pending:
                return
            finished = wait(list(pending), return_when="FIRST_COMPLETED").done
            for fut in sorted(finished, key=lambda f: pending[f][0]):
                pos, u = pending.pop(fut)
                try:
                    out = fut.result()
                except Exception as exc:  # a task error or a lost worker: this unit failed
                    out = _failed(u, exc)
                fut.release()
                win.finish(pos)
                yield u, out
    finally:
        if own_client is not None:
            own_client.close()
        if own_cluster is not None:
            own_cluster.close()
