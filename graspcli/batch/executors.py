"""Executors: where tasks run — this process, a process pool, or a Dask cluster.

All three have one small interface, ``submit(fn, *args) -> handle`` and
``wait() -> [(handle, result, error)]`` (at least one finished task), so the
batch scheduler in :mod:`graspcli.batch.runner` is the same for all of them.
Tasks are plain top-level functions of picklable arguments.
"""
from __future__ import annotations

from collections.abc import Callable
from typing import Any


def _noop() -> None:
    """A task that only makes the pool start a worker."""


class SerialExecutor:
    """Runs each task when it is submitted, in this process."""

    workers = 1
    in_flight = 2

    def __init__(self) -> None:
        self._done: list = []
        self._n = 0

    def submit(self, fn: Callable, *args: Any) -> int:
        self._n += 1
        try:
            self._done.append((self._n, fn(*args), None))
        except Exception as exc:  # the unit functions catch their own errors; this is a last resort
            self._done.append((self._n, None, exc))
        return self._n

    def wait(self) -> list:
        done, self._done = self._done, []
        return done

    def close(self) -> None:
        pass


class PoolExecutor:
    """A pool of worker processes (``--jobs N``)."""

    def __init__(self, jobs: int, initializer: Callable | None = None) -> None:
        from concurrent.futures import ProcessPoolExecutor

        self.workers = jobs
        self.in_flight = 2 * jobs  # one running and one queued per worker
        # a few small specs per task: fewer round trips through the pool's queues
        # and the parent's wake-ups, which otherwise take a core's share from the workers
        self.units_per_task = 4
        self._pool = ProcessPoolExecutor(max_workers=jobs, initializer=initializer)
        self._pending: set = set()
        # workers are spawned on submission: start them now, so that they warm up
        # (initializer) while the parent is still reading the batch
        for _ in range(jobs):
            self._pool.submit(_noop)

    def submit(self, fn: Callable, *args: Any):
        fut = self._pool.submit(fn, *args)
        self._pending.add(fut)
        return fut

    def wait(self) -> list:
        from concurrent.futures import FIRST_COMPLETED, wait

        done, _ = wait(self._pending, return_when=FIRST_COMPLETED)
        out = []
        for fut in done:
            self._pending.discard(fut)
            try:
                out.append((fut, fut.result(), None))
            except Exception as exc:  # a worker died (killed, out of memory)
                out.append((fut, None, exc))
        return out

    def close(self) -> None:
        self._pool.shutdown(wait=True, cancel_futures=True)


class DaskExecutor:
    """Tasks on a Dask cluster: at ``scheduler``, a given client, or a LocalCluster of ``jobs``
    single-threaded worker processes on 127.0.0.1."""

    def __init__(self, *, scheduler: str | None = None, jobs: int = 1, client: Any = None) -> None:
        from distributed import Client, LocalCluster

        self._own_cluster = self._own_client = None
        if client is None:
            if scheduler:
                client = self._own_client = Client(scheduler)
            else:
                # CRITICAL: a task's own errors come back through its future; what
                # the cluster logs at shutdown (heartbeats to a closed scheduler) is noise
                self._own_cluster = LocalCluster(n_workers=jobs, threads_per_worker=1, processes=True,
                                                 host="127.0.0.1", dashboard_address=None, silence_logs=50)
                client = self._own_client = Client(self._own_cluster)
        self.client = client
        self.workers = max(1, len(client.scheduler_info().get("workers", {})) or jobs)
        # a task costs the scheduler a round trip (~1 ms): keep enough queued
        # that workers never wait for it
        self.in_flight = 4 * self.workers
        # ... and amortise it over several small specs per task (results are per spec, as ever)
        self.units_per_task = 8
        self._pending: set = set()
        self._n = 0

    def submit(self, fn: Callable, *args: Any):
        self._n += 1
        # pure=False: every task runs, even two whose arguments hash alike
        fut = self.client.submit(fn, *args, pure=False, key=f"graspcli-{self._n}")
        self._pending.add(fut)
        return fut

    def wait(self) -> list:
        from distributed import wait

        done = wait(list(self._pending), return_when="FIRST_COMPLETED").done
        out = []
        for fut in done:
            self._pending.discard(fut)
            try:
                out.append((fut, fut.result(), None))
            except Exception as exc:  # a task error or a lost worker
                out.append((fut, None, exc))
            fut.release()
        return out

    def close(self) -> None:
        if self._own_client is not None:
            self._own_client.close()
        if self._own_cluster is not None:
            self._own_cluster.close()


class Window:
    """The sliding-window rule over batch positions.

    At most ``in_flight`` tasks run at once, and no task of a unit more than
    ``window`` positions ahead of the oldest unfinished unit starts, so memory
    (running work and finished results waiting to be written in order) is
    bounded whatever the batch size.
    """

    def __init__(self, count: int, in_flight: int, window: int) -> None:
        self.count = count
        self.in_flight = max(1, in_flight)
        self.window = max(1, window)
        self.done = [False] * count
        self.base = 0  # first position not finished
        self.running = 0

    def may_start(self, position: int) -> bool:
        return self.running < self.in_flight and position < self.base + self.window

    def started(self) -> None:
        self.running += 1

    def task_done(self) -> None:
        self.running -= 1

    def unit_done(self, position: int) -> None:
        self.done[position] = True
        while self.base < self.count and self.done[self.base]:
            self.base += 1
