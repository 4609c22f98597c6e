"""Shared fixtures and builders for the test suite."""
from __future__ import annotations

import fcntl
import json
import os
import pickle
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from graspcli.contact import Contact
from graspcli.wrench import WrenchSystem

ROOT = Path(__file__).resolve().parent.parent
DATA = Path(__file__).resolve().parent / "data"
SPECS = ROOT / "specs"


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    """A uniformly random proper rotation (QR of a Gaussian matrix)."""
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q @ np.diag(np.sign(np.diag(r)))
    if np.linalg.det(q) < 0:
        q[:, 0] = -q[:, 0]
    return q


def sphere_grasp(rng: np.random.Generator, k: int, model: str = "point", mu: float = 0.5,
                 mu_torsion: float = 0.01, radius: float = 0.05, mass: float = 0.3) -> WrenchSystem:
    """k contacts on a sphere, normals inward, under gravity."""
    pts = rng.normal(size=(k, 3))
    pts /= np.linalg.norm(pts, axis=1, keepdims=True)
    contacts = tuple(Contact(radius * p, -p, model, mu, mu_torsion) for p in pts)
    w = np.array([0.0, 0.0, -9.81 * mass, 0.0, 0.0, 0.0])
    return WrenchSystem(contacts, w, np.zeros(3), radius)


def full_rank_grasps(rng: np.random.Generator, model: str, k: int, count: int, planar: bool = False) -> list[WrenchSystem]:
    """``count`` random full-rank grasps of k contacts, some force closure and some not (random normals, μ ∈ [0.2, 0.9])."""
    from graspcli.closure.force_closure import grasp_rank

    d = 2 if planar else 3
    out = []
    while len(out) < count:
        p = rng.normal(size=(k, d))
        n = -p + 0.6 * rng.normal(size=(k, d))
        mt = rng.uniform(0.005, 0.03) if model == "soft" else 0.0
        cs = tuple(Contact(a, b, model, rng.uniform(0.2, 0.9), mt) for a, b in zip(p, n))
        s = WrenchSystem(cs, np.zeros(3 if planar else 6), np.zeros(d), rng.uniform(0.5, 2.0))
        if grasp_rank(s)[0] == s.p:
            out.append(s)
    return out


def box_contacts(model: str = "point", mu: float = 0.3, **kw) -> tuple[Contact, ...]:
    """The four contacts of the reference case r-cube4-point."""
    return (
        Contact([0.03, 0.0, 0.01], [-1, 0, 0], model, mu, **kw),
        Contact([-0.03, 0.0, 0.01], [1, 0, 0], model, mu, **kw),
        Contact([0.0, 0.03, -0.01], [0, -1, 0], model, mu, **kw),
        Contact([0.0, -0.03, -0.01], [0, 1, 0], model, mu, **kw),
    )


#: A small two-soft-finger grasp spec (fields ``name``, ``mass``) for the shard and merge tests.
SHARD_SPEC = """name: {name}
object: {{shape: {{box: [0.1, 0.1, 0.1]}}, mass: {mass}}}
contacts:
  - {{position: [0, -0.05, 0], normal: [0, 1, 0], model: soft, mu: 0.5, mu_torsion: 0.01}}
  - {{position: [0, 0.05, 0], normal: [0, -1, 0], model: soft, mu: 0.5, mu_torsion: 0.01}}
analysis: {{quality: [min_singular]}}
forces: {{objective: min_norm}}
"""


def shard_specs(folder: Path, n: int) -> list[str]:
    """``n`` specs ``s0`` … of :data:`SHARD_SPEC` (masses 0.1, 0.2, … kg) written into ``folder``, their paths."""
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for i in range(n):
        p = folder / f"s{i}.yaml"
        p.write_text(SHARD_SPEC.format(name=f"s{i}", mass=0.1 * (i + 1)))
        paths.append(str(p))
    return paths


def load_report(path: Path) -> dict:
    """Parse a report strictly: NaN/Infinity are errors."""
    def bad(c):
        raise ValueError(f"non-strict JSON constant {c}")

    return json.loads(Path(path).read_text(), parse_constant=bad)


def normalise(obj, digits: int = 9):
    """Floats to ``digits`` significant digits, |x| < 1e-9 as 0: what a snapshot pins is what means something."""
    if isinstance(obj, dict):
        return {k: normalise(v, digits) for k, v in obj.items()}
    if isinstance(obj, list):
        return [normalise(v, digits) for v in obj]
    if isinstance(obj, float):
        return 0.0 if abs(obj) < 1e-9 else float(f"{obj:.{digits}g}")
    return obj


def _kernel_cache_is_cold() -> bool:
    """Some module of graspcli that compiles numba kernels has no current entry in its on-disk cache.

    The in-tree cache (``__pycache__/*.nbi`` beside each module) is what a
    fresh clone lacks; an index stamped with another family stamp
    (:mod:`graspcli.kernel_cache`: a kernel source changed since) is as
    good as none. A cache moved elsewhere (NUMBA_CACHE_DIR) is left to the
    tests themselves.
    """
    if os.environ.get("NUMBA_CACHE_DIR"):
        return False
    from graspcli.kernel_cache import KERNEL_SOURCES, family_stamp

    stamp = family_stamp()
    for rel in KERNEL_SOURCES:
        path = ROOT / "graspcli" / rel
        if "cache=True" not in path.read_text(encoding="utf-8"):
            continue
        if not any(_index_stamp(index) == stamp for index in (path.parent / "__pycache__").glob(f"{path.stem}.*.nbi")):
            return True
    return False


def _index_stamp(index: Path) -> str | None:
    """The family stamp a numba cache index was written with (None: unreadable, another numba, or none)."""
    import numba

    try:
        with index.open("rb") as f:
            if pickle.load(f) != numba.__version__:
                return None
            stamp, _ = pickle.loads(f.read())
    except Exception:  # a torn or foreign file is a stale one
        return None
    return stamp[1] if isinstance(stamp, tuple) and len(stamp) == 2 else None


def pytest_configure(config):
    """On a cold kernel cache, compile the kernels once before any worker starts.

    Otherwise every xdist worker, and every CLI child process a test starts
    before the cache is written, compiles the same kernels for itself (a
    fresh clone spent minutes of its run that way). ``graspcli warmup``'s own
    workload does it; a warm cache costs nothing here.
    ``GRASPCLI_TEST_WARMUP=0`` turns it off.
    """
    if hasattr(config, "workerinput") or os.environ.get("GRASPCLI_TEST_WARMUP") == "0":
        return
    if config.option.collectonly or not _kernel_cache_is_cold():
        return
    from graspcli.batch.warmup import warm

    t0 = time.perf_counter()
    # two cores: a second process compiles the LMI methods' kernels while this one compiles the rest
    result = warm(processes=2)
    print(f"\ncompiled {len(result.compiled)} kernels here and the LMI ones in a second process, ahead of the "
          f"tests, in {time.perf_counter() - t0:.0f} s", file=sys.stderr)


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20261212)


@pytest.fixture
def snapshot(snapshot):
    """syrupy's snapshot, matched number by number to what the numbers mean (tests/snapshot_compare.py)."""
    from snapshot_compare import TolerantAmberExtension

    return snapshot.use_extension(TolerantAmberExtension)


def light_shipped_specs() -> list[Path]:
    """The top-level shipped specs without the workspace-criteria scans.

    A criteria scan (wrench-feasible, closure and interference workspaces over
    hundreds of poses and orientations) costs seconds where every other spec
    costs milliseconds; the tests of batch mechanics (pools, shards, merges)
    run this lighter set, and the scans keep their own tests (including the
    identity of their reports whatever ``--jobs``, over every shipped spec).
    """
    import yaml

    return [p for p in sorted(SPECS.glob("*.yaml"))
            if "criteria" not in (yaml.safe_load(p.read_text()).get("workspace") or {})]


#: The commands whose outputs over every shipped spec several tests read (:func:`shipped_outputs`).
SHIPPED_RUNS = {
    "analyze": "*.yaml",
    "optimize": "*.yaml",
    "kinematics": "kinematics/*.yaml",
}


def _shared_root(tmp_path_factory) -> Path:
    """A folder every xdist worker of this session sees (the workers' base temp folders share a parent)."""
    base = tmp_path_factory.getbasetemp()
    return base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base


@pytest.fixture(scope="session")
def shipped_outputs(tmp_path_factory):
    """``get(command)``: the output folder of ``graspcli COMMAND specs/... -o DIR -q`` over the shipped specs.

    Each command runs once per test session, whichever worker asks first
    (the others wait on a lock and read the same folder), from the
    project's root with the spec paths relative to it, as the README runs
    them. Readers must not write into the folder.
    """
    from typer.testing import CliRunner

    from graspcli.cli.app import app

    root = _shared_root(tmp_path_factory)

    def get(command: str) -> Path:
        out = root / f"shipped-{command}"
        with open(root / f"shipped-{command}.lock", "w") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)
            if not (out / ".complete").exists():
                specs = sorted(str(p.relative_to(ROOT)) for p in SPECS.glob(SHIPPED_RUNS[command]))
                cwd = os.getcwd()
                os.chdir(ROOT)
                try:
                    r = CliRunner().invoke(app, [command, *specs, "-o", str(out), "-q"])
                finally:
                    os.chdir(cwd)
                assert r.exit_code == 0, r.output
                (out / ".complete").touch()
        return out

    return get
