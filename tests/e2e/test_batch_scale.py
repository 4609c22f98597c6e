"""Batch at scale: determinism across executors and shards, merge, resume, kill-and-resume, Dask."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from graspcli.batch import RunOptions, run_batch
from graspcli.batch.executors import Window
from graspcli.batch.units import Shard, chunk_ranges, parse_shard

from conftest import SPECS, light_shipped_specs

TEMPLATE = """name: {name}
object: {{shape: {{box: [0.1, 0.1, 0.1]}}, mass: {mass}}}
contacts:
  - {{position: [0, -0.05, 0], normal: [0, 1, 0], model: soft, mu: {mu}, mu_torsion: 0.01}}
  - {{position: [0, 0.05, 0], normal: [0, -1, 0], model: soft, mu: {mu}, mu_torsion: 0.01}}
analysis: {{quality: [epsilon_l1, min_singular]}}
forces: {{objective: min_norm}}
"""


def make_batch(folder: Path, n: int) -> list[str]:
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for i in range(n):
        p = folder / f"g{i:03d}.yaml"
        p.write_text(TEMPLATE.format(name=f"g{i:03d}", mass=0.1 + 0.01 * i, mu=0.3 + 0.005 * i))
        paths.append(str(p))
    return paths


def outputs(folder: Path) -> dict[str, bytes]:
    """Every deterministic output file (run records hold timings, so they are left out)."""
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())
            if p.is_file() and not p.name.endswith(".run.json") and not p.name.startswith(".")}


def cli(*args, **kw):
    return subprocess.run([sys.executable, "-m", "graspcli", *map(str, args)], capture_output=True, text=True, **kw)


@pytest.fixture(scope="module")
def batch(tmp_path_factory):
    d = tmp_path_factory.mktemp("batch")
    paths = make_batch(d / "specs", 12) + [str(p) for p in light_shipped_specs()]
    ref = d / "serial"
    res = run_batch(paths, RunOptions(out_dir=ref))
    assert res.exit_code == 0
    return paths, ref, d


def test_process_pool_matches_serial(batch):
    paths, ref, d = batch
    out = d / "pool"
    assert run_batch(paths, RunOptions(out_dir=out, jobs=2, window=3)).exit_code == 0
    assert outputs(out) == outputs(ref)


def test_shards_then_merge_match_one_run(batch):
    paths, ref, d = batch
    for i in (1, 2, 3):
        r = cli("analyze", *paths, "-o", d / f"shard{i}", "--shard", f"{i}/3", "-q")
        assert r.returncode == 0, r.stderr
    r = cli("merge", d / "shard1", d / "shard2", d / "shard3", "-o", d / "merged", "-q")
    assert r.returncode == 0, r.stderr
    assert (d / "merged" / "summary.csv").read_bytes() == (ref / "summary.csv").read_bytes()
    for i in (1, 2, 3):
        for name, data in outputs(d / f"shard{i}").items():
            if name.endswith(".report.json"):
                assert data == outputs(ref)[name]
    # each spec ran in exactly one shard
    reports = [n for i in (1, 2, 3) for n in outputs(d / f"shard{i}") if n.endswith(".report.json")]
    assert sorted(reports) == sorted(n for n in outputs(ref) if n.endswith(".report.json"))


def test_merge_detects_missing_and_duplicated_shards(batch, tmp_path):
    paths = batch[0][:12]  # the generated specs: what is checked is the shards' bookkeeping, not the specs
    for i in (1, 2):
        assert cli("analyze", *paths, "-o", tmp_path / "a", "--shard", f"{i}/3", "-q").returncode == 0
    r = cli("merge", tmp_path / "a", "-o", tmp_path / "m")
    assert r.returncode == 2 and "shard 3/3 is missing" in r.stderr
    assert not (tmp_path / "m" / "summary.csv").exists()
    assert cli("analyze", *paths, "-o", tmp_path / "b", "--shard", "2/3", "-q").returncode == 0
    r = cli("merge", tmp_path / "a", tmp_path / "b", "-o", tmp_path / "m")
    assert r.returncode == 2 and "shard 2/3 also in" in r.stderr
    assert cli("analyze", *paths[:-1], "-o", tmp_path / "c", "--shard", "3/3", "-q").returncode == 0
    r = cli("merge", tmp_path / "a", tmp_path / "c", "-o", tmp_path / "m")
    assert r.returncode == 2 and "different batches" in r.stderr


def test_shard_parsing():
    assert parse_shard("2/8") == Shard(2, 8)
    for bad in ("0/3", "4/3", "3", "a/b", ""):
        with pytest.raises(ValueError):
            parse_shard(bad)
    owned = [[Shard(i, 3).owns(k) for i in (1, 2, 3)] for k in range(10)]
    assert all(sum(row) == 1 for row in owned)
    r = cli("analyze", str(SPECS / "mls-soft-box.yaml"), "--shard", "5/2")
    assert r.returncode == 2 and "--shard" in r.stderr


def test_resume_reuses_only_what_is_unchanged(tmp_path):
    paths = make_batch(tmp_path / "specs", 4)
    out = tmp_path / "out"
    assert run_batch(paths, RunOptions(out_dir=out)).exit_code == 0
    before = outputs(out)
    res = run_batch(paths, RunOptions(out_dir=out, resume=True))
    assert [o.reused for o in res.outcomes] == [True] * 4
    assert outputs(out) == before
    # an edited spec is recomputed, the others are not
    Path(paths[1]).write_text(Path(paths[1]).read_text().replace("min_norm", "min_normal_sum"))
    res = run_batch(paths, RunOptions(out_dir=out, resume=True))
    assert [o.reused for o in res.outcomes] == [True, False, True, True]
    # other options that change the output are not reused
    res = run_batch(paths, RunOptions(out_dir=out, resume=True, seed=7))
    assert not any(o.reused for o in res.outcomes)
    res = run_batch(paths, RunOptions(out_dir=out, resume=True, command="optimize"))
    assert not any(o.reused for o in res.outcomes)


def test_resume_recomputes_when_a_named_mesh_changes(tmp_path):
    mesh = tmp_path / "box.stl"
    mesh.write_bytes((SPECS.parent / "meshes" / "box-100x60x40mm.stl").read_bytes())
    spec = tmp_path / "m.yaml"
    spec.write_text((SPECS / "mesh-box-frictionless.yaml").read_text().replace("../meshes/box-100x60x40mm.stl", "box.stl"))
    out = tmp_path / "out"
    assert run_batch([str(spec)], RunOptions(out_dir=out)).exit_code == 0
    assert run_batch([str(spec)], RunOptions(out_dir=out, resume=True)).outcomes[0].reused
    mesh.write_bytes(mesh.read_bytes() + b"\n")  # same geometry, different bytes: not the same input
    assert not run_batch([str(spec)], RunOptions(out_dir=out, resume=True)).outcomes[0].reused


def test_kill_and_resume_completes_exactly_the_rest(tmp_path):
    paths = make_batch(tmp_path / "specs", 80)
    ref = tmp_path / "ref"
    assert cli("analyze", *paths, "-o", ref, "-q").returncode == 0
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "graspcli", "analyze", *paths, "-o", str(out), "-q"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 60
    while time.time() < deadline and len(list(out.glob("*.report.json"))) < 10:
        time.sleep(0.01)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    done = list(out.glob("*.report.json"))
    assert 10 <= len(done) < 80, "the batch was not killed mid-way"
    for f in done:  # no visible file is ever truncated
        json.loads(f.read_text())
    assert not (out / "summary.csv").exists()
    r = cli("analyze", *paths, "-o", out, "--resume")
    assert r.returncode == 0, r.stderr
    reused = r.stderr.count(": reused ->")
    assert len(done) - 1 <= reused <= len(done)  # at most the one whose run record was not yet written is redone
    assert r.stderr.count(": ok ->") == 80 - reused
    assert outputs(out) == outputs(ref)


def test_summary_is_streamed_in_batch_order(tmp_path):
    paths = make_batch(tmp_path / "specs", 5)
    out = tmp_path / "out"
    seen = []

    def watch(o):
        (partial,) = out.glob("summary.csv.*.partial")  # a unique temporary name per run
        seen.append(partial.read_text().count("\n") - 1)

    run_batch(paths, RunOptions(out_dir=out), on_outcome=watch)
    assert seen == [0, 1, 2, 3, 4]  # rows land as units finish (after the callback)
    assert (out / "summary.csv").read_text().count("\n") == 6
    assert not list(out.glob("summary.csv*.partial"))


def test_sliding_window_bounds_work_in_flight():
    w = Window(20, in_flight=3, window=5)
    started = []
    for pos in range(20):
        if not w.may_start(pos):
            break
        w.started()
        started.append(pos)
    assert started == [0, 1, 2]  # in-flight limit
    for pos in (1, 2):
        w.task_done()
        w.unit_done(pos)
    # the oldest (0) still runs: nothing beyond position 4 may start
    assert [p for p in range(3, 8) if w.may_start(p)] == [3, 4]
    w.task_done()
    w.unit_done(0)
    assert w.base == 3 and w.may_start(7) and not w.may_start(8)


def test_chunk_ranges():
    assert chunk_ranges(2500, 1000) == [(0, 1000), (1000, 2000), (2000, 2500)]
    assert chunk_ranges(1000, 1000) == [(0, 1000)]


@pytest.fixture(scope="module")
def local_cluster():
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                       dashboard_address=None, silence_logs=40)
    client = distributed.Client(cluster)
    yield client
    client.close()
    cluster.close()


def test_dask_local_cluster_matches_serial(batch, local_cluster):
    paths, ref, d = batch
    out = d / "dask"
    res = run_batch(paths, RunOptions(out_dir=out, engine="dask", window=4), client=local_cluster)
    assert res.exit_code == 0
    assert outputs(out) == outputs(ref)


def test_dask_scheduler_address_from_the_cli(batch, local_cluster, tmp_path):
    paths, ref, _ = batch
    addr = local_cluster.scheduler.address
    assert addr.startswith("tcp://127.0.0.1:")
    r = cli("analyze", *paths[:5], "-o", tmp_path, "--engine", "dask", "--scheduler", addr, "-q")
    assert r.returncode == 0, r.stderr
    for name, data in outputs(tmp_path).items():
        if name.endswith(".report.json"):
            assert data == outputs(ref)[name]


def test_a_failing_unit_on_dask_is_reported_and_the_rest_complete(tmp_path, monkeypatch):
    distributed = pytest.importorskip("distributed")
    import graspcli.systems.grasp as grasp

    paths = make_batch(tmp_path / "specs", 6)
    real = grasp.analyze_jobs

    def flaky(jobs, **kw):
        # a stack holding g002 raises; its unit's specs are rerun one by one
        if any(job.spec.name == "g002" for job in jobs):
            raise RuntimeError("simulated failure in a worker")
        return real(jobs, **kw)

    monkeypatch.setattr(grasp, "analyze_jobs", flaky)
    # threads, not processes, so that the patched function is the one the workers run
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False, dashboard_address="127.0.0.1:0",
                                  silence_logs=40) as cluster, distributed.Client(cluster) as client:
        res = run_batch(paths, RunOptions(out_dir=tmp_path / "out", engine="dask"), client=client)
    states = [o.state for o in res.outcomes]
    assert states == ["ok", "ok", "failed", "ok", "ok", "ok"]
    assert res.exit_code == 1
    assert "simulated failure" in res.outcomes[2].lines[-1]
    assert json.loads((tmp_path / "out" / "g002.report.json").read_text())["status"] == "failed"


def test_progress_bar_renders(capsys, tmp_path):
    from graspcli.batch.progress import progress_for

    with progress_for(3, "graspcli analyze", quiet=False, enabled=True) as p:
        p.line("specs/x.yaml: warning: something")
        for s in ("ok", "failed", "ok"):
            p.advance(s)
    err = capsys.readouterr().err
    assert "3/3" in err and "1 failed" in err and "warning" in err


SAMPLED = [str(SPECS / "sampling" / f) for f in ("box-antipodal.yaml", "cylinder-antipodal.yaml", "polyhedron-surface.yaml")]


@pytest.fixture(scope="module")
def sampled_ref(tmp_path_factory):
    out = tmp_path_factory.mktemp("sampled-ref")
    assert run_batch(SAMPLED, RunOptions(out_dir=out, chunk_candidates=0)).exit_code == 0
    return out


@pytest.mark.parametrize("jobs,chunk", [(1, 37), (2, 37), (2, None)])
def test_candidate_chunks_give_the_unsplit_reports(sampled_ref, tmp_path, jobs, chunk):
    out = tmp_path / "out"
    res = run_batch(SAMPLED, RunOptions(out_dir=out, jobs=jobs, chunk_candidates=chunk))
    assert res.exit_code == 0
    assert outputs(out) == outputs(sampled_ref)


def test_candidate_chunks_on_dask(sampled_ref, tmp_path, local_cluster):
    out = tmp_path / "out"
    res = run_batch(SAMPLED, RunOptions(out_dir=out, engine="dask", chunk_candidates=64), client=local_cluster)
    assert res.exit_code == 0
    assert outputs(out) == outputs(sampled_ref)


def test_an_invalid_chunked_spec_is_one_invalid_outcome(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(Path(SAMPLED[0]).read_text().replace("mass: 0.5", "mass: -0.5"))
    res = run_batch([str(bad), SAMPLED[1]], RunOptions(out_dir=tmp_path / "out", chunk_candidates=50))
    assert [o.state for o in res.outcomes] == ["invalid", "ok"]
    assert res.outcomes[0].lines == (f"{bad}: object.mass: expected a positive number, got -0.5",)
    assert not (tmp_path / "out" / "box-antipodal.report.json").exists()


def test_a_quiet_dask_run_says_nothing_when_another_cluster_holds_the_http_port(batch, tmp_path):
    """Two runs at once: the scheduler's HTTP server took 8787 by default and warned on stderr when it was taken."""
    import socket

    paths, ref, _ = batch
    holder = socket.socket()
    try:
        holder.bind(("127.0.0.1", 8787))
        holder.listen()
    except OSError:  # another process holds it already: the same condition
        pass
    try:
        r = cli("analyze", *paths[:3], "-o", tmp_path, "--engine", "dask", "-j", "1", "-q")
    finally:
        holder.close()
    assert r.returncode == 0, r.stderr
    assert r.stderr == ""
    for name, data in outputs(tmp_path).items():
        if name.endswith(".report.json"):
            assert data == outputs(ref)[name]
