"""Picture costs: drawing a report against computing it, in the same run.

Run:  python benchmarks/render.py [--repeat 3]

For each shipped spec (and a 20,480-face mesh made here), prints the median
in-process time of the analysis (spec → report dict) and of drawing its
pictures (report → PNG bytes), and their ratio, so the cost of ``--render``
reads as a multiple of the run it follows on this machine. The first
matplotlib import is excluded (timed once, printed apart).
"""
from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SPECS = ["mls-soft-box", "cube-four-point", "cylinder-three-soft", "planar-disk-three-point", "mesh-box-frictionless"]


def median_time(fn, repeat: int) -> float:
    ts = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts)


def big_mesh_spec(folder: Path) -> Path:
    import trimesh

    trimesh.creation.icosphere(subdivisions=5, radius=40.0).export(folder / "ball.stl")
    spec = folder / "ball-20k-faces.yaml"
    spec.write_text(
        "object: {mesh: ball.stl, scale: 0.001, mass: 0.2}\n"
        "defaults: {model: point, mu: 0.5}\n"
        "contacts:\n"
        "  - {position: [0.04, 0, 0], normal: [-1, 0, 0]}\n"
        "  - {position: [-0.02, 0.034641, 0], normal: [0.5, -0.866025, 0]}\n"
        "  - {position: [-0.02, -0.034641, 0], normal: [0.5, 0.866025, 0]}\n"
        "analysis: {quality: [epsilon_l1, min_singular]}\n"
    )
    return spec


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()

    from graspcli import systems
    from graspcli.report import dumps_json
    from graspcli.render import PICTURES
    from graspcli.render.scene import open_context
    from graspcli.spec import load_spec

    t0 = time.perf_counter()
    import matplotlib.figure  # noqa: F401
    import mpl_toolkits.mplot3d  # noqa: F401

    print(f"first matplotlib import: {time.perf_counter() - t0:.2f} s (once per process)\n")
    os.chdir(ROOT)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        specs = [Path("specs") / f"{n}.yaml" for n in SPECS] + [big_mesh_spec(tmp)]
        print(f"{'spec':28s} {'analyze [ms]':>13s} {'pictures [ms]':>14s} {'ratio':>7s}  pictures")
        for spec_path in specs:
            spec = load_spec(spec_path)
            t_run = median_time(lambda: systems.run(spec, command="analyze"), args.repeat)
            report = systems.run(spec, command="analyze")
            path = tmp / f"{spec.name}.report.json"
            path.write_text(dumps_json(report))
            from importlib import import_module

            mod, fn = PICTURES[report["system"]].split(":")
            draw = getattr(import_module(mod), fn)
            ctx = open_context(path)
            kinds = draw(ctx)  # warm: fonts and the 3-D toolkit's first use
            t_draw = median_time(lambda: draw(open_context(path)), args.repeat)
            print(f"{spec.name:28s} {1e3 * t_run:13.1f} {1e3 * t_draw:14.1f} {t_draw / t_run:7.1f}  {', '.join(kinds)}")


if __name__ == "__main__":
    main()
