"""Start-up against the interpreter's floor (issue 16, item 5).

Run:  python benchmarks/startup.py [--repeat 7]

Every row is a fresh process (a cold start: a new interpreter, the OS's file
cache warm) and is timed as the CPU time (user + system) the child used,
which a loaded machine disturbs less than wall time; the median of
``--repeat`` runs, taken round-robin so that load drifts hit every row alike.
The floor is ``python -c "import numpy, yaml, pydantic"`` measured in the same
run, and each row is printed as a ratio to it, beside the issue's goal.

The analyze rows run on a copy of a shipped primitive spec in a temporary
folder; the compiled kernels' cache is whatever the tree holds (run
``graspcli warmup`` first so that no row pays for compiling). graspcli's own
modules are byte-compiled first, as an installation does (the floor's
packages come with theirs; with ``PYTHONDONTWRITEBYTECODE`` set, a source tree
would otherwise be recompiled in every row).

The framework row is the least a typer command that validates one pydantic
model costs (:data:`FRAMEWORK`): what any CLI built on these libraries pays
before it reads a spec, printed so that the rows above it can be read
against it.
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


def cpu_seconds(args: list[str], cwd: Path) -> float:
    """CPU time [s] (user + system) of one child process ``python ARGS``."""
    before = os.times()
    subprocess.run([sys.executable, *args], cwd=cwd, check=False, capture_output=True,
                   env={**os.environ, "PYTHONPATH": str(ROOT)})
    after = os.times()
    return (after.children_user - before.children_user) + (after.children_system - before.children_system)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    a = ap.parse_args()
    compileall.compile_dir(str(ROOT / "graspcli"), quiet=1)
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        cube = ROOT / "specs" / "cube-four-point.yaml"
        soft = ROOT / "specs" / "mls-soft-box.yaml"
        rows: list[tuple[str, list[str], float | None]] = [
            ('python -c "import numpy, yaml, pydantic" (floor)', FLOOR, None),
            ("python -c pass", ["-c", "pass"], None),
            ("typer command validating a pydantic model (framework)", ["-c", FRAMEWORK, "validate", "-q", str(cube)], None),
            ("graspcli --help", ["-m", "graspcli", "--help"], None),
            ("graspcli validate cube-four-point", ["-m", "graspcli", "validate", "-q", str(cube)], 1.5),
            ("graspcli optimize cube-four-point", ["-m", "graspcli", "optimize", "-q", str(cube), "-o", str(tmp / "o")], None),
            ("graspcli analyze cube-four-point", ["-m", "graspcli", "analyze", "-q", str(cube), "-o", str(tmp / "a")], 2.5),
            ("graspcli analyze mls-soft-box", ["-m", "graspcli", "analyze", "-q", str(soft), "-o", str(tmp / "b")], 2.5),
        ]
        times: list[list[float]] = [[] for _ in rows]
        for args in ([r[1] for r in rows]):  # one untimed pass: the file cache, the kernels' cache, the output folders
            cpu_seconds(args, tmp)
        for _ in range(a.repeat):
            for i, (_, args, _) in enumerate(rows):
                times[i].append(cpu_seconds(args, tmp))
    med = [statistics.median(t) for t in times]
    floor = med[0]
    print(f"{'cold start (CPU time, median of ' + str(a.repeat) + ')':52s} {'s':>7s} {'× floor':>8s} {'goal':>6s}")
    for (what, _, goal), t in zip(rows, med):
        print(f"{what:52s} {t:7.3f} {t / floor:8.2f} {('≤ ' + format(goal, '.1f')) if goal else '':>6s}")


if __name__ == "__main__":
    main()
