"""The kernels' ahead-of-time module (graspcli.kernel_cache, graspcli.batch.aot): numba's machine code without numba."""
from __future__ import annotations

import itertools
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from graspcli import kernel_cache
from graspcli.kernel_cache import type_key

ROOT = Path(__file__).resolve().parents[1]
PROBE_DIR = ROOT / "tests" / "data" / "aot"
CUBE = ROOT / "specs" / "cube-four-point.yaml"


def _values() -> list:
    """Arguments numba types in many ways: every field of its array type, scalars, tuples."""
    a = np.arange(12.0).reshape(3, 4)
    readonly = a.copy()
    readonly.flags.writeable = False
    raw = np.zeros(8 * 12 + 1, dtype=np.uint8)[1:].view(np.float64).reshape(3, 4)  # misaligned
    return [a, a.T, a[:, ::2], readonly, raw, a.astype(np.float32), a.astype(np.int64), a.astype(np.int32),
            a.ravel(), a[0], a[:, 0], np.zeros((2, 2, 2)), a.astype(">f8"), a.astype(np.complex128),
            a > 3, 1.5, 2, True, np.float64(1.5), np.int64(2), np.float32(1.5), np.bool_(True),
            (a, 1), (a, 1.0), (1, 2), (a.ravel(), a), ((a, 2), 3.0)]


def test_type_key_never_merges_two_argument_types_numba_tells_apart():
    import numba

    values = _values()
    for x, y in itertools.combinations(values, 2):
        kx, ky = type_key((x,)), type_key((y,))
        assert kx is not None and ky is not None
        if kx == ky:  # the same export would get both: numba must type them alike
            assert numba.typeof(x) == numba.typeof(y), (kx, numba.typeof(x), numba.typeof(y))
    for x in values:  # and each value keys alike every time
        assert type_key((x,)) == type_key((x,))


def test_type_key_tells_apart_layout_writability_alignment_dtype_and_rank():
    a = np.arange(12.0).reshape(3, 4)
    readonly = a.copy()
    readonly.flags.writeable = False
    keys = {type_key((v,)) for v in (a, np.asfortranarray(a), a[:, ::2], readonly, a.astype(np.float32),
                                     a.ravel(), a[None])}
    assert len(keys) == 7
    assert type_key((a, 1)) != type_key((a, 1.0)) != type_key((a, True))


@pytest.mark.parametrize("value", [None, [1.0], "x", 2 ** 64, np.zeros(2, dtype=object),
                                   np.zeros(2, dtype=[("a", "f8")]), np.datetime64("2026-01-01")])
def test_what_no_export_could_take_has_no_key(value):
    assert type_key((np.zeros(2), value)) is None


def _run(code: str, cache: Path, **env) -> subprocess.CompletedProcess:
    environment = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), str(PROBE_DIR)]),
                   "NUMBA_CACHE_DIR": str(cache), **env}
    done = subprocess.run([sys.executable, "-c", code], cwd=cache, env=environment, capture_output=True, text=True,
                          timeout=600)
    assert done.returncode == 0, done.stderr
    return done


_DATA = "import numpy as np; rng = np.random.default_rng(3); c = rng.standard_normal(11); x = rng.standard_normal(257)\n"

_BUILD = _DATA + """
import json
from graspcli import kernel_cache
from graspcli.batch.aot import build
import aot_probe as k
with kernel_cache.jit_only(), kernel_cache.recording() as recorded:
    h = k.horner(c, x)
    s, rest = k.split_sum(x, 5)
result = build(recorded)
print(json.dumps({"problem": result.problem, "exports": result.exports, "h": h.tolist(), "s": s,
                  "rest": rest.tolist()}))
"""

_USE = _DATA + """
import json, sys
import aot_probe as k
h = k.horner(c, x)
s, rest = k.split_sum(x, 5)
before = "numba" in sys.modules
h32 = k.horner(c.astype(np.float32), x.astype(np.float32))  # no export for float32: numba compiles it
strided = k.horner(c, x[::2])  # nor for a strided view
print(json.dumps({"numba_before": before, "numba_after": "numba" in sys.modules, "h": h.tolist(), "s": s,
                  "rest": rest.tolist(), "h32": h32.tolist(), "strided": strided.tolist()}))
"""


def test_an_ahead_of_time_module_runs_the_jits_machine_code_bit_for_bit(tmp_path):
    """Built as graspcli warmup builds it: own fastmath options, host CPU, entry not inlined into its wrapper.

    With the compiler's defaults, the multiply-add chain of ``horner`` would
    not be contracted as the JIT contracts it, and its values would differ in
    the last bits on a CPU with FMA.
    """
    built = json.loads(_run(_BUILD, tmp_path).stdout)
    assert built["problem"] is None and built["exports"] == 2
    manifest = json.loads(next(tmp_path.glob("graspcli_kernels_*.json")).read_text())
    assert set(manifest["exports"]) == {"aot_probe.horner", "aot_probe.split_sum"}

    used = json.loads(_run(_USE, tmp_path).stdout)
    assert used["numba_before"] is False  # the exports ran without numba
    assert used["h"] == built["h"] and used["s"] == built["s"] and used["rest"] == built["rest"]  # bit for bit
    assert used["numba_after"] is True  # the other argument types went to numba, and gave the right values
    c, x = np.random.default_rng(3).standard_normal(11), np.random.default_rng(3).standard_normal(268)[11:]
    assert np.allclose(used["strided"], np.polyval(c, x[::2]), rtol=1e-12, atol=1e-12)
    assert np.allclose(used["h32"], np.polyval(c, x), rtol=1e-4, atol=1e-4)

    off = json.loads(_run(_USE, tmp_path, GRASPCLI_AOT="0").stdout)  # the switch: numba for everything
    assert off["numba_before"] is True and off["h"] == built["h"]


def test_a_build_without_a_c_compiler_says_why_in_one_line_and_leaves_nothing(tmp_path):
    code = _BUILD.replace('"h": h.tolist(), "s": s,\n                  "rest": rest.tolist()', '"files": sorted(os.listdir("."))')
    code = "import os\n" + code
    built = json.loads(_run(code, tmp_path, CC=str(tmp_path / "no-such-cc")).stdout)
    assert built["exports"] == 0 and built["problem"] and "\n" not in built["problem"]
    assert not [f for f in built["files"] if f.startswith(("graspcli_kernels_", ".graspcli-aot-"))]


def test_a_module_built_for_other_sources_or_a_torn_manifest_is_not_loaded(tmp_path, monkeypatch):
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    monkeypatch.delenv(kernel_cache.AOT_ENV, raising=False)
    key = kernel_cache.aot_key()
    manifest = kernel_cache.aot_manifest(key)
    try:
        manifest.write_text(json.dumps({"key": "0" * 20, "exports": {"m.f": {"f": "k0"}}}))  # another key's
        assert kernel_cache._load_aot() == {}
        manifest.write_text('{"key": "' + key + '", "exports": {"m.f"')  # torn
        assert kernel_cache._load_aot() == {}
        manifest.write_text(json.dumps({"key": key, "exports": {"m.f": {"f": "k0"}}}))  # no module beside it
        assert kernel_cache._load_aot() == {}
    finally:
        kernel_cache.reset_aot()


def test_the_key_follows_the_kernel_sources_the_builder_and_numba(tmp_path, monkeypatch):
    key = kernel_cache.aot_key()
    monkeypatch.setattr(kernel_cache, "_stamp", "another family")
    assert kernel_cache.aot_key() != key
    monkeypatch.setattr(kernel_cache, "_stamp", None)
    monkeypatch.setattr(kernel_cache, "AOT_BUILDER", "no/such/builder.py")
    builder = kernel_cache.aot_key()
    assert builder != key
    monkeypatch.setattr(kernel_cache, "_numba_release", lambda: b"version_json = '{\"version\": \"9.9\"}'")
    assert kernel_cache.aot_key() != builder


_CLI = """
import json, sys
sys.argv = ["graspcli", "analyze", "-q", sys.argv[1], "-o", sys.argv[2]]
from graspcli.cli.app import main
try:
    main()
except SystemExit as exc:
    code = exc.code
print(json.dumps({"code": code, "numba": "numba" in sys.modules}))
"""


def test_the_command_line_runs_the_built_module_and_writes_the_same_bytes(tmp_path):
    if not kernel_cache.aot_manifest().is_file():
        pytest.skip("no ahead-of-time module for this tree, Python and CPU: `graspcli warmup` builds it")
    env = {k: v for k, v in os.environ.items() if k not in (kernel_cache.AOT_ENV, "NUMBA_CACHE_DIR")}
    env["PYTHONPATH"] = str(ROOT)
    runs = {}
    for label, extra in (("aot", {}), ("jit", {kernel_cache.AOT_ENV: "0"})):
        out = tmp_path / label
        done = subprocess.run([sys.executable, "-c", _CLI, str(CUBE), str(out)], env={**env, **extra},
                              capture_output=True, text=True, timeout=600)
        assert done.returncode == 0, done.stderr
        runs[label] = json.loads(done.stdout.strip().splitlines()[-1])
        assert runs[label]["code"] in (0, None)
    assert runs["aot"]["numba"] is False and runs["jit"]["numba"] is True
    report = "cube-four-point.report.json"
    assert (tmp_path / "aot" / report).read_bytes() == (tmp_path / "jit" / report).read_bytes()
