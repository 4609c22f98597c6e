"""Building the solver kernels' ahead-of-time module (``graspcli warmup``).

numba's ahead-of-time compiler (``numba.pycc``) turns the kernels into one
extension module that loads without numba. Three of its defaults would make
that machine code differ from numba's JIT, and so a report's last digits
between a run with the module and one without; the build changes them:

- each exported kernel compiles with its own ``njit`` options (``fastmath``,
  ``error_model``), not the compiler's defaults;
- the target is the host CPU with the host's features, as the JIT's is;
- an exported kernel keeps its own linkage, so LLVM does not inline it into
  its Python wrapper and contract its arithmetic otherwise than the JIT does
  (``fastmath={"contract"}`` lets the backend fuse a multiply and an add where
  it sees fit, and what it sees depends on the code around).

The exports are the (kernel, argument types) pairs that Python code called
during the warm-up's workload (:class:`graspcli.kernel_cache.recording`); a
call with any other types goes to numba. The module and its manifest are
named by :func:`graspcli.kernel_cache.aot_key` and written atomically, the
manifest last, so a reader sees a whole module or none.
"""
from __future__ import annotations

import contextlib
import json
import os
import shutil
import tempfile
import time
import warnings
from dataclasses import dataclass

from graspcli import kernel_cache

#: numba's target options a kernel's ``njit`` may carry that change its machine code or wrapper.
_FLAG_OPTIONS = ("error_model", "fastmath", "nogil", "boundscheck")


@dataclass(frozen=True)
class BuildResult:
    """An ahead-of-time build: the exports written (0: none), seconds, and why not, when it did not build."""

    exports: int
    seconds: float
    problem: str | None = None
    skipped: bool = False  # the module for this key already held every export


def covered(recorded: dict[str, dict[str, tuple]]) -> bool:
    """The module for this process's key exists and exports every recorded (kernel, types) pair."""
    try:
        manifest = json.loads(kernel_cache.aot_manifest().read_text())
    except (OSError, ValueError):
        return False
    exports = manifest.get("exports", {})
    return (manifest.get("key") == kernel_cache.aot_key() and kernel_cache.aot_module_path().is_file()
            and all(key in exports.get(q, {}) for q, keys in recorded.items() for key in keys))


def _entries(recorded: dict[str, dict[str, tuple]]):
    """(kernel, type key, numba signature with its return type) for each recorded call numba compiled."""
    by_name = {k.qualname: k for k in kernel_cache.kernels()}
    for qualname in sorted(recorded):
        kernel = by_name.get(qualname)
        if kernel is None:
            continue
        for key in sorted(recorded[qualname]):
            cres = kernel.dispatcher.overloads.get(recorded[qualname][key])
            if cres is not None:
                yield kernel, key, cres.signature


@contextlib.contextmanager
def _as_the_jit(options: dict, entry_names: set):
    """numba.pycc compiling as the JIT does (see the module's docstring); restored on exit."""
    import numba.pycc.compiler as pycc_compiler
    from llvmlite.binding import value as llvm_value
    from numba.core import codegen, cpu

    compile_extra = pycc_compiler.compile_extra

    def compile_with_options(typingctx, targetctx, func, args, return_type, flags, locals, library=None):
        flags = flags.copy()
        cpu.CPUTargetOptions.parse_as_flags(flags, options.get(func, {}))
        flags.no_compile = True
        cres = compile_extra(typingctx, targetctx, func, args, return_type, flags, locals, library=library)
        entry_names.add(cres.fndesc.llvm_func_name)
        return cres

    linkage = llvm_value.ValueRef.linkage

    def set_linkage(ref, kind):
        if str(kind) == "internal" and ref.name in entry_names:
            return
        linkage.fset(ref, kind)

    features = codegen.AOTCPUCodegen._customize_tm_features
    pycc_compiler.compile_extra = compile_with_options
    llvm_value.ValueRef.linkage = property(linkage.fget, set_linkage)
    codegen.AOTCPUCodegen._customize_tm_features = lambda self: self._get_host_cpu_features()
    try:
        yield
    finally:
        pycc_compiler.compile_extra = compile_extra
        llvm_value.ValueRef.linkage = linkage
        codegen.AOTCPUCodegen._customize_tm_features = features


def build(recorded: dict[str, dict[str, tuple]]) -> BuildResult:
    """Build this key's module with an export for every recorded call; never raises (a problem is reported).

    ``recorded`` is what :class:`graspcli.kernel_cache.recording` noted while
    numba ran the kernels, so every signature is compiled (or cached) already.
    """
    t0 = time.perf_counter()
    try:
        entries = list(_entries(recorded))
        if not entries:
            return BuildResult(0, 0.0, "no kernel was called from Python")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # numba marks pycc as pending deprecation
            from numba.pycc import CC
        key = kernel_cache.aot_key()
        name = kernel_cache.aot_name(key)
        folder = kernel_cache.aot_dir()
        folder.mkdir(parents=True, exist_ok=True)
        exports: dict[str, dict[str, str]] = {}
        options = {}
        with tempfile.TemporaryDirectory(prefix=".graspcli-aot-", dir=folder) as scratch:
            cc = CC(name)
            cc.output_dir = scratch
            cc.target_cpu = "host"
            for i, (kernel, type_key, signature) in enumerate(entries):
                export = f"k{i}"
                cc.export(export, signature)(kernel.dispatcher.py_func)
                options[kernel.dispatcher.py_func] = {o: kernel.options[o] for o in _FLAG_OPTIONS if o in kernel.options}
                exports.setdefault(kernel.qualname, {})[type_key] = export
            with _as_the_jit(options, set()), warnings.catch_warnings():
                warnings.simplefilter("ignore")
                cc.compile()
            os.replace(os.path.join(scratch, os.path.basename(cc.output_file)), kernel_cache.aot_module_path(key))
            manifest = {"key": key, "cpu": kernel_cache.cpu_tag(), "exports": exports}
            staged = os.path.join(scratch, "manifest.json")
            with open(staged, "w") as f:
                json.dump(manifest, f, indent=1, sort_keys=True)
                f.write("\n")
            os.replace(staged, kernel_cache.aot_manifest(key))
        _remove_superseded(key)
    except Exception as exc:  # noqa: BLE001 - no C compiler, a full disk, a numba without pycc: numba's JIT runs
        first = next((line.strip() for line in str(exc).splitlines() if line.strip()), "")
        return BuildResult(0, time.perf_counter() - t0, f"{type(exc).__name__}: {first}".rstrip(": "))
    kernel_cache.reset_aot()
    return BuildResult(len(entries), time.perf_counter() - t0)


def _remove_superseded(key: str) -> None:
    """Remove this CPU's modules for other keys (older sources); another CPU's, sharing the folder, are kept."""
    folder = kernel_cache.aot_dir()
    for manifest in folder.glob("graspcli_kernels_*.json"):
        try:
            other = json.loads(manifest.read_text())
        except (OSError, ValueError):
            continue
        if other.get("key") == key or other.get("cpu") != kernel_cache.cpu_tag():
            continue
        with contextlib.suppress(OSError):
            manifest.unlink()
            kernel_cache.aot_module_path(other["key"]).unlink()
    for stale in folder.glob(".graspcli-aot-*"):  # a build killed before its scratch folder was removed
        if stale.is_dir() and time.time() - stale.stat().st_mtime > 3600:
            shutil.rmtree(stale, ignore_errors=True)


__all__ = ["BuildResult", "build", "covered"]
