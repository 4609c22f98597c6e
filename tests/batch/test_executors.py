"""The pool executor's lifecycle: what is left behind when a pool is aborted or replaced."""
import threading
import time

from graspcli.batch.executors import PoolExecutor


def _sleep(seconds):
    time.sleep(seconds)
    return seconds


def _manager_threads():
    return [t for t in threading.enumerate() if type(t).__name__ == "_ExecutorManagerThread" and t.is_alive()]


def test_abort_joins_the_pool_manager_thread():
    # A manager thread still alive when the interpreter exits races the exit hook
    # on its wake-up pipe ("Exception ignored ... Bad file descriptor" after a
    # clean Ctrl-C); abort must leave none behind.
    before = set(_manager_threads())
    ex = PoolExecutor(2)
    for _ in range(4):
        ex.submit(_sleep, 5.0)
    time.sleep(0.2)
    ex.abort()
    assert set(_manager_threads()) <= before


def test_close_after_work_leaves_no_manager_thread():
    before = set(_manager_threads())
    ex = PoolExecutor(1)
    ex.submit(_sleep, 0.0)
    assert [r for _, r, _ in ex.wait()] in ([0.0], [None])
    ex.close()
    assert set(_manager_threads()) <= before


# -- a parent with other threads: its workers must not inherit their locks ---------------------------

_HELD = threading.Lock()


def _needs_the_held_lock():
    """A worker's warm-up that takes a lock another thread of the parent holds (as an import in progress would)."""
    with _HELD:
        pass


def _pid(_):
    import os

    return os.getpid()


def test_workers_of_a_threaded_parent_do_not_inherit_held_locks():
    # Forked from this process while another thread holds _HELD, a worker would hold a copy that is never
    # released, and block for good in its warm-up; a fresh interpreter imports the module with the lock free.
    release = threading.Event()
    taken = threading.Event()

    def hold():
        with _HELD:
            taken.set()
            release.wait(120)

    holder = threading.Thread(target=hold, daemon=True)
    holder.start()
    taken.wait(10)
    ex = PoolExecutor(1, initializer=_needs_the_held_lock)
    try:
        ex.submit(_pid, 0)
        fut = next(iter(ex._pending))
        assert fut.result(timeout=120) > 0
    finally:
        release.set()
        ex.close()
        holder.join(10)
