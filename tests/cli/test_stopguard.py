"""The stop guard: a stop signal whose handler does not run in time reaches ``on_stuck``; one that does, not."""
from __future__ import annotations

import os
import signal
import threading
import time

import pytest

from graspcli.cli.stopguard import StopGuard

pytestmark = pytest.mark.skipif(os.name == "nt", reason="POSIX signals to oneself")


@pytest.fixture
def sigterm_handler():
    previous = signal.getsignal(signal.SIGTERM)
    yield lambda handler: signal.signal(signal.SIGTERM, handler)
    signal.signal(signal.SIGTERM, previous)


@pytest.mark.parametrize("takes_it", [True, False])
def test_on_stuck_only_when_the_handler_did_not_run(sigterm_handler, takes_it):
    stuck: list[int] = []
    called = threading.Event()

    def on_stuck(signum: int) -> None:
        stuck.append(signum)
        called.set()

    before = signal.set_wakeup_fd(-1)
    signal.set_wakeup_fd(before)
    with StopGuard(0.2, on_stuck) as guard:
        # a handler that does not say it ran stands for a main thread held in compiled code
        sigterm_handler(lambda signum, frame: guard.handled() if takes_it else None)
        os.kill(os.getpid(), signal.SIGTERM)
        called.wait(2.0)
    assert stuck == ([] if takes_it else [signal.SIGTERM])
    assert signal.set_wakeup_fd(before) == before  # the previous wakeup fd is back


def test_other_signals_are_not_stops(sigterm_handler):
    stuck: list[int] = []
    previous = signal.signal(signal.SIGUSR1, lambda signum, frame: None)
    try:
        with StopGuard(0.05, stuck.append):
            os.kill(os.getpid(), signal.SIGUSR1)
            time.sleep(0.3)
    finally:
        signal.signal(signal.SIGUSR1, previous)
    assert stuck == []
