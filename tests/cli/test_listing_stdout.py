"""``graspcli list`` and ``graspcli schema`` when stdout is closed or its reader has gone."""
from __future__ import annotations

import io
import subprocess
import sys

import pytest

from graspcli.cli.app import app

from conftest import ROOT

BROKEN_PIPE = 141  # 128 + SIGPIPE, what a shell reports for a tool killed by SIGPIPE
CLOSED = 2  # nowhere to write: a command line that cannot run


class _Failing(io.TextIOBase):
    """A stdout whose writes fail as a pipe without reader (EPIPE) or a closed descriptor (EBADF) do."""

    def __init__(self, exc: OSError) -> None:
        self.exc = exc

    def writable(self) -> bool:
        return True

    def write(self, text: str) -> int:
        raise self.exc

    def fileno(self) -> int:
        raise io.UnsupportedOperation("no descriptor")


def _invoke(argv: list[str]) -> int:
    try:
        app(argv, standalone_mode=True)
    except SystemExit as exc:
        return int(exc.code or 0)
    return 0


@pytest.mark.parametrize("argv", [["list", "metrics"], ["list", "shapes", "--json"], ["schema", "hand"]])
def test_stdout_closed_is_one_line_and_exit_2(argv, monkeypatch, capsys):
    monkeypatch.setattr(sys, "stdout", None)  # what Python sets when descriptor 1 is closed at start-up
    assert _invoke(argv) == CLOSED
    err = capsys.readouterr().err
    assert err == f"graspcli {argv[0]}: stdout is closed: nothing written\n"


@pytest.mark.parametrize("argv", [["list", "objectives"], ["schema", "hand"]])
def test_broken_pipe_exits_quietly_with_141(argv, monkeypatch, capsys):
    monkeypatch.setattr(sys, "stdout", _Failing(BrokenPipeError(32, "Broken pipe")))
    assert _invoke(argv) == BROKEN_PIPE
    assert capsys.readouterr().err == ""


def test_stdout_that_cannot_be_written_is_one_line_and_exit_2(monkeypatch, capsys):
    monkeypatch.setattr(sys, "stdout", _Failing(OSError(9, "Bad file descriptor")))
    assert _invoke(["list", "models"]) == CLOSED
    assert capsys.readouterr().err == "graspcli list: cannot write to stdout: Bad file descriptor\n"


def _shell(command: str) -> subprocess.CompletedProcess:
    return subprocess.run(["sh", "-c", command, "sh", sys.executable], capture_output=True, text=True, cwd=ROOT,
                          timeout=60)


def test_a_real_closed_stdout_gives_no_traceback():
    r = _shell('"$1" -m graspcli list metrics >&-; echo "rc=$?" >&2')
    assert r.stderr == "graspcli list: stdout is closed: nothing written\nrc=2\n"


def test_a_real_broken_pipe_gives_no_traceback():
    # the reader reads nothing; the schema (70 kB) is more than a pipe holds (64 kB), so the writer meets EPIPE
    r = _shell('{ "$1" -m graspcli schema spec; echo "rc=$?" >&2; } | true')
    assert r.stderr == f"rc={BROKEN_PIPE}\n"
