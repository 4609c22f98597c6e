"""Reliability of batch runs: the attacks of a hostile or unlucky user, as tests.

One bad spec never costs another its result (whatever --jobs or engine), a
lost worker never stops the batch, workers die with their parent, SIGTERM is
a clean interruption, concurrent runs cannot corrupt one folder, stale
outputs of a spec that became invalid go away, and everything that can be
checked before work starts is checked then, one line each.
"""
from __future__ import annotations

import csv
import errno
import json
import multiprocessing
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from graspcli.batch import RunOptions, executors, run_batch
from graspcli.cli.app import app

ROOT = Path(__file__).resolve().parents[2]

SPEC = """name: {name}
object: {{shape: {{box: [0.1, 0.1, 0.1]}}, mass: {mass}}}
contacts:
  - {{position: [0, -0.05, 0], normal: [0, 1, 0], model: soft, mu: 0.5, mu_torsion: 0.01}}
  - {{position: [0, 0.05, 0], normal: [0, -1, 0], model: soft, mu: 0.5, mu_torsion: 0.01}}
analysis: {{quality: [epsilon_l1, min_singular]}}
forces: {{objective: min_norm}}
"""


def spec(folder: Path, name: str, mass: str = "0.2", *, file: str | None = None, body: str | None = None) -> str:
    folder.mkdir(parents=True, exist_ok=True)
    p = folder / (file or f"{name}.yaml")
    p.write_text(body if body is not None else SPEC.format(name=name, mass=mass))
    return str(p)


def good(folder: Path, n: int, prefix: str = "g") -> list[str]:
    return [spec(folder, f"{prefix}{i:03d}", f"{0.1 + 0.01 * i:.2f}") for i in range(n)]


def hostile(folder: Path) -> list[str]:
    """Specs whose failure happens outside the systems' own error handling."""
    deep = 990
    return [
        spec(folder, "bigint", "9" * 400),  # OverflowError when the integer becomes a float
        spec(folder, "huge", "1.0e+308"),  # m·g overflows: non-finite numbers in the report
        spec(folder, "deep", file="deep.yaml", body=SPEC.format(name="deep", mass="0.2").replace(
            "mass: 0.2}", "mass: 0.2, center_of_mass: " + "[" * deep + "0" + "]" * deep + "}")),
        spec(folder, "x" * 256, file="longname.yaml"),  # ENAMETOOLONG for every output file
    ]


def cli(*args, timeout: float = 120, **kw) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run([sys.executable, "-m", "graspcli", *map(str, args)], capture_output=True, text=True,
                          timeout=timeout, env=env, **kw)


def _default_signals() -> None:
    # a child inherits an ignored SIGINT (a background job, or a test process some library set
    # it in): Python then installs no KeyboardInterrupt handler, and the CLI's Ctrl-C path is not
    # what runs. The tests are about that path, so the child starts with the default disposition.
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def popen(*args, **kw) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.Popen([sys.executable, "-m", "graspcli", *map(str, args)], stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True, env=env, preexec_fn=_default_signals, **kw)


def summary(out: Path) -> list[dict]:
    with (out / "summary.csv").open(newline="") as fh:
        return list(csv.DictReader(fh))


def children(pid: int) -> set[int]:
    """Direct children of ``pid`` (Linux /proc)."""
    out: set[int] = set()
    for task in Path(f"/proc/{pid}/task").glob("*"):
        try:
            out |= {int(c) for c in (task / "children").read_text().split()}
        except OSError:
            pass
    return out


def alive(pid: int) -> bool:
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"  # a zombie has exited


def wait_for(predicate, timeout: float, step: float = 0.02) -> bool:
    deadline = time.time() + timeout
    while time.time() < deadline:
        if predicate():
            return True
        time.sleep(step)
    return predicate()


linux_only = pytest.mark.skipif(not Path("/proc/self/task").is_dir(), reason="needs Linux /proc")
runner = CliRunner()


# -- 1. one bad spec is that spec's outcome only, identical for every engine ---------------------


@pytest.fixture(scope="module")
def mixed(tmp_path_factory):
    d = tmp_path_factory.mktemp("mixed")
    paths = good(d / "specs", 3) + hostile(d / "specs") + good(d / "specs", 4, prefix="h")
    return d, paths


_REFERENCE: list = []  # the serial run's outcomes, for the other engines to match


def _states(res) -> list[tuple[str, str]]:
    return [(Path(o.path).name, o.state) for o in res.outcomes]


@pytest.mark.parametrize("engine,jobs", [("local", 1), ("local", 2), ("dask", 2)])
def test_a_bad_spec_never_fails_its_neighbours(mixed, engine, jobs):
    if engine == "dask":
        pytest.importorskip("distributed")
    d, paths = mixed
    out = d / f"out-{engine}-{jobs}"
    res = run_batch(paths, RunOptions(out_dir=out, jobs=jobs, engine=engine))
    states = dict(_states(res))
    goods = [Path(p).name for p in paths if Path(p).name[0] in "gh" and Path(p).name != "huge.yaml"]
    assert all(states[n] == "ok" for n in goods), states
    # each hostile spec is invalid (an input problem) or failed, never a worker failure
    assert states["bigint.yaml"] == "invalid" and states["deep.yaml"] == "invalid"
    assert states["longname.yaml"] == "invalid"
    assert states["huge.yaml"] in ("invalid", "failed")
    for o in res.outcomes:
        assert all("\n" not in line for line in o.lines)
        assert not any("worker failed" in line for line in o.lines), o.lines
    rows = summary(out)
    assert {r["name"] for r in rows} >= {f"g{i:03d}" for i in range(3)} | {f"h{i:03d}" for i in range(4)}
    # identical for every engine (the serial run is the reference): states, lines, summary
    seen = [(Path(o.path).name, o.state, o.lines) for o in res.outcomes]
    ref = d / "out-local-1"
    if out == ref:
        _REFERENCE[:] = seen
    elif _REFERENCE:
        assert seen == [(n, s, tuple(ln.replace(str(ref), str(out)) for ln in lines)) for n, s, lines in _REFERENCE]
        assert (out / "summary.csv").read_bytes() == (ref / "summary.csv").read_bytes()


def test_load_failures_are_invalid_with_one_line_and_no_report(tmp_path):
    paths = hostile(tmp_path / "specs")
    r = cli("analyze", paths[0], paths[2], "-o", tmp_path / "out")
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert "Traceback" not in r.stderr
    assert len([ln for ln in lines if ln.startswith(paths[0])]) == 1
    assert len([ln for ln in lines if ln.startswith(paths[2])]) == 1
    assert not list((tmp_path / "out").glob("*.report.json"))


def test_runtime_warnings_become_at_most_one_line_per_spec(tmp_path):
    p = spec(tmp_path, "huge", "1.0e+308")
    r = cli("analyze", p, "-o", tmp_path / "out")
    assert r.returncode in (1, 2) and "Traceback" not in r.stderr
    for line in r.stderr.strip().splitlines():  # every line is a located line (no warning source text)
        assert line.startswith((p, "graspcli ")), line
    assert sum(": warning: " in ln for ln in r.stderr.splitlines()) <= 1


@pytest.mark.parametrize("jobs", [1, 2])
def test_no_space_while_writing_one_spec_fails_that_spec_only(tmp_path, monkeypatch, jobs):
    import graspcli.report as report

    real = report.write_atomic

    def full(path, text):
        if Path(path).name.startswith("g001."):
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))
        return real(path, text)

    monkeypatch.setattr(report, "write_atomic", full)
    # the workers see the patch only as forked copies of this process (a process with other threads, such as
    # a test process after a Dask test, would spawn them: graspcli.batch.executors._pool_context)
    monkeypatch.setattr(executors, "_pool_context", lambda: multiprocessing.get_context("fork"))
    paths = good(tmp_path / "specs", 3)
    res = run_batch(paths, RunOptions(out_dir=tmp_path / "out", jobs=jobs))
    assert [o.state for o in res.outcomes] == ["ok", "failed", "ok"]
    assert res.exit_code == 1
    (line,) = [ln for ln in res.outcomes[1].lines if "No space left" in ln]
    assert line.startswith(paths[1]) and "worker failed" not in line
    rows = summary(tmp_path / "out")  # the failed spec has its failed row, as when computing fails
    assert [(r["name"], r["status"]) for r in rows] == [("g000", "ok"), ("g001", "failed"), ("g002", "ok")]
    assert "No space left" in rows[1]["message"]


def test_summary_that_cannot_be_renamed_is_one_line_and_reports_stay(tmp_path, monkeypatch):
    real = os.replace

    def full(src, dst, *a, **kw):
        if Path(dst).name == "summary.csv":
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(dst))
        return real(src, dst, *a, **kw)

    monkeypatch.setattr(os, "replace", full)
    paths = good(tmp_path / "specs", 2)
    out = tmp_path / "out"
    r = runner.invoke(app, ["analyze", *paths, "-o", str(out), "-q"])
    assert r.exit_code == 1, r.output
    assert "summary.csv" in r.output and "No space left" in r.output and "Traceback" not in r.output
    assert len(r.output.strip().splitlines()) == 1
    assert len(list(out.glob("*.report.json"))) == 2
    assert not [p for p in out.iterdir() if "summary" in p.name]  # no temporary left behind


def _fsize_limit(limit: int):
    def apply() -> None:
        import resource

        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    return apply


@pytest.mark.skipif(sys.platform == "win32", reason="RLIMIT_FSIZE is POSIX")
def test_file_too_large_on_summary_is_one_line_and_reports_stay(tmp_path):
    paths = good(tmp_path / "specs", 30)
    out = tmp_path / "out"
    assert cli("analyze", paths[0], "-o", tmp_path / "probe", "-q").returncode == 0
    biggest = max(p.stat().st_size for p in (tmp_path / "probe").iterdir())
    r = cli("analyze", *paths, "-o", out, "-q", preexec_fn=_fsize_limit(biggest + 512))
    assert r.returncode == 1, r.stderr
    assert "Traceback" not in r.stderr and "File too large" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert len(list(out.glob("*.report.json"))) == 30
    assert not (out / "summary.csv").exists()


@pytest.mark.skipif(sys.platform == "win32", reason="RLIMIT_FSIZE is POSIX")
def test_a_summary_not_written_never_claims_every_report_was(tmp_path):
    # with the disk full, reports failed and the summary's line still said "the reports are written"
    paths = good(tmp_path / "specs", 3)
    r = cli("analyze", *paths, "-o", tmp_path / "out", "-q", preexec_fn=_fsize_limit(64))
    assert r.returncode == 1, r.stderr
    assert r.stderr.count("failed while writing") == 3 and "summary.csv: not written: File too large" in r.stderr
    assert "the reports are written" not in r.stderr and "every report written is complete" in r.stderr, r.stderr


# -- 2. a lost worker: the specs in flight are retried once in a fresh worker ---------------------


@linux_only
def test_a_killed_worker_costs_no_result(tmp_path):
    paths = good(tmp_path / "specs", 60)
    out = tmp_path / "out"
    proc = popen("analyze", *paths, "-o", out, "-j", "2", "-q")
    try:
        assert wait_for(lambda: len(list(out.glob("*.report.json"))) >= 2, 60)
        workers = children(proc.pid)
        assert workers
        os.kill(min(workers), signal.SIGKILL)
        _, err = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert "Traceback" not in err and "BrokenProcessPool" not in err, err
    assert proc.returncode == 0, err
    assert [r["name"] for r in summary(out)] == [f"g{i:03d}" for i in range(60)]
    pids = {json.loads(f.read_text())["pid"] for f in out.glob("*.run.json")}
    assert pids - workers, "no spec ran in a fresh pool: the kill came too late to test anything"


def test_a_unit_lost_twice_is_failed_and_the_rest_complete(tmp_path, monkeypatch):
    from concurrent.futures.process import BrokenProcessPool

    from graspcli.batch import executors

    class Dying(executors.SerialExecutor):
        """Every task holding g001 is lost, as if its worker were killed each time."""

        units_per_task = 4

        def submit(self, fn, *args):
            self._n += 1
            paths = args[0] if isinstance(args[0], list) else [args[0]]
            if any(p.endswith("g001.yaml") for p in paths):
                self._done.append((self._n, None, BrokenProcessPool("a worker died")))
            else:
                self._done.append((self._n, fn(*args), None))
            return self._n

    from graspcli.batch import runner

    monkeypatch.setattr(runner, "_executor", lambda options, client=None, units=2: Dying())
    paths = good(tmp_path / "specs", 6)
    res = run_batch(paths, RunOptions(out_dir=tmp_path / "out", jobs=2))
    assert [o.state for o in res.outcomes] == ["ok", "failed", "ok", "ok", "ok", "ok"]
    assert "worker" in res.outcomes[1].lines[0] and "\n" not in res.outcomes[1].lines[0]
    assert len(summary(tmp_path / "out")) == 5


# -- 3. workers die with their parent; SIGTERM is a clean, resumable interruption ----------------


@linux_only
@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM])
def test_workers_die_with_their_parent(tmp_path, sig):
    paths = good(tmp_path / "specs", 200)
    out = tmp_path / "out"
    proc = popen("analyze", *paths, "-o", out, "-j", "2", "-q")
    try:
        assert wait_for(lambda: len(list(out.glob("*.report.json"))) >= 2, 60)
        workers = children(proc.pid)
        assert len(workers) == 2
        os.kill(proc.pid, sig)
        proc.wait(timeout=30)
        assert wait_for(lambda: not any(alive(w) for w in workers), 5), "workers outlived their parent"
        n = len(list(out.glob("*.report.json")))
        time.sleep(0.5)
        assert len(list(out.glob("*.report.json"))) == n  # nobody writes any more
    finally:
        proc.kill()
        proc.wait()


@linux_only
@pytest.mark.parametrize("sig,code", [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_sigterm_is_exit_143_clean_and_resumable(tmp_path, sig, code):
    # enough specs that the run cannot finish between the fifth report and the signal, however fast
    # the batched path is and however late a loaded machine runs this test's next line
    paths = good(tmp_path / "specs", 1000)
    out = tmp_path / "out"
    proc = popen("analyze", *paths, "-o", out, "-j", "2", "-q")
    try:
        assert wait_for(lambda: len(list(out.glob("*.report.json"))) >= 5, 60)
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=30)
    finally:
        proc.kill()
    assert proc.returncode == code, err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1 and "--resume" in err, err
    assert not (out / "summary.csv").exists()
    assert not list(out.glob(".*.tmp"))  # workers stopped cleanly: no temporary files left
    r = cli("analyze", *paths, "-o", out, "-j", "2", "--resume", "-q")
    assert r.returncode == 0, r.stderr
    assert [row["name"] for row in summary(out)] == [f"g{i:03d}" for i in range(len(paths))]


#: ε_∞ of four soft contacts at 32 edges: one compiled search of 10–30 s, which never returns to Python midway
LONG_KERNEL = """name: long
object: {shape: {box: [0.1, 0.1, 0.1]}, mass: 0.2, torque_length: 0.05}
defaults: {model: soft, mu: 0.6, mu_torsion: 0.01}
contacts:
  - {position: [0.05, 0, 0.01], normal: [-5, 0, -1]}
  - {position: [0, 0.05, 0], normal: [0, -1, 0]}
  - {position: [-0.05, 0, -0.01], normal: [5, 0, 1]}
  - {position: [0, -0.05, 0], normal: [0, 1, 0]}
analysis: {cone_edges: 32, quality: [epsilon_linf]}
"""


def _cpu_seconds(pid: int) -> float:
    """User + system CPU time of process ``pid`` [s] (Linux /proc)."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


@linux_only
@pytest.mark.parametrize("sig,code", [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_a_stop_signal_ends_a_serial_run_inside_a_long_kernel(tmp_path, sig, code):
    """In one process the handler runs only between bytecodes: a stop during a 30 s compiled search waited for it
    (up to minutes at high cone_edges). The run now ends STOP_GRACE_SECONDS after the signal, with its one line."""
    from graspcli.tol import STOP_GRACE_SECONDS

    first = executors.SerialExecutor.units_per_task  # one task's specs, then the long one in the next task
    paths = good(tmp_path / "specs", first) + [spec(tmp_path / "specs", "long", body=LONG_KERNEL)]
    out = tmp_path / "out"
    proc = popen("analyze", *paths, "-o", out, "-j", "1", "-q")
    try:
        assert wait_for(lambda: len(list(out.glob("g*.report.json"))) == first, 60)
        busy = _cpu_seconds(proc.pid) + 1.5
        assert wait_for(lambda: _cpu_seconds(proc.pid) > busy, 60)  # into the search, however loaded the machine
        sent = time.monotonic()
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=STOP_GRACE_SECONDS + 10)  # the search alone takes 30 s
        took = time.monotonic() - sent
    finally:
        proc.kill()
    assert proc.returncode == code, err
    assert took < STOP_GRACE_SECONDS + 5
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    assert "cannot stop midway" in err and f"after {first} of {first + 1} specs" in err and "--resume" in err, err
    for f in out.glob("g*.report.json"):
        assert json.loads(f.read_text())["name"] == f.name.split(".")[0]  # whole
    assert not (out / "long.report.json").exists()


# -- 4. concurrent runs into one folder ------------------------------------------------------------


def test_a_second_run_into_a_busy_folder_refuses_with_one_line(tmp_path):
    from graspcli.batch.lock import output_lock

    paths = good(tmp_path / "specs", 2)
    out = tmp_path / "out"
    with output_lock(out):
        r = cli("analyze", *paths, "-o", out)
    assert r.returncode == 2
    (line,) = r.stderr.strip().splitlines()
    assert str(out) in line and "another graspcli run" in line
    assert not list(out.glob("*.report.json"))
    assert cli("analyze", *paths, "-o", out, "-q").returncode == 0  # free again


def test_shards_share_a_folder_but_not_with_a_whole_run(tmp_path):
    from graspcli.batch.lock import output_lock
    from graspcli.batch.units import Shard

    out = tmp_path / "out"
    with output_lock(out, Shard(1, 2)), output_lock(out, Shard(2, 2)):
        from graspcli.errors import RunError

        with pytest.raises(RunError):
            with output_lock(out):
                pass
        with pytest.raises(RunError):
            with output_lock(out, Shard(1, 2)):
                pass


def test_two_concurrent_runs_never_corrupt_the_summary(tmp_path):
    paths = good(tmp_path / "specs", 40)
    out = tmp_path / "out"
    a, b = popen("analyze", *paths, "-o", out, "-q"), popen("analyze", *paths, "-o", out, "-q")
    ea, eb = a.communicate(timeout=120)[1], b.communicate(timeout=120)[1]
    codes = sorted((a.returncode, b.returncode))
    assert codes in ([0, 0], [0, 2]), (ea, eb)
    for err in (ea, eb):
        assert "Traceback" not in err
    rows = summary(out)
    assert [r["name"] for r in rows] == [f"g{i:03d}" for i in range(40)]
    assert b"\0" not in (out / "summary.csv").read_bytes()


def test_summary_temporaries_have_unique_names(tmp_path):
    from graspcli.batch.runner import _SummaryStream

    a, b = _SummaryStream(tmp_path / "summary.csv"), _SummaryStream(tmp_path / "summary.csv")
    assert a.partial != b.partial
    a.write(({"name": "a"},))
    b.write(({"name": "b"},))
    a.close()
    b.close()
    assert [r["name"] for r in summary(tmp_path)] == ["b"]
    assert [p.name for p in tmp_path.iterdir()] == ["summary.csv"]


# -- 7. stale outputs of a spec that became invalid -------------------------------------------------


def test_stale_outputs_of_a_spec_that_became_invalid_are_removed(tmp_path):
    p, q = good(tmp_path / "specs", 2)
    out = tmp_path / "out"
    assert run_batch([p, q], RunOptions(out_dir=out)).exit_code == 0
    mine = (out / "g000.notes.txt")
    mine.write_text("written by the user")
    Path(p).write_text(Path(p).read_text().replace("mass: 0.10", "mass: -1"))
    res = run_batch([p, q], RunOptions(out_dir=out))
    assert res.exit_code == 2
    lines = res.outcomes[0].lines
    assert any("removed stale outputs" in ln and "g000.report.json" in ln for ln in lines), lines
    assert not (out / "g000.report.json").exists() and not (out / "g000.run.json").exists()
    assert mine.exists() and (out / "g001.report.json").exists()
    # a spec of another path with the same name keeps its outputs
    other = spec(tmp_path / "other", "g001", "-1")
    res = run_batch([other], RunOptions(out_dir=out))
    assert res.exit_code == 2 and (out / "g001.report.json").exists()
    assert not any("removed" in ln for ln in res.outcomes[0].lines)


@pytest.mark.skipif(sys.platform == "win32", reason="RLIMIT_FSIZE is POSIX")
def test_a_summary_that_cannot_be_written_leaves_no_earlier_summary(tmp_path):
    paths = good(tmp_path / "specs", 30)
    out = tmp_path / "out"
    assert cli("analyze", *paths, "-o", out, "-q").returncode == 0
    biggest = max(p.stat().st_size for p in out.glob("*.report.json"))
    r = cli("analyze", *paths, "-o", out, "-q", "--seed", "1", preexec_fn=_fsize_limit(biggest + 512))
    assert r.returncode == 1 and "summary.csv: not written" in r.stderr, r.stderr
    assert not (out / "summary.csv").exists()  # the earlier run's would pass for this one's
    assert not (out / "summary.grasp.csv").exists() and not (out / "contacts.csv").exists()


def test_a_spec_given_to_the_wrong_command_keeps_what_its_command_wrote(tmp_path):
    kin = str(Path(__file__).resolve().parents[2] / "specs" / "kinematics" / "sphere-on-plane.yaml")
    out = tmp_path / "out"
    assert run_batch([kin], RunOptions(command="kinematics", out_dir=out)).exit_code == 0
    written = sorted(p.name for p in out.glob("sphere-on-plane.*"))
    assert "sphere-on-plane.report.json" in written
    res = run_batch([kin], RunOptions(command="analyze", out_dir=out))
    assert res.exit_code == 2 and "runs with 'graspcli kinematics'" in res.outcomes[0].lines[0]
    assert not any("removed" in ln for ln in res.outcomes[0].lines)
    assert sorted(p.name for p in out.glob("sphere-on-plane.*")) == written


def test_a_renamed_spec_removes_the_outputs_of_its_old_name(tmp_path):
    p, q = good(tmp_path / "specs", 2)
    out = tmp_path / "out"
    assert run_batch([p, q], RunOptions(out_dir=out)).exit_code == 0
    Path(p).write_text(Path(p).read_text().replace("name: g000", "name: renamed"))
    res = run_batch([p, q], RunOptions(out_dir=out))
    assert res.exit_code == 0
    assert any("removed the outputs of its earlier name 'g000'" in ln for ln in res.outcomes[0].lines)
    assert not list(out.glob("g000.*")) and (out / "renamed.report.json").exists()
    assert (out / "g001.report.json").exists() and not any("removed" in ln for ln in res.outcomes[1].lines)


def test_two_specs_that_swap_names_keep_both_results(tmp_path):
    p, q = good(tmp_path / "specs", 2)
    out = tmp_path / "out"
    assert run_batch([p, q], RunOptions(out_dir=out)).exit_code == 0
    a, b = Path(p).read_text(), Path(q).read_text()
    Path(p).write_text(a.replace("name: g000", "name: g001"))
    Path(q).write_text(b.replace("name: g001", "name: g000"))
    for jobs in (1, 2):
        res = run_batch([p, q], RunOptions(out_dir=out, jobs=jobs))
        assert res.exit_code == 0 and not any("removed" in ln for o in res.outcomes for ln in o.lines)
        assert json.loads((out / "g001.report.json").read_text())["spec"] == p
        assert json.loads((out / "g000.report.json").read_text())["spec"] == q


def test_stale_csv_outputs_are_removed_too(tmp_path):
    (p,) = good(tmp_path / "specs", 1)
    out = tmp_path / "out"
    assert run_batch([p], RunOptions(out_dir=out, formats=("csv",))).exit_code == 0
    assert (out / "g000.report.csv").exists()
    Path(p).write_text("name: g000\nobject: [")
    res = run_batch([p], RunOptions(out_dir=out, formats=("csv",)))
    assert res.exit_code == 2
    assert not (out / "g000.report.csv").exists() and not (out / "g000.run.json").exists()


@pytest.mark.parametrize("broken", ["name: victim-x\nobject: {shape: [", "object: {shape: [\nname: victim-x\n",
                                    "name: victim/x\n"])
def test_stale_outputs_of_a_spec_that_cannot_be_named_now_are_removed(tmp_path, broken):
    # the report name came from name:, not the file's stem; once the YAML no longer parses (or the name is no
    # longer valid) the name cannot be read, and the stem found no record: the ok report stayed as current
    p = spec(tmp_path / "specs", "victim-x", file="spec.yaml")
    (q,) = good(tmp_path / "specs", 1)
    out = tmp_path / "out"
    assert run_batch([p, q], RunOptions(out_dir=out)).exit_code == 0
    Path(p).write_text(broken)
    res = run_batch([p, q], RunOptions(out_dir=out))
    assert res.exit_code == 2
    assert any("removed stale outputs" in ln and "victim-x.report.json" in ln for ln in res.outcomes[0].lines), \
        res.outcomes[0].lines
    assert not (out / "victim-x.report.json").exists() and not (out / "victim-x.run.json").exists()
    assert (out / "g000.report.json").exists() and (out / "g000.run.json").exists()


# -- 8 (part). resume reads only regular files --------------------------------------------------------


def test_resume_never_reads_a_device_named_in_a_run_record(tmp_path):
    (p,) = good(tmp_path / "specs", 1)
    out = tmp_path / "out"
    assert run_batch([p], RunOptions(out_dir=out)).exit_code == 0
    rec = json.loads((out / "g000.run.json").read_text())
    rec["files"].append({"path": "/dev/zero", "sha256": "0" * 64})
    (out / "g000.run.json").write_text(json.dumps(rec))
    r = cli("analyze", p, "-o", out, "--resume", "-q", timeout=30)
    assert r.returncode == 0, r.stderr


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs FIFOs")
def test_resume_never_opens_a_fifo_run_record(tmp_path):
    (p,) = good(tmp_path / "specs", 1)
    out = tmp_path / "out"
    assert run_batch([p], RunOptions(out_dir=out)).exit_code == 0
    (out / "g000.run.json").unlink()
    os.mkfifo(out / "g000.run.json")
    r = cli("analyze", p, "-o", out, "--resume", "-q", timeout=30)
    assert r.returncode in (0, 1), r.stderr
    assert "Traceback" not in r.stderr


# -- 9 (part). never more workers than units ------------------------------------------------------------


def test_never_more_workers_than_units(tmp_path, monkeypatch):
    from graspcli.batch import executors

    started = []
    real = executors.PoolExecutor.__init__

    def spy(self, jobs, *a, **kw):
        started.append(jobs)
        real(self, jobs, *a, **kw)

    monkeypatch.setattr(executors.PoolExecutor, "__init__", spy)
    paths = good(tmp_path / "specs", 2)
    assert run_batch(paths, RunOptions(out_dir=tmp_path / "out", jobs=32)).exit_code == 0
    assert started and max(started) == 2


# -- 11. what can be checked before work starts -------------------------------------------------------


def _one_line(r, *needles) -> str:
    assert r.exit_code == 2, r.output
    assert "Traceback" not in r.output
    (line,) = r.output.strip().splitlines()
    for n in needles:
        assert n in line, line
    return line


def test_out_is_a_file_or_under_a_file(tmp_path):
    (p,) = good(tmp_path / "specs", 1)
    f = tmp_path / "plain"
    f.write_text("")
    _one_line(runner.invoke(app, ["analyze", p, "-o", str(f)]), str(f), "not a folder")
    _one_line(runner.invoke(app, ["analyze", p, "-o", str(f / "sub")]), str(f))


@pytest.mark.skipif(hasattr(os, "geteuid") and os.geteuid() == 0, reason="root writes into read-only folders")
def test_out_read_only(tmp_path):
    (p,) = good(tmp_path / "specs", 1)
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        _one_line(runner.invoke(app, ["analyze", p, "-o", str(ro)]), str(ro), "not writable")
    finally:
        ro.chmod(0o755)


def test_out_not_writable_by_probe(tmp_path, monkeypatch):
    """The writability probe itself (root passes the permission bits, so fake its failure)."""
    import tempfile

    (p,) = good(tmp_path / "specs", 1)
    out = tmp_path / "out"
    out.mkdir()
    real = tempfile.mkstemp

    def ro(*a, dir=None, **kw):
        if dir is not None and Path(dir) == out:
            raise PermissionError(errno.EACCES, os.strerror(errno.EACCES), str(dir))
        return real(*a, dir=dir, **kw)

    monkeypatch.setattr(tempfile, "mkstemp", ro)
    _one_line(runner.invoke(app, ["analyze", p, "-o", str(out)]), str(out), "not writable")


@pytest.mark.parametrize("extra,args,hint", [
    ("distributed", ["--engine", "dask"], 'pip install -e ".[dask]"'),
    ("matplotlib", ["--render"], 'pip install -e ".[render]"'),
])
def test_missing_extras_are_found_before_any_work(tmp_path, monkeypatch, extra, args, hint):
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == extra else real(name, *a))
    (p,) = good(tmp_path / "specs", 1)
    out = tmp_path / "out"
    _one_line(runner.invoke(app, ["analyze", p, "-o", str(out), *args]), hint)
    assert not out.exists() or not list(out.iterdir())


def test_unreachable_scheduler_is_one_line_within_seconds(tmp_path):
    pytest.importorskip("distributed")
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]  # closed when the block ends: nobody listens there
    (p,) = good(tmp_path / "specs", 1)
    t0 = time.perf_counter()
    r = runner.invoke(app, ["analyze", p, "-o", str(tmp_path / "out"), "--engine", "dask",
                            "--scheduler", f"tcp://127.0.0.1:{port}"])
    assert time.perf_counter() - t0 < 10
    _one_line(r, f"127.0.0.1:{port}", "scheduler")


# -- 19. --resume works for every --format ------------------------------------------------------------


@pytest.mark.parametrize("fmt", ["json", "csv", "both"])
def test_resume_reuses_for_every_format(tmp_path, fmt):
    paths = good(tmp_path / "specs", 3)
    out = tmp_path / "out"
    r = runner.invoke(app, ["analyze", *paths, "-o", str(out), "--format", fmt, "-q"])
    assert r.exit_code == 0, r.output
    before = (out / "summary.csv").read_bytes()
    r = runner.invoke(app, ["analyze", *paths, "-o", str(out), "--format", fmt, "--resume"])
    assert r.exit_code == 0, r.output
    assert r.output.count(": reused") == 3, r.output
    assert (out / "summary.csv").read_bytes() == before


def test_resume_recomputes_a_result_whose_profile_or_side_table_is_gone(tmp_path):
    # a removed NAME.profile.yaml or NAME.workspace.csv stayed removed: the spec was "reused"
    specs = [str(ROOT / "specs" / f) for f in ("parallel-jaw-box.yaml", "planar-four-cable.yaml", "mls-soft-box.yaml")]
    out = tmp_path / "out"
    assert cli("analyze", *specs, "-o", out, "-q").returncode == 0
    kept = {f: (out / f).read_bytes() for f in ("parallel-jaw-box.profile.yaml", "planar-four-cable.workspace.csv")}
    for f in kept:
        (out / f).unlink()
    r = cli("analyze", *specs, "-o", out, "--resume")
    assert r.returncode == 0, r.stderr
    assert r.stderr.count(": reused") == 1 and "mls-soft-box.yaml: reused" in r.stderr, r.stderr
    assert all((out / f).read_bytes() == text for f, text in kept.items())


@pytest.mark.parametrize("damage", ["empty", "cut", "edited"])
def test_resume_with_both_formats_recomputes_a_damaged_csv_report(tmp_path, damage):
    # --format both read the JSON report only: an emptied NAME.report.csv was "reused" and stayed empty
    spec = str(ROOT / "specs" / "mls-soft-box.yaml")
    out = tmp_path / "out"
    assert cli("analyze", spec, "-o", out, "--format", "both", "-q").returncode == 0
    csv_report = out / "mls-soft-box.report.csv"
    good_text = csv_report.read_text()
    csv_report.write_text({"empty": "", "cut": good_text[: len(good_text) // 2],
                           "edited": good_text.replace(",ok,", ",failed,", 1)}[damage])
    r = cli("analyze", spec, "-o", out, "--format", "both", "--resume")
    assert r.returncode == 0 and ": reused" not in r.stderr, r.stderr
    assert csv_report.read_text() == good_text


def test_outputs_a_run_no_longer_writes_are_removed(tmp_path):
    (p,) = good(tmp_path / "specs", 1)
    out = tmp_path / "out"
    assert run_batch([p], RunOptions(out_dir=out)).exit_code == 0
    rec = json.loads((out / "g000.run.json").read_text())
    assert sorted(rec["outputs"]) == ["g000.report.json", "g000.run.json"]
    # as if the last run had written a table that this one does not (a workspace scan since removed)
    (out / "g000.workspace.csv").write_text("x\n")
    rec["outputs"].append("g000.workspace.csv")
    (out / "g000.run.json").write_text(json.dumps(rec))
    (out / "g000.notes.csv").write_text("the user's\n")
    assert run_batch([p], RunOptions(out_dir=out, formats=("csv",))).exit_code == 0
    assert not (out / "g000.workspace.csv").exists()
    assert (out / "g000.notes.csv").exists()
    # the JSON report of the --format json run goes too: it would pass for this --format csv run's
    assert not (out / "g000.report.json").exists() and (out / "g000.report.csv").exists()


def test_outcomes_hold_no_rows_once_they_are_in_the_summary(tmp_path):
    """Memory is bounded by the work in flight: a streamed outcome drops its summary rows."""
    paths = good(tmp_path / "specs", 3)
    res = run_batch(paths, RunOptions(out_dir=tmp_path / "out"))
    assert res.exit_code == 0 and all(o.rows == () for o in res.outcomes)
    assert len(summary(tmp_path / "out")) == 3


def test_validate_a_spec_that_cannot_be_loaded_is_exit_2_one_line(tmp_path):
    p = hostile(tmp_path / "specs")[0]
    r = cli("validate", p)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    (line,) = [ln for ln in r.stderr.splitlines() if ln.startswith(p)]
    assert "cannot load the spec" in line or "mass" in line


def test_a_summary_that_cannot_even_be_created_is_one_line(tmp_path, monkeypatch):
    import tempfile

    real = tempfile.mkstemp

    def full(*a, prefix=None, **kw):
        if prefix and prefix.startswith("summary.csv"):
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real(*a, prefix=prefix, **kw)

    monkeypatch.setattr(tempfile, "mkstemp", full)
    paths = good(tmp_path / "specs", 2)
    out = tmp_path / "out"
    r = runner.invoke(app, ["analyze", *paths, "-o", str(out), "-q"])
    assert r.exit_code == 1 and "Traceback" not in r.output
    (line,) = r.output.strip().splitlines()
    assert "summary.csv" in line and "No space left" in line
    assert len(list(out.glob("*.report.json"))) == 2


def test_atomic_writes_to_the_longest_file_names(tmp_path):
    from graspcli.report import write_atomic

    target = tmp_path / ("n" * 250 + ".json")  # 255 bytes: its temporary name must be cut, not fail
    write_atomic(target, "{}\n")
    assert target.read_text() == "{}\n" and [p.name for p in tmp_path.iterdir()] == [target.name]


# -- 20. file names that are not UTF-8 --------------------------------------------------------------------


@pytest.mark.parametrize("jobs", ["1", "2"])
@pytest.mark.parametrize("named", [True, False])
def test_a_file_name_that_is_not_utf8_costs_no_result(tmp_path, jobs, named):
    """A spec file named with byte 0xff (a Latin-1 name on a UTF-8 system) used to end the run in a traceback
    while writing its report, and the batch lost summary.csv; its path is now written with JSON's escape."""
    folder = tmp_path / "specs"
    (neighbour,) = good(folder, 1)
    odd = os.fsdecode(os.fsencode(str(folder)) + b"/z\xffname.yaml")
    body = SPEC.format(name="odd", mass="0.3")
    Path(odd).write_text(body if named else body.replace("name: odd\n", ""))
    out = tmp_path / "out"
    r = runner.invoke(app, ["analyze", str(folder), "-o", str(out), "--jobs", jobs, "--format", "both"])
    assert r.exit_code == 0, r.output
    name = "odd" if named else "z\udcffname"
    report = json.loads((out / f"{name}.report.json").read_text(encoding="utf-8"))
    assert report["status"] == "ok" and report["spec"] == odd and os.path.exists(report["spec"])
    assert b'"spec": "' + os.fsencode(str(folder)) + b'/z\\udcffname.yaml"' in (out / f"{name}.report.json").read_bytes()
    rows = summary(out)
    assert [row["spec"] for row in rows] == [neighbour, odd.replace("\udcff", "\\udcff")]
    (out / f"{name}.report.csv").read_text(encoding="utf-8")  # every output is UTF-8 text
    r = runner.invoke(app, ["analyze", str(folder), "-o", str(out), "--jobs", jobs, "--format", "both", "--resume"])
    assert r.exit_code == 0 and r.output.count(": reused") == 2, r.output


# -- 21. a report name belongs to the first spec that loads -------------------------------------------


@pytest.mark.parametrize("jobs", [1, 2])
def test_an_invalid_spec_does_not_keep_its_report_name_from_a_valid_one(tmp_path, jobs):
    # both came out invalid: the valid spec was refused for a name only the invalid one claimed
    folder = tmp_path / "specs"
    a = spec(folder, "shared", "0.2", file="a.yaml")
    b = spec(folder, "shared", "0.3", file="b.yaml")
    out = tmp_path / "out"
    first = run_batch([a, b], RunOptions(out_dir=out, jobs=jobs))
    assert [o.state for o in first.outcomes] == ["ok", "invalid"]
    assert "already used by" in first.outcomes[1].lines[0]
    Path(a).write_text(Path(a).read_text().replace("mass: 0.2", "mass: -1"))
    res = run_batch([a, b], RunOptions(out_dir=out, jobs=jobs))
    assert [o.state for o in res.outcomes] == ["invalid", "ok"], [o.lines for o in res.outcomes]
    assert res.outcomes[0].lines == (f"{a}: object.mass: expected a positive number, got -1",)
    report = json.loads((out / "shared.report.json").read_text())
    assert report["spec"] == b and report["mass"] == 0.3  # b's report, not removed as a's stale one
    assert json.loads((out / "shared.run.json").read_text())["spec"] == b
    assert [(row["spec"], row["status"]) for row in summary(out)] == [(b, "ok")]
