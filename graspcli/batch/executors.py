"""Executors: where tasks run — this process, a process pool, or a Dask cluster.

All three have one small interface, ``submit(fn, *args) -> handle`` and
``wait() -> [(handle, result, error)]`` (at least one finished task), so the
batch scheduler in :mod:`graspcli.batch.runner` is the same for all of them.
Tasks are plain top-level functions of picklable arguments.
"""
from __future__ import annotations

import os
import signal
import sys
import threading
import time
from collections.abc import Callable
from typing import Any

from graspcli.errors import RunError
from graspcli.tol import SCHEDULER_HANDSHAKE_SECONDS, STOP_GRACE_SECONDS, WATCHDOG_SECONDS


def _noop() -> None:
    """A task that only makes the pool start a worker."""


# -- pool workers: die with the parent, stop cleanly on SIGTERM ------------------------------------

_IN_TASK = False  # True while this worker runs a task


class _Stop(BaseException):
    """Raised in a worker's task by SIGTERM: unwinds it, so that a file being written is removed."""


def _on_sigterm(signum: int, frame: Any) -> None:
    if _IN_TASK:
        raise _Stop()
    os._exit(128 + signum)


def _set_parent_death_signal(sig: int) -> bool:
    """Linux: have the kernel send ``sig`` to this process when its parent dies (prctl PR_SET_PDEATHSIG)."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        PR_SET_PDEATHSIG = 1
        return libc.prctl(PR_SET_PDEATHSIG, int(sig), 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False


def _parent_gone(parent: int, ppid: int) -> bool:
    if os.getppid() != ppid:
        return True
    if os.name == "nt":  # os.kill would terminate the process there, not probe it
        return False
    try:
        os.kill(parent, 0)
    except ProcessLookupError:
        return True
    except OSError:
        pass
    return False


def _watchdog(parent: int, ppid: int) -> None:
    """The portable fallback: poll for the parent; once it is gone, stop (SIGTERM to self), then exit."""
    while not _parent_gone(parent, ppid):
        time.sleep(WATCHDOG_SECONDS)
    os.kill(os.getpid(), signal.SIGTERM)
    time.sleep(STOP_GRACE_SECONDS)
    os._exit(137)  # as if killed (128 + SIGKILL)


def worker_init(parent: int, warm: Callable | None = None) -> None:
    """Initializer of every pool worker.

    The worker dies with its parent, whichever way the parent goes (SIGKILL
    included): on Linux the kernel's parent-death signal, elsewhere (and
    besides) a watchdog thread polling ``os.getppid()``. SIGTERM stops it
    cleanly (the file being written is removed); SIGINT is left to the
    parent, which stops the workers itself. Then ``warm`` runs.
    """
    from graspcli.streams import guard_stderr

    guard_stderr()  # a fork inherits the parent's guard; a spawned worker needs its own
    ppid = os.getppid()
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _on_sigterm)
    _set_parent_death_signal(signal.SIGTERM)
    if _parent_gone(parent, ppid):  # the parent died before the death signal was armed
        os._exit(128 + signal.SIGTERM)
    threading.Thread(target=_watchdog, args=(parent, ppid), name="graspcli-watchdog", daemon=True).start()
    if warm is not None:
        warm()


def run_task(fn: Callable, *args: Any) -> Any:
    """Run one task in a pool worker; a SIGTERM meanwhile ends the worker once the task has unwound."""
    global _IN_TASK
    _IN_TASK = True
    try:
        return fn(*args)
    except _Stop:
        os._exit(128 + signal.SIGTERM)
    finally:
        _IN_TASK = False


class WorkerLost(Exception):
    """A task's worker died (killed by a signal, the out-of-memory killer) before returning."""


class SerialExecutor:
    """Runs each task when it is submitted, in this process."""
    workers = 1
    # one task at a time: its outcomes are reported (progress, summary rows) before the next task runs, so an
    # interrupted run's count is that of the reports on disk
    in_flight = 1
    # whole specs per task: they are computed together (graspcli.systems.run_many), so a system's batched
    # path sees a stack of them; 32 keeps the stack worth it while progress still moves every few specs
    units_per_task = 32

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

    def abort(self) -> None:
        pass


def _retire(pool: Any) -> None:
    """Shut a broken or aborted pool down without waiting on its tasks, then join its manager thread.

    The thread closes its wake-up pipe as it ends; the interpreter's exit hook
    writes to that pipe, and if the two race the user sees an "Exception ignored
    ... Bad file descriptor" traceback after a clean interruption. Joined here,
    the pipe is closed (and marked so) before the exit hook runs.
    """
    thread = getattr(pool, "_executor_manager_thread", None)
    pool.shutdown(wait=False, cancel_futures=True)
    if thread is not None:
        thread.join(STOP_GRACE_SECONDS)


def _pool_context():
    """The start method of new pool workers: fork from a process of one thread, else spawn.

    A forked child has every lock as it was at the fork, but only the forking
    thread: a lock another thread of the parent held then (an import in
    progress, a library's queue) is never released in the child, whose first
    use of it blocks for good while the batch waits for its result. Forking
    is the fast start (the child has the parent's imports); a process that
    runs other threads (a Dask client, a notebook kernel, an application
    embedding graspcli) spawns fresh interpreters instead, which read the
    environment and folder of that moment, as a fork would.
    """
    import multiprocessing

    if sys.platform.startswith("linux") and threading.active_count() == 1:
        return multiprocessing.get_context("fork")
    return multiprocessing.get_context("spawn")


class PoolExecutor:
    """A pool of worker processes (``--jobs N``).

    When a worker dies the pool breaks (every task in it fails with
    :class:`WorkerLost`); it is replaced by a fresh pool at once, so that the
    scheduler can retry those tasks.
    """
    def __init__(self, jobs: int, initializer: Callable | None = None) -> None:
        self.workers = jobs
        self.in_flight = 2 * jobs  # one running and one queued per worker
        # a few small specs per task: fewer round trips through the pool's queues
        # and the parent's wake-ups, which otherwise take a core's share from the workers
        self.units_per_task = 4
        self._warm = initializer
        self._pending: set = set()
        self._pool = self._new_pool()

    def _new_pool(self):
        from concurrent.futures import ProcessPoolExecutor

        pool = ProcessPoolExecutor(max_workers=self.workers, mp_context=_pool_context(), initializer=worker_init,
                                   initargs=(os.getpid(), self._warm))
        # workers are spawned on submission: start them now, so that they warm up
        # (initializer) while the parent is still reading the batch
        for _ in range(self.workers):
            pool.submit(_noop)
        return pool

    def submit(self, fn: Callable, *args: Any):
        fut = self._pool.submit(run_task, fn, *args)
        self._pending.add(fut)
        return fut

    def wait(self) -> list:
        from concurrent.futures import FIRST_COMPLETED, wait
        from concurrent.futures.process import BrokenProcessPool

        done, _ = wait(self._pending, return_when=FIRST_COMPLETED)
        out = []
        for fut in done:
            self._pending.discard(fut)
            try:
                out.append((fut, fut.result(), None))
            except BrokenProcessPool:
                out.append((fut, None, WorkerLost("a worker process died before returning")))
                if getattr(self._pool, "_broken", False):
                    _retire(self._pool)
                    self._pool = self._new_pool()
            except Exception as exc:  # a result that could not be sent back, say
                out.append((fut, None, exc))
        return out

    def close(self) -> None:
        self._pool.shutdown(wait=True, cancel_futures=True)

    def abort(self) -> None:
        """Stop every worker now: SIGTERM (each removes the file it is writing), SIGKILL after a grace."""
        procs = list((getattr(self._pool, "_processes", None) or {}).values())
        for p in procs:
            try:
                p.terminate()
            except (OSError, AttributeError):
                pass
        deadline = time.monotonic() + STOP_GRACE_SECONDS
        for p in procs:
            p.join(max(0.0, deadline - time.monotonic()))
        for p in procs:
            if p.is_alive():
                p.kill()
                p.join(1.0)
        _retire(self._pool)


class DaskExecutor:
    """Tasks on a Dask cluster: at ``scheduler``, a given client, or a LocalCluster of ``jobs``
    single-threaded worker processes on 127.0.0.1."""

    def __init__(self, *, scheduler: str | None = None, jobs: int = 1, client: Any = None) -> None:
        from distributed import Client, LocalCluster


        self._own_cluster = self._own_client = None
        if client is None:
            if scheduler:
                try:
                    client = self._own_client = Client(scheduler, timeout=SCHEDULER_HANDSHAKE_SECONDS)
                except (OSError, TimeoutError, ValueError) as exc:
                    raise RunError(f"graspcli: --scheduler {scheduler}: cannot connect to a Dask scheduler: "
                                   f"{type(exc).__name__}: {exc}".rstrip(": ")) from None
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

    def abort(self) -> None:
        for fut in list(self._pending):
            fut.cancel()
        self.close()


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
