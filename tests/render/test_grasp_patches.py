"""Patch contacts in the grasp picture: their rectangles come from the report's forces.patches."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from graspcli.render.grasp import _patch_rectangles

SPECS = Path(__file__).resolve().parents[2] / "specs"


def test_rectangles_are_the_patches_lifted_off_the_face():
    from graspcli.spec import load_spec
    from graspcli.systems.dispatch import run

    grasp = run(load_spec(SPECS / "patch-pad-box.yaml"), command="optimize").report["grasps"][0]
    patches = grasp["forces"]["patches"]
    size = 0.1
    rects = _patch_rectangles(patches, size)
    corners = {c["name"]: np.array(c["position"]) for c in grasp["contacts"]}
    for rect, p in zip(rects, patches):
        lift = -0.004 * size * np.array(p["normal"])  # outward: the normal points into the object
        solved = np.array([corners[f"{p['name']}.c{j + 1}"] for j in range(4)])
        assert np.allclose(rect, solved + lift)
    assert _patch_rectangles([], size) == ()
