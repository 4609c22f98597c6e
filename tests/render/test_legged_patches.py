"""Patch feet in the stance picture: the soles and centres of pressure come from the report's forces.patches."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from graspcli.render.legged import _patch_outlines

SPECS = Path(__file__).resolve().parents[2] / "specs"


def test_outlines_are_the_rectangles_of_the_report():
    from graspcli.spec import load_spec
    from graspcli.systems.dispatch import run

    rep = run(load_spec(SPECS / "legged-biped-patch.yaml"), command="optimize").report
    rects, cops = _patch_outlines(rep["forces"]["patches"])
    assert len(rects) == 2 and cops.shape == (2, 3)
    feet = {f["name"]: np.array(f["position"]) for f in rep["feet"]}
    for rect, p in zip(rects, rep["forces"]["patches"]):
        corners = np.array([feet[f"{p['name']}.c{j + 1}"] for j in range(4)])
        assert np.allclose(rect, corners)  # the solved corners are the outline's
    assert _patch_outlines([]) == ((), None)
