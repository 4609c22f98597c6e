"""A serial run hands the core whole units: closure, quality and forces each see a unit's grasps as one stack."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from graspcli.batch.executors import SerialExecutor
from graspcli.batch.runner import RunOptions, run_batch

SPEC = """name: {name}
object: {{shape: {{box: [0.06, 0.06, 0.06]}}, mass: 0.3}}
defaults: {{model: point, mu: {mu:.3f}}}
contacts:
  - {{position: [0.03, {a[0]:.4f}, {a[1]:.4f}], normal: [-1, 0, 0]}}
  - {{position: [-0.03, {a[2]:.4f}, {a[3]:.4f}], normal: [1, 0, 0]}}
  - {{position: [{a[4]:.4f}, 0.03, {a[5]:.4f}], normal: [0, -1, 0]}}
  - {{position: [{a[6]:.4f}, -0.03, {a[7]:.4f}], normal: [0, 1, 0]}}
analysis: {{quality: [epsilon_l1, min_singular], cone_edges: 8}}
forces: {{objective: min_normal_sum, method: batched}}
"""


def _specs(folder: Path, n: int) -> list[str]:
    rng = np.random.default_rng(5)
    folder.mkdir(parents=True)
    out = []
    for i in range(n):
        p = folder / f"s{i:02d}.yaml"
        p.write_text(SPEC.format(name=f"s{i:02d}", mu=rng.uniform(0.4, 0.8), a=rng.uniform(-0.02, 0.02, 8)))
        out.append(str(p))
    return out


def test_a_serial_run_sends_each_unit_through_the_core_as_stacks(tmp_path, monkeypatch):
    from graspcli.systems import contacts

    sizes: dict[str, list[int]] = {"closure": [], "quality": [], "forces": []}
    real_fc, real_q, real_sb = contacts.force_closure_stack, contacts.evaluate_stack, contacts.solve_batch

    def fc(systems):
        sizes["closure"].append(len(systems))
        return real_fc(systems)

    def q(names, contexts):
        sizes["quality"].append(len(contexts))
        return real_q(names, contexts)

    def sb(programs, method=None):
        sizes["forces"].append(len(programs))
        return real_sb(programs, method)

    monkeypatch.setattr(contacts, "force_closure_stack", fc)
    monkeypatch.setattr(contacts, "evaluate_stack", q)
    monkeypatch.setattr(contacts, "solve_batch", sb)
    unit = 4  # units of a few specs keep the test short; the default size is the same code
    monkeypatch.setattr(SerialExecutor, "units_per_task", unit)
    n = unit + 2
    result = run_batch(_specs(tmp_path / "specs", n), RunOptions(out_dir=tmp_path / "out"))
    assert result.exit_code == 0
    expected = [unit, n - unit]  # one stack per unit, never one call per grasp
    assert sizes == {"closure": expected, "quality": expected, "forces": expected}
    assert len(list((tmp_path / "out").glob("*.report.json"))) == n
