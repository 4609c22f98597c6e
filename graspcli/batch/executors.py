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


#: How long a Dask scheduler may have had no workers, while tasks of the batch wait, before the run
#: says so on stderr [s]. Dask keeps such tasks for workers that may still come (an adaptive cluster
#: starts them on demand), and so does graspcli; a minute is longer than a worker takes to join and
#: short enough that a stalled run does not stay silent.
NO_WORKERS_WARN_SECONDS = 60.0

#: How often, at most, a Dask run asks its scheduler how many workers it has [s]: a round trip, made
#: only while no task finishes (at most a quarter of NO_WORKERS_WARN_SECONDS), never per task.
NO_WORKERS_POLL_SECONDS = 5.0

#: While the scheduler stays without workers, the notice is given again this often [s]: a line per
#: ten minutes in a log, not one per poll.
NO_WORKERS_REPEAT_SECONDS = 600.0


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


class NoWorkers(WorkerLost):
    """A task was never run: its Dask scheduler had no workers for its ``no-workers-timeout``."""


def _stderr_line(text: str) -> None:
    print(text, file=sys.stderr, flush=True)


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


class NoWorkersNotice:
    """The lines a Dask run gives when its scheduler has had no workers for a while, and when they are back.

    Dask keeps tasks that no worker can take for workers that may come (an
    adaptive cluster, a job queue starting them), so the run waits, as it
    should; these lines say that it does. ``count()`` asks the scheduler for
    its number of workers (a round trip; None: no answer). It is called from
    :meth:`idle` only, which the executor calls when no task has finished for
    :meth:`poll_seconds`, and once from :meth:`finished` after a notice: the
    normal path asks nothing. A notice is given once a spell without workers
    has lasted :data:`NO_WORKERS_WARN_SECONDS`, then again only every
    :data:`NO_WORKERS_REPEAT_SECONDS` of the same spell, or in a new spell
    (workers came back, then left).
    """

    def __init__(self, address: str, count: Callable[[], int | None], emit: Callable[[str], None], *,
                 workers: int | None = None, clock: Callable[[], float] = time.monotonic) -> None:
        self.address = address
        self._count, self._emit, self._clock = count, emit, clock
        self._since = clock() if workers == 0 else None  # when this spell without workers was first seen
        self._said: float | None = None  # when its notice was last given; None: not given in this spell

    @staticmethod
    def poll_seconds() -> float:
        """How long a wait for a task may last before the scheduler is asked for its workers [s]."""
        # a quarter of the warning's delay, so that it comes on time; never a busy loop (50 ms: 20 asks a second)
        return max(0.05, min(NO_WORKERS_POLL_SECONDS, NO_WORKERS_WARN_SECONDS / 4))

    def idle(self, waiting: int) -> None:
        """No task finished for :meth:`poll_seconds` while ``waiting`` tasks are outstanding."""
        n = self._count()
        if n is None:  # no answer: nothing known, nothing said
            return
        if n:
            self._back(n)
            return
        now = self._clock()
        if self._since is None:
            self._since = now
        spell = now - self._since
        if spell < NO_WORKERS_WARN_SECONDS or (self._said is not None and now - self._said < NO_WORKERS_REPEAT_SECONDS):
            return
        self._said = now
        self._emit(f"graspcli: the Dask scheduler {self.address} has had no workers for {spell:.0f} s; "
                   f"{waiting} task{'s are' if waiting != 1 else ' is'} waiting for one. graspcli keeps waiting for "
                   "workers to join (Ctrl-C stops it; the reports already written are kept)")

    def finished(self) -> None:
        """A task was run: the scheduler had a worker (after a notice, asked whether it still has)."""
        if self._said is None:
            self._since = None
            return
        n = self._count()
        if n != 0:
            self._back(n)

    def _back(self, n: int | None) -> None:
        if self._said is not None:
            workers = f"{n} worker{'s' if n != 1 else ''}" if n else "workers"
            self._emit(f"graspcli: the Dask scheduler {self.address} has {workers} again; the batch goes on")
        self._since = self._said = None


#: The exceptions of a task that Dask failed for lack of workers (its ``distributed.scheduler.no-workers-timeout``),
#: by name: ``NoWorkerError`` (no worker at all), ``NoValidWorkerError`` (none meeting its restrictions).
_NO_WORKER_ERRORS = frozenset({"NoWorkerError", "NoValidWorkerError"})


class DaskExecutor:
    """Tasks on a Dask cluster: at ``scheduler``, a given client, or a LocalCluster of ``jobs``
    single-threaded worker processes on 127.0.0.1.

    While tasks wait and the scheduler has no workers, :class:`NoWorkersNotice`
    says so through ``emit`` (default: a line on stderr). When the scheduler
    fails tasks for lack of workers (its ``no-workers-timeout``), they come
    back as :class:`NoWorkers`, and tasks submitted after that fail so at once,
    unsent, until the scheduler has a worker again: the batch ends in one
    timeout, every spec not run reported failed.
    """

    def __init__(self, *, scheduler: str | None = None, jobs: int = 1, client: Any = None,
                 emit: Callable[[str], None] | None = None) -> None:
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
                # the cluster logs at shutdown (heartbeats to a closed scheduler) is noise.
                # The scheduler serves HTTP even without a dashboard, on 8787 unless told: a second run at
                # once found it taken and warned on stderr. A free port, on this host only (":0" binds to all).
                self._own_cluster = LocalCluster(n_workers=jobs, threads_per_worker=1, processes=True,
                                                 host="127.0.0.1", dashboard_address="127.0.0.1:0",
                                                 silence_logs=50)
                client = self._own_client = Client(self._own_cluster)
        self.client = client
        present = len(client.scheduler_info().get("workers", {}))
        self.workers = max(1, present or jobs)
        # a task costs the scheduler a round trip (~1 ms): keep enough queued
        # that workers never wait for it
        self.in_flight = 4 * self.workers
        # ... and amortise it over several small specs per task (results are per spec, as ever)
        self.units_per_task = 8
        self._pending: set = set()
        self._n = 0
        address = scheduler or getattr(client.scheduler, "address", None) or "(of this client)"
        self._notice = NoWorkersNotice(address, self._count_workers, emit or _stderr_line, workers=present)
        self._unsent: list = []  # tasks failed without being sent: (key, None, NoWorkers)
        self._starved: NoWorkers | None = None  # set once the scheduler failed tasks for lack of workers
        self._starved_checked = 0.0  # when the scheduler was last asked whether it has workers again

    def _count_workers(self) -> int | None:
        """The scheduler's number of workers (one small round trip), None when it does not answer."""
        try:
            return len(self.client.nthreads())
        except Exception:  # the scheduler is gone or busy: nothing to say about its workers
            return None

    def _still_starved(self) -> bool:
        """After a no-workers timeout: True until the scheduler has a worker (asked at most once a poll)."""
        now = time.monotonic()
        if now - self._starved_checked >= self._notice.poll_seconds():
            self._starved_checked = now
            if self._count_workers():
                self._starved = None
        return self._starved is not None

    def submit(self, fn: Callable, *args: Any):
        self._n += 1
        key = f"graspcli-{self._n}"
        if self._starved is not None and self._still_starved():  # it would wait a timeout again for nothing
            self._unsent.append((key, None, self._starved))
            return key
        # pure=False: every task runs, even two whose arguments hash alike
        fut = self.client.submit(fn, *args, pure=False, key=key)
        self._pending.add(fut)
        return fut

    def wait(self) -> list:
        import asyncio  # dask's timeout (an alias of TimeoutError from Python 3.11); dask imports it anyway

        from distributed import wait

        if self._unsent:
            out, self._unsent = self._unsent, []
            return out
        futures = list(self._pending)
        while True:
            try:
                done = wait(futures, timeout=self._notice.poll_seconds(), return_when="FIRST_COMPLETED").done
                break
            except (TimeoutError, asyncio.TimeoutError):  # nothing finished for a while: has the scheduler workers?
                self._notice.idle(len(futures))
        out = []
        ran = False
        for fut in done:
            self._pending.discard(fut)
            try:
                out.append((fut, fut.result(), None))
                ran = True
            except Exception as exc:  # a task error or a lost worker
                if type(exc).__name__ in _NO_WORKER_ERRORS:
                    exc = self._no_workers(exc)
                else:
                    ran = ran or type(exc).__name__ != "KilledWorker"  # a worker ran it and raised
                out.append((fut, None, exc))
            fut.release()
        if ran:
            self._notice.finished()
        return out

    def _no_workers(self, exc: BaseException) -> NoWorkers:
        """The task's failure for lack of workers, said once for the run's remaining tasks too."""
        if self._starved is None:
            timeout = getattr(exc, "timeout", None)
            after = f" ({timeout:g} s)" if isinstance(timeout, (int, float)) else ""
            self._starved = NoWorkers(f"not run: the Dask scheduler {self._notice.address} had no workers for its "
                                      f"distributed.scheduler.no-workers-timeout{after}")
            self._starved_checked = time.monotonic()
        return self._starved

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
