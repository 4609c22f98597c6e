"""What each command imports: only what its specs need (issue 16, start-up at the floor).

Each case runs the command in a fresh interpreter and lists the modules it
ended with; the assertions are about which packages are loaded, not how
long loading takes.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
CUBE = ROOT / "specs" / "cube-four-point.yaml"

# runs the CLI in-process, then prints the loaded top-level module names (and graspcli's own) as JSON
_PROBE = """
import json, sys
sys.argv = ["graspcli", *json.loads(sys.argv[1])]
from graspcli.cli.app import main
code = 0
try:
    main()
except SystemExit as exc:
    code = exc.code
print(json.dumps({"code": code, "modules": sorted(sys.modules)}), file=sys.__stderr__)
"""

NUMERICAL_EXTRAS = ("scipy", "numba", "llvmlite", "trimesh", "matplotlib", "dask", "fcl", "clarabel")
CORE = ("graspcli.forces", "graspcli.quality", "graspcli.closure", "graspcli.wrench", "graspcli.conic",
        "graspcli.systems.contacts", "graspcli.sampling")


def _modules(args: list[str], cwd: Path) -> set[str]:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    r = subprocess.run([sys.executable, "-c", _PROBE, json.dumps(args)], cwd=cwd, env=env,
                       capture_output=True, text=True, timeout=600)
    line = r.stderr.strip().splitlines()[-1]
    out = json.loads(line)
    assert out["code"] in (0, None), r.stderr
    return set(out["modules"])


def _loaded(modules: set[str], packages: tuple[str, ...]) -> list[str]:
    return sorted(p for p in packages if p in modules)


def test_validate_of_a_primitive_grasp_loads_no_numerical_core(tmp_path):
    mods = _modules(["validate", "-q", str(CUBE)], tmp_path)
    assert "graspcli.spec.grasp" in mods  # it did validate
    assert _loaded(mods, NUMERICAL_EXTRAS) == []
    assert _loaded(mods, CORE) == []


def test_validate_does_not_import_pydantics_plugin_scan(tmp_path):
    # plugins are off in the command line: pydantic's loader, importlib.metadata and email would be unused imports
    mods = _modules(["validate", "-q", str(CUBE)], tmp_path)
    assert "pydantic.main" in mods  # it built a validator
    assert _loaded(mods, ("importlib.metadata", "email")) == []


def test_help_loads_neither_numpy_nor_the_spec_models(tmp_path):
    mods = _modules(["--help"], tmp_path)
    assert _loaded(mods, ("numpy", "pydantic.main", "graspcli.spec.grasp", "graspcli.report.tables")) == []


def test_analyze_of_a_primitive_grasp_loads_no_mesh_picture_or_sampling_libraries(tmp_path):
    mods = _modules(["analyze", "-q", str(CUBE), "-o", str(tmp_path / "out")], tmp_path)
    assert "graspcli.quality" in mods  # it did analyze
    assert _loaded(mods, ("trimesh", "matplotlib", "dask", "fcl", "graspcli.sampling")) == []


def test_analyze_of_a_primitive_grasp_loads_scipys_blas_but_not_scipy_linalg(tmp_path):
    # numba's BLAS check, and the ahead-of-time module's first BLAS call, import scipy.linalg.cython_blas, which
    # would run scipy.linalg's whole package
    mods = _modules(["analyze", "-q", str(CUBE), "-o", str(tmp_path / "out")], tmp_path)
    ran = "numba" in mods or any(m.startswith("graspcli_kernels_") for m in mods)  # numba, or ahead-of-time code
    assert ran and "scipy.linalg.cython_blas" in mods  # the kernels ran, on SciPy's BLAS
    assert _loaded(mods, ("scipy.linalg", "scipy.linalg._basic", "numpy.f2py", "scipy._lib.array_api_compat")) == []


def test_the_run_tables_module_does_not_load_the_quality_package():
    code = ("import sys, graspcli.report.tables as t; a = 'graspcli.quality' in sys.modules; "
            "n = len(t.TABLES); print(a, n > 0, 'graspcli.quality' in sys.modules)")
    r = subprocess.run([sys.executable, "-c", code], env={**os.environ, "PYTHONPATH": str(ROOT)},
                       capture_output=True, text=True, timeout=300, check=True)
    assert r.stdout.split() == ["False", "True", "True"]  # loaded when a table's columns are asked for


@pytest.mark.parametrize("spec", ["quadruped-stand.yaml", "planar-four-cable.yaml"])
def test_validate_of_other_systems_loads_no_numerical_extras(tmp_path, spec):
    path = ROOT / "specs" / spec
    if not path.exists():
        pytest.skip(f"no shipped spec {spec}")
    mods = _modules(["validate", "-q", str(path)], tmp_path)
    assert _loaded(mods, NUMERICAL_EXTRAS + ("graspcli.forces", "graspcli.quality")) == []


HAND_MODELS = ("graspcli.spec.hand", "graspcli.hands.model", "graspcli.hands.chain", "graspcli.hands.bodies")


def test_validate_of_a_grasp_without_a_hand_builds_no_hand_models(tmp_path):
    mods = _modules(["validate", "-q", str(CUBE)], tmp_path)
    assert "graspcli.spec.hand_refs" in mods  # the grasp side of the hand keys was checked
    assert _loaded(mods, HAND_MODELS) == []


def test_validate_of_a_grasp_with_a_hand_loads_the_hand_models(tmp_path):
    path = ROOT / "specs" / "three-finger-cylinder.yaml"
    if not path.exists():
        pytest.skip("no shipped hand spec three-finger-cylinder.yaml")
    mods = _modules(["validate", "-q", str(path)], tmp_path)
    assert _loaded(mods, HAND_MODELS) == sorted(HAND_MODELS)


def test_the_manual_page_display_loads_no_second_click(tmp_path):
    import importlib.util

    if importlib.util.find_spec("typer._click") is None:
        pytest.skip("this typer parses with the click package itself")
    mods = _modules(["--help"], tmp_path)
    assert "click" not in mods
