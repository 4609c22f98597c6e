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


#: Linux's unnamed files (``O_TMPFILE``): the data is written to a file with no name, which is then
#: linked under the target's name once complete (``linkat`` through ``/proc/self/fd``). One directory
#: operation per file instead of two (create a temporary name, rename it), and an interrupted write
#: leaves no temporary behind at all: the kernel frees a file that never got a name.
_O_TMPFILE = getattr(os, "O_TMPFILE", 0)
_UNNAMED = bool(_O_TMPFILE) and os.path.isdir("/proc/self/fd")


def _write_all(fd: int, data: bytes) -> None:
    view, done = memoryview(data), 0
    while done < len(data):  # os.write may write less than asked (a signal, a nearly full disk)
        done += os.write(fd, view[done:])
    if FSYNC:
        os.fsync(fd)


def _open_unnamed(folder: str) -> int | None:
    """An unnamed file in ``folder`` (O_TMPFILE, mode 0666 less the umask), or None where the file system has none.

    Raises FileNotFoundError when ``folder`` does not exist.
    """
    try:
        return os.open(folder, _O_TMPFILE | os.O_WRONLY | getattr(os, "O_CLOEXEC", 0), 0o666)
    except FileNotFoundError:
        raise
    except OSError as exc:
        if exc.errno in (errno.EOPNOTSUPP, errno.EISDIR, errno.EINVAL, errno.ENOTDIR):  # no O_TMPFILE here
            return None
        raise


def _write_unnamed(path: str, folder: str, data: bytes) -> bool:
    """Write ``data`` to ``path`` through an unnamed file; False (nothing done) where the file system cannot.

    The complete file gets its name by ``linkat`` (``os.link`` of its
    ``/proc/self/fd`` entry, symlinks followed; the absolute source makes the
    directory descriptor moot). A link never replaces a file: an existing
    target is replaced by linking a temporary name and renaming it, as
    :func:`write_atomic` does without unnamed files.
    """
    try:
        fd = _open_unnamed(folder)
    except FileNotFoundError:
        Path(folder).mkdir(parents=True, exist_ok=True)
        fd = _open_unnamed(folder)
    if fd is None:
        return False
    try:
        _write_all(fd, data)
        source = f"/proc/self/fd/{fd}"
        try:
            os.link(source, path, src_dir_fd=fd)
        except FileExistsError:
            _replace_with(source, fd, path, folder)
        except OSError:  # no linking through /proc here (a sandbox, a policy): the rename path, from the start
            return False
    finally:
        os.close(fd)
    return True


def _replace_with(source: str, fd: int, path: str, folder: str) -> None:
    """Put the unnamed file ``fd`` (``source``: its /proc entry) in place of the existing ``path``.

    A link never replaces a file: the file is linked under a temporary name
    and that is renamed over ``path`` (atomic for readers, as every rename).
    """
    prefix = os.path.join(folder, temp_prefix(os.path.basename(path)))
    for _ in range(tempfile.TMP_MAX):
        tmp = f"{prefix}{secrets.token_hex(4)}.tmp"
        try:
            os.link(source, tmp, src_dir_fd=fd)
            break
        except FileExistsError:
            continue
    else:
        raise FileExistsError(errno.EEXIST, "no unused temporary file name", folder) from None
    try:
        os.replace(tmp, path)
    except BaseException:
        _discard(tmp)
        raise


def _discard(tmp: str) -> None:
    """Remove the temporary ``tmp`` of a write that did not complete (gone already: nothing to do)."""
    try:
        os.unlink(tmp)
    except FileNotFoundError:
        pass


def write_atomic(path: str | Path, text: str | bytes) -> None:
    """Write ``text`` (UTF-8; or ``bytes`` as they are) to ``path`` so that no reader ever sees a part of it.

    On Linux the data goes to an unnamed file in the target's folder that
    is linked under its name once complete (:data:`_UNNAMED`); elsewhere,
    and on file systems without unnamed files, to a temporary file in the
    same folder that is then renamed. Either way an interrupted process
    (even by SIGKILL) leaves either no file, the previous file, or the
    complete new one; with ``GRASPCLI_FSYNC=1`` the data is also fsync'ed
    first (durable across a power loss). The folder is made when it is
    missing. A write is four system calls (open, write, link or rename,
    close; plus fsync on request): the file is created with its final mode
    and written unbuffered.
    """
    # a path of a file whose name is not UTF-8 holds lone surrogates (os.fsdecode); they are written as the
    # escape \udcXX, which is JSON's own escape of that character (it reads back to the same path) and the
    # text a CSV or YAML reader shows; every other str encodes to UTF-8 as it is
    data = text if isinstance(text, bytes) else text.encode("utf-8", "backslashreplace")
    target = os.fspath(path)
    if _UNNAMED and _write_unnamed(target, os.path.dirname(target) or ".", data):
        return
    path = Path(path)
    prefix = temp_prefix(path.name)
    try:
        fd, tmp = _open_temporary(path.parent, prefix)
    except FileNotFoundError:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = _open_temporary(path.parent, prefix)
    try:
        try:
            _write_all(fd, data)
        finally:
            os.close(fd)  # close reports a delayed write error (NFS): it must not pass silently
        os.replace(tmp, path)
    except BaseException:
        _discard(tmp)
        raise
