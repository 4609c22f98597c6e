"""Atomic file writes: a reader sees the old file or the whole new one, never half."""
from __future__ import annotations

import errno
import os
import secrets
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


def _open_temporary(folder: Path, prefix: str) -> tuple[int, str]:
    """(fd, path) of a new, empty temporary file ``PREFIX<8 random hex digits>.tmp`` in ``folder``.

    What :func:`tempfile.mkstemp` does (O_EXCL: never an existing file, a
    new name on a clash), but created with the mode the file keeps (0666
    less the umask, as :data:`MODE`) so that no chmod follows. Raises
    FileNotFoundError when ``folder`` does not exist.
    """
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0) | getattr(os, "O_BINARY", 0)
    for _ in range(tempfile.TMP_MAX):
        tmp = os.path.join(folder, f"{prefix}{secrets.token_hex(4)}.tmp")
        try:
            return os.open(tmp, flags, 0o666), tmp
        except FileExistsError:
            continue
    raise FileExistsError(errno.EEXIST, "no unused temporary file name", str(folder))


def write_atomic(path: str | Path, text: str | bytes) -> None:
    """Write ``text`` (UTF-8; or ``bytes`` as they are) to ``path`` via a temporary file in the same folder and rename.

    The rename is atomic, so an interrupted process (even by SIGKILL)
    leaves either no file, the previous file, or the complete new one; with
    ``GRASPCLI_FSYNC=1`` the data is also fsync'ed first (durable across a
    power loss). The folder is made when it is missing. A write is four
    system calls (open, write, close, rename; plus fsync on request): the
    temporary file is created with its final mode and written unbuffered.
    """
    path = Path(path)
    prefix = temp_prefix(path.name)
    try:
        fd, tmp = _open_temporary(path.parent, prefix)
    except FileNotFoundError:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = _open_temporary(path.parent, prefix)
    try:
        try:
            data = text if isinstance(text, bytes) else text.encode("utf-8")
            view, done = memoryview(data), 0
            while done < len(data):  # os.write may write less than asked (a signal, a nearly full disk)
                done += os.write(fd, view[done:])
            if FSYNC:
                os.fsync(fd)
        finally:
            os.close(fd)  # close reports a delayed write error (NFS): it must not pass silently
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
