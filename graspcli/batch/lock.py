"""One run per output folder: an advisory lock on ``DIR/.graspcli.lock``.

A run that writes into ``DIR`` holds an exclusive ``flock`` on
``DIR/.graspcli.lock`` for as long as it runs; a second run into the same
folder is refused at once (one line, exit 2) rather than waiting, so that a
forgotten terminal or a re-submitted job never silently queues behind another
and never interleaves its files with it. Shards of one batch may share a
folder: each holds the folder's lock *shared* and its own shard lock
(``DIR/.graspcli.shard-I-of-N.lock``) exclusive, so shards run side by side
while a whole run, or the same shard twice, is refused.

The lock dies with its process (the kernel drops it, even after SIGKILL), so
there is never a stale lock to remove by hand; an exclusive holder removes its
lock file when it ends (a taker checks that the file it locked is still the
one at that path), the shared folder lock of shards stays. On NFS, Linux emulates
``flock`` with POSIX byte-range locks, which NFSv4 servers honour across
machines; where ``fcntl`` is missing (Windows) runs are not locked.
"""
from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from graspcli.batch.units import Shard
from graspcli.errors import RunError

LOCK_NAME = ".graspcli.lock"


def lock_names(shard: Shard | None) -> list[tuple[str, bool]]:
    """The lock files a run takes, each with ``shared``: the folder's, then its shard's."""
    if shard is None:
        return [(LOCK_NAME, False)]
    return [(LOCK_NAME, True), (f".graspcli.{shard.tag}.lock", False)]


def _take(path: Path, shared: bool, what: str) -> int:
    """Open and flock ``path``; retried when the file was removed (by its last holder) meanwhile."""
    import fcntl

    while True:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
        try:
            fcntl.flock(fd, (fcntl.LOCK_SH if shared else fcntl.LOCK_EX) | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            raise RunError(f"{path.parent}: another graspcli run is writing to this folder ({what}); "
                           "wait for it to end or choose another -o") from None
        except OSError:
            os.close(fd)
            raise
        try:
            same = os.path.samestat(os.fstat(fd), os.stat(path))
        except FileNotFoundError:
            same = False
        if same:
            return fd
        os.close(fd)  # we locked a file its holder had just removed: take the new one


def _release(path: Path, fd: int, shared: bool) -> None:
    """Drop the lock; an exclusive holder removes the file first (while still holding it), leaving no trace."""
    if not shared:
        try:
            os.unlink(path)
        except OSError:
            pass
    os.close(fd)  # closing the last descriptor drops the flock


@contextmanager
def output_lock(out: str | Path, shard: Shard | None = None) -> Iterator[None]:
    """Hold the output folder's lock (see the module docstring); raises :class:`RunError` when it is taken."""
    try:
        import fcntl  # noqa: F401
    except ImportError:  # pragma: no cover - Windows
        yield
        return
    out = Path(out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise RunError(f"{out}: -o: cannot create the output folder: {exc.strerror or exc}") from None
    held: list[tuple[Path, int, bool]] = []
    try:
        for name, shared in lock_names(shard):
            what = f"shard {shard}" if (shard is not None and not shared) else ("a whole run or a shard" if shard is None else "a whole run")
            try:
                held.append((out / name, _take(out / name, shared, what), shared))
            except OSError as exc:  # a read-only folder, say: the lock file cannot be created
                raise RunError(f"{out}: -o: folder is not writable: {exc.strerror or exc}") from None
        yield
    finally:
        for path, fd, shared in reversed(held):
            _release(path, fd, shared)
