"""Atomic file writes: a reader sees the old file or the whole new one, never half."""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

from graspcli.tol import FILE_NAME_BYTES


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


#: mkstemp creates files readable by their owner only; reports are shared
#: (cluster folders, web servers), so they get the usual 0666 & ~umask.
MODE = 0o666 & ~_umask()

#: fsync every file before its rename (GRASPCLI_FSYNC=1). Rename alone already
#: makes writes atomic for readers and against the death of the process (even
#: SIGKILL: the page cache survives it); fsync adds durability against power
#: loss or an OS crash, at ~2 ms a file — 40 % of a small spec's run time.
FSYNC = os.environ.get("GRASPCLI_FSYNC", "") not in ("", "0")


#: Bytes mkstemp adds to a prefix: 8 random characters and ".tmp".
_TEMP_TAIL = 12


def temp_prefix(name: str) -> str:
    """``.NAME.`` for a temporary file beside ``NAME``, cut so that the whole temporary name fits a file name."""
    room = FILE_NAME_BYTES - _TEMP_TAIL - 2
    raw = name.encode("utf-8", "surrogateescape")
    if len(raw) > room:
        name = raw[:room].decode("utf-8", "ignore")
    return f".{name}."


def write_atomic(path: str | Path, text: str | bytes) -> None:
    """Write ``text`` (UTF-8; or ``bytes`` as they are) to ``path`` via a temporary file in the same folder and rename.

    The rename is atomic, so an interrupted process (even by SIGKILL)
    leaves either no file, the previous file, or the complete new one; with
    ``GRASPCLI_FSYNC=1`` the data is also fsync'ed first (durable across a
    power loss).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=temp_prefix(path.name), suffix=".tmp", dir=path.parent)
    try:
        binary = isinstance(text, bytes)
        with (os.fdopen(fd, "wb") if binary else os.fdopen(fd, "w", encoding="utf-8", newline="")) as fh:
            fh.write(text)
            fh.flush()
            if FSYNC:
                os.fsync(fh.fileno())
        os.chmod(tmp, MODE)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
