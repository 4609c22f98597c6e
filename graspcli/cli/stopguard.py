"""A stop that a long compiled computation cannot delay.

Python runs a signal's handler in the main thread, between bytecodes. A
SIGINT or SIGTERM that arrives while the main thread is inside one long
compiled call (the hull kernels at high ``cone_edges``: minutes) used to
wait for that call to end. The interpreter's C-level handler still writes
the signal's number to the wakeup fd at once, and the kernels that run long
release the GIL; so a thread reading the wakeup fd gives the main thread a
grace period to run its handler, and ends the process when it has not.

Ending then is as safe as a kill at that moment: every report and table is
written to a temporary file and renamed (:mod:`graspcli.report.atomic`), so
a file is whole or absent, and ``--resume`` does the rest.
"""
from __future__ import annotations

import signal
import socket
import threading
from collections.abc import Callable

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class StopGuard:
    """While entered (in the main thread): a SIGINT or SIGTERM whose Python handler has not run after ``grace``
    seconds [s] calls ``on_stuck(signum)``, from another thread; ``on_stuck`` ends the process.

    The handlers the caller installs call :meth:`handled` first: the main thread then unwinds by itself.
    """

    def __init__(self, grace: float, on_stuck: Callable[[int], None]) -> None:
        self.grace = float(grace)
        self.on_stuck = on_stuck
        self._handled = threading.Event()
        self._previous = -1
        self._read: socket.socket | None = None
        self._write: socket.socket | None = None
        self._thread: threading.Thread | None = None

    def handled(self) -> None:
        """Say that the main thread ran a stop signal's handler: it is not stuck."""
        self._handled.set()

    def __enter__(self) -> StopGuard:
        # a socket pair, not a pipe: the one kind of wakeup fd every platform takes
        self._read, self._write = socket.socketpair()
        self._write.setblocking(False)  # the C handler must never block on a full buffer
        self._previous = signal.set_wakeup_fd(self._write.fileno(), warn_on_full_buffer=False)
        self._thread = threading.Thread(target=self._watch, name="graspcli-stop", daemon=True)
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        signal.set_wakeup_fd(self._previous)
        self._handled.set()  # a signal being waited on is the main thread's now
        assert self._write is not None and self._read is not None
        self._write.close()  # the watcher's recv returns b"" and it ends
        if self._thread is not None:
            self._thread.join()
        self._read.close()

    def _watch(self) -> None:
        assert self._read is not None
        while True:
            try:
                data = self._read.recv(64)
            except OSError:
                return
            if not data:
                return
            stops = [s for s in data if s in STOP_SIGNALS]
            if not stops:
                continue  # another handled signal (SIGCHLD of a pool, ...)
            if self._handled.wait(self.grace):
                return  # the main thread runs its handler: it stops by itself
            self.on_stuck(stops[0])
            return
