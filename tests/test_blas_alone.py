"""SciPy's BLAS loaded alone for the command line's kernels: the same module, the same numbers, no side effects.

Each case runs in a fresh interpreter, since whether ``scipy.linalg`` was
imported before is the whole question.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CUBE = ROOT / "specs" / "cube-four-point.yaml"


def _run(code: str, *args: str, cwd: Path) -> dict:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    r = subprocess.run([sys.executable, "-c", code, *args], cwd=cwd, env=env, capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_scipy_linalg_imported_afterwards_works_on_the_same_module(tmp_path):
    got = _run("""
import json, sys
import numpy as np
from graspcli import blas_alone
blas_alone.install()
import numba  # the hook loads the module alone here
alone = sys.modules.get(blas_alone.MODULE)
before = "scipy.linalg" in sys.modules

@numba.njit
def dot(a, b):
    return a @ b  # lowered to BLAS ddot through the module's function pointers

value = dot(np.arange(3.0), np.arange(3.0) + 1.0)
import scipy.linalg, scipy.spatial
from scipy.linalg import cython_blas
q, r = scipy.linalg.qr(np.eye(3) + 1.0)
hull = scipy.spatial.ConvexHull(np.array([[0.0, 0], [1, 0], [0, 1], [1, 1]]))
print(json.dumps({"alone": alone is not None, "before": before, "same": cython_blas is alone, "dot": value,
                  "qr": float(abs(q @ r - (np.eye(3) + 1.0)).max()), "hull": int(len(hull.vertices))}))
""", cwd=tmp_path)
    assert got == {"alone": True, "before": False, "same": True, "dot": 8.0, "qr": got["qr"], "hull": 4}
    assert got["qr"] < 1e-14


def test_nothing_is_loaded_when_scipy_linalg_is_there_or_the_file_is_not():
    got = _run("""
import importlib.util, json, sys
from graspcli import blas_alone
real = importlib.util.find_spec
importlib.util.find_spec = lambda name, *a: None if name == "scipy" else real(name, *a)
missing = blas_alone.load(), blas_alone.MODULE in sys.modules
importlib.util.find_spec = real
import scipy.linalg
module = sys.modules[blas_alone.MODULE]
again = blas_alone.load(), sys.modules[blas_alone.MODULE] is module
print(json.dumps({"missing": missing, "again": again}))
""", cwd=ROOT)
    assert got == {"missing": [False, False], "again": [False, True]}


def test_python_users_keep_scipys_own_import(tmp_path):
    # only the command line's entry point installs the hook: a library import of graspcli changes nothing
    got = _run("""
import json, sys
import graspcli
report = graspcli.analyze(sys.argv[1])
kernels = "numba" in sys.modules or any(m.startswith("graspcli_kernels_") for m in sys.modules)  # JIT or ahead
print(json.dumps({"kernels": kernels, "linalg": "scipy.linalg" in sys.modules,
                  "epsilon": "epsilon_l1" in json.dumps(dict(report))}))
""", str(CUBE), cwd=tmp_path)
    assert got == {"kernels": True, "linalg": True, "epsilon": True}


def test_the_command_lines_report_is_the_same_as_with_scipys_import(tmp_path):
    probe = """
import json, os, sys
spec, out, how = sys.argv[1:]
sys.argv = ["graspcli", "analyze", "-q", spec, "-o", out]
if how == "ordinary":
    import scipy.linalg  # numba then finds the package imported, as without the hook
from graspcli.cli.app import main
try:
    main()
except SystemExit as exc:
    assert exc.code in (0, None), exc.code
print(json.dumps({"linalg": "scipy.linalg" in sys.modules}))
"""
    got = {}
    for how in ("alone", "ordinary"):
        out = tmp_path / how
        flags = _run(probe, str(CUBE), str(out), how, cwd=tmp_path)
        got[how] = flags["linalg"], (out / "cube-four-point.report.json").read_bytes()
    assert got["alone"][0] is False and got["ordinary"][0] is True
    assert got["alone"][1] == got["ordinary"][1]
    assert b'"epsilon_l1"' in got["alone"][1]  # the hull kernel, which calls BLAS, ran
