"""Start-up against the interpreter's floor (issue 16, item 5).

Run:  python benchmarks/startup.py [--repeat 7] [--against OTHER_TREE]

Every row is a fresh process (a cold start: a new interpreter, the OS's file
cache warm) and is timed as the CPU time (user + system) the child used,
which a loaded machine disturbs less than wall time; the median of
``--repeat`` runs, taken round-robin so that load drifts hit every row alike.
The floor is ``python -c "import numpy, yaml, pydantic"`` measured in the same
run, and each row is printed as a ratio to it, beside the issue's goal.

The analyze rows run on a shipped primitive spec with a temporary output
folder; the compiled kernels' cache is whatever the tree holds (run
``graspcli warmup`` first so that no row pays for compiling; with
``--against``, in both trees). graspcli's own modules are byte-compiled
first, as an installation does (the floor's packages come with theirs; with
``PYTHONDONTWRITEBYTECODE`` set, a source tree would otherwise be recompiled
in every row).

The framework row is the least a typer command that validates one pydantic
model costs (:data:`FRAMEWORK`): what any CLI built on these libraries pays
before it reads a spec. The numba row is the floor plus the least a process
pays to run one cached numba kernel (:data:`NUMBA_KERNEL`: numba's import,
its typing and lowering registries, which import ``scipy.linalg`` for their
BLAS check, and one cache load): what ``analyze`` pays before its own work,
since its closure runs on compiled kernels, unless ``graspcli warmup`` has
built the kernels' ahead-of-time module, which loads without numba (the last
row runs ``analyze`` through numba all the same, ``GRASPCLI_AOT=0``). Each is
printed so that the graspcli rows can be read against it.
"""
from __future__ import annotations

import argparse
import compileall
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from timing import child_cpu  # benchmarks/timing.py, beside this script

ROOT = Path(__file__).resolve().parent.parent
FLOOR = ["-c", "import numpy, yaml, pydantic"]
#: the framework's share: a typer app (options as graspcli's) whose command validates one pydantic model
FRAMEWORK = """
from pathlib import Path
from typing import Annotated
import numpy, yaml, typer
from pydantic import BaseModel, BeforeValidator
app = typer.Typer(add_completion=True, no_args_is_help=True, pretty_exceptions_enable=False, rich_markup_mode=None)
@app.callback()
def root(version: bool = typer.Option(False, "--version")) -> None:
    pass
@app.command()
def validate(specs: Annotated[list[Path], typer.Argument()], jobs: Annotated[int, typer.Option("-j", min=1)] = 1,
             quiet: Annotated[bool, typer.Option("-q")] = False, debug: bool = False) -> None:
    class Spec(BaseModel):
        name: Annotated[str, BeforeValidator(str)] = ""
    for p in specs:
        Spec.model_validate(yaml.safe_load(p.read_text()))
app()
"""
#: a module with one cached kernel, written into the run's temporary folder (the untimed pass compiles it)
NUMBA_KERNEL = """import numba

@numba.njit(cache=True)
def add_one(x):
    return x + 1.0
"""
NUMBA_ROW = "import sys; sys.path.insert(0, '.'); import numpy, yaml, pydantic, kernel_floor; kernel_floor.add_one(1.0)"


def cpu_seconds(args: list[str], cwd: Path, root: Path = ROOT, env: dict | None = None) -> float:
    """CPU time [s] (user + system) of one child process ``python ARGS`` running the graspcli of ``root``."""
    return child_cpu([sys.executable, *args], cwd=cwd, check=False, capture_output=True,
                     env={**os.environ, "PYTHONPATH": str(root), **(env or {})})[0]


def has_aot(root: Path) -> bool:
    """The tree ``root`` has its kernels' ahead-of-time module for this Python and CPU (graspcli warmup)."""
    code = "from graspcli import kernel_cache as k; print(k.aot_manifest().is_file())"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env={**os.environ, "PYTHONPATH": str(root)})
    return done.stdout.strip() == "True"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--against", type=Path, metavar="TREE",
                    help="another source tree of graspcli (e.g. a checkout of an earlier commit), measured in the "
                         "same run, row by row, and printed as 'before' beside this tree's 'after'")
    a = ap.parse_args()
    roots = [ROOT] if a.against is None else [a.against.resolve(), ROOT]
    for root in roots:
        compileall.compile_dir(str(root / "graspcli"), quiet=1)
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        (tmp / "kernel_floor.py").write_text(NUMBA_KERNEL)
        cube = ROOT / "specs" / "cube-four-point.yaml"
        soft = ROOT / "specs" / "mls-soft-box.yaml"
        jit = {"GRASPCLI_AOT": "0"}
        rows: list[tuple[str, list[str], float | None] | tuple[str, list[str], float | None, dict]] = [
            ('python -c "import numpy, yaml, pydantic" (floor)', FLOOR, None),
            ("python -c pass", ["-c", "pass"], None),
            ("typer command validating a pydantic model (framework)", ["-c", FRAMEWORK, "validate", "-q", str(cube)], None),
            ("floor + numba: one cached kernel (numba's floor)", ["-c", NUMBA_ROW], None),
            ("graspcli --help", ["-m", "graspcli", "--help"], None),
            ("graspcli validate cube-four-point", ["-m", "graspcli", "validate", "-q", str(cube)], 1.5),
            ("graspcli optimize cube-four-point", ["-m", "graspcli", "optimize", "-q", str(cube), "-o", str(tmp / "o")], None),
            ("graspcli analyze cube-four-point", ["-m", "graspcli", "analyze", "-q", str(cube), "-o", str(tmp / "a")], 2.5),
            ("graspcli analyze mls-soft-box", ["-m", "graspcli", "analyze", "-q", str(soft), "-o", str(tmp / "b")], 2.5),
            ("graspcli analyze cube-four-point, GRASPCLI_AOT=0",
             ["-m", "graspcli", "analyze", "-q", str(cube), "-o", str(tmp / "c")], None, jit),
        ]
        times = {root: [[] for _ in rows] for root in roots}
        for root in roots:  # one untimed pass: the file cache, the kernels' cache, the output folders
            for _, args, _, *env in rows:
                cpu_seconds(args, tmp, root, *env)
        for _ in range(a.repeat):  # round-robin over rows and trees: load drifts hit every cell alike
            for i, (_, args, _, *env) in enumerate(rows):
                for root in roots:
                    times[root][i].append(cpu_seconds(args, tmp, root, *env))
    med = {root: [statistics.median(t) for t in times[root]] for root in roots}
    floor = statistics.median(times[roots[-1]][0] + (times[roots[0]][0] if len(roots) > 1 else []))
    head = f"{'cold start (CPU time, median of ' + str(a.repeat) + ')':56s}"
    if len(roots) > 1:
        head += f" {'before s':>9s} {'× floor':>8s}"
    print(f"{head} {'s':>7s} {'× floor':>8s} {'goal':>6s}")
    for i, (what, _, goal, *_) in enumerate(rows):
        line = f"{what:56s}"
        if len(roots) > 1:
            b = med[roots[0]][i]
            line += f" {b:9.3f} {b / floor:8.2f}"
        t = med[ROOT][i]
        print(f"{line} {t:7.3f} {t / floor:8.2f} {('≤ ' + format(goal, '.1f')) if goal else '':>6s}")
    if len(roots) > 1:
        print(f"(before: {roots[0]}; the floor is the median of both trees' floor rows)")
    for root in roots:
        state = "built" if has_aot(root) else "not built (graspcli warmup builds it): the kernels load through numba"
        print(f"kernels' ahead-of-time module of {root}: {state}")


if __name__ == "__main__":
    main()
