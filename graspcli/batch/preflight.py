"""What can be checked before any work starts: the output folder, optional extras, the scheduler.

Each check returns problem lines (empty when fine), one per problem, each
naming what to do; the command line prints them and exits 2 before a single
spec is read, so that a batch never runs for an hour to fail at its end.
"""
from __future__ import annotations

import errno
import os
import socket
from pathlib import Path
from urllib.parse import urlsplit

from graspcli.tol import SCHEDULER_CONNECT_SECONDS

#: extra → (module that must be importable, the install command the README uses)
EXTRAS = {
    "dask": ("distributed", 'pip install -e ".[dask]"'),
    "render": ("matplotlib", 'pip install -e ".[render]"'),
}


def check_extra(extra: str, option: str) -> list[str]:
    """A line when ``option`` needs an extra whose module is not installed."""
    import importlib.util

    module, install = EXTRAS[extra]
    try:
        found = importlib.util.find_spec(module) is not None
    except (ImportError, ValueError):
        found = False
    if found:
        return []
    return [f"graspcli: {option} needs {module}, which is not installed: {install}"]


def check_out_dir(out: str | Path) -> list[str]:
    """A line when ``out`` cannot be the output folder: a file, under a file, not creatable, not writable.

    Creates the folder (it is about to be written to anyway) and probes it
    with a temporary file, which is the only test that also sees read-only
    mounts, ACLs and full quotas.
    """
    import tempfile

    out = Path(out)
    if out.exists() and not out.is_dir():
        return [f"{out}: -o: not a folder (a file of that name is in the way)"]
    for parent in out.parents:
        if parent.exists():
            if not parent.is_dir():
                return [f"{out}: -o: cannot create the folder: {parent} is a file"]
            break
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        return [f"{out}: -o: cannot create the folder: {exc.strerror or exc}"]
    try:
        fd, probe = tempfile.mkstemp(prefix=".graspcli-probe.", dir=out)
    except OSError as exc:
        why = "read-only file system" if exc.errno == errno.EROFS else (exc.strerror or str(exc))
        return [f"{out}: -o: folder is not writable ({why})"]
    os.close(fd)
    os.unlink(probe)
    return []


def _host_port(address: str) -> tuple[str, int] | None:
    """(host, port) of a ``tcp://`` / ``tls://`` / ``host:port`` address; None for other protocols."""
    text = address if "://" in address else f"tcp://{address}"
    parts = urlsplit(text)
    if parts.scheme not in ("tcp", "tls") or not parts.hostname:
        return None
    try:
        port = parts.port
    except ValueError:
        return None
    return parts.hostname, port if port is not None else 8786  # Dask's default scheduler port


def check_scheduler(address: str) -> list[str]:
    """A line when nothing answers at the scheduler's TCP address within SCHEDULER_CONNECT_SECONDS."""
    hp = _host_port(address)
    if hp is None:  # ucx://, inproc://: left to Dask
        return []
    try:
        with socket.create_connection(hp, timeout=SCHEDULER_CONNECT_SECONDS):
            return []
    except OSError as exc:
        why = "timed out" if isinstance(exc, socket.timeout) else (exc.strerror or str(exc))
        return [f"graspcli: --scheduler {address}: no Dask scheduler reachable ({why} within "
                f"{SCHEDULER_CONNECT_SECONDS:g} s); start one (dask scheduler) or leave out --scheduler "
                "for a local cluster"]


def check_run(*, out: str | Path | None, engine: str = "local", scheduler: str | None = None,
              render: bool = False) -> list[str]:
    """Every check that applies to one run, in the order a user would fix them."""
    lines: list[str] = []
    if engine == "dask":
        lines += check_extra("dask", "--engine dask")
    if render:
        lines += check_extra("render", "--render")
    if out is not None:
        lines += check_out_dir(out)
    if engine == "dask" and scheduler and not check_extra("dask", "--engine dask"):
        lines += check_scheduler(scheduler)
    return lines
