"""The two-contact closure screen decides only where the exact conic test agrees."""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.closure import force_closure
from graspcli.contact.models import Contact
from graspcli.sampling.screen import closure_screen, line_internal_force_depth
from graspcli.wrench.system import WrenchSystem


def _unit(v):
    return v / np.linalg.norm(v)


def _pair(rng, model, tilt):
    """Two contacts 6 cm apart whose normals lean off the line by up to ``tilt`` rad."""
    p1, p2 = np.array([0.0, -0.03, 0.0]), np.array([0.0, 0.03, 0.0])
    axis = np.array([0.0, 1.0, 0.0])
    n1 = _unit(axis + np.tan(tilt * rng.random()) * _unit(np.cross(axis, rng.normal(size=3))))
    n2 = _unit(-axis + np.tan(tilt * rng.random()) * _unit(np.cross(axis, rng.normal(size=3))))
    mt = 0.004 if model != "point" else 0.0
    return WrenchSystem((Contact(p1, n1, model, 0.5, mt), Contact(p2, n2, model, 0.5, mt)), np.zeros(6), np.zeros(3), 0.03)


@pytest.mark.parametrize("model", ["soft", "soft-linear", "point"])
def test_screen_agrees_with_force_closure(model):
    rng = np.random.default_rng(42)
    decided = 0
    for i in range(40):
        system = _pair(rng, model, 0.9)  # arctan(0.5) = 0.46 rad: about half inside the cones
        verdict = closure_screen(system)
        if verdict is not None:
            decided += 1
            fc = force_closure(system)
            assert fc.verified
            assert verdict == fc.force_closure, (i, line_internal_force_depth(system), fc.margin)
            if verdict:
                assert fc.margin >= line_internal_force_depth(system) / 2 - 1e-9
    assert decided >= 15


def test_point_pairs_are_rank_deficient_and_far_lines_undecided():
    rng = np.random.default_rng(1)
    assert closure_screen(_pair(rng, "point", 0.1)) is False
    # soft contacts with the line outside a cone are left to the conic program
    p = (np.array([0.0, -0.03, 0.0]), np.array([0.0, 0.03, 0.0]))
    tilted = _unit(np.array([0.0, 1.0, 1.0]))
    s = WrenchSystem((Contact(p[0], tilted, "soft", 0.5, 0.004), Contact(p[1], [0, -1, 0], "soft", 0.5, 0.004)),
                     np.zeros(6), np.zeros(3), 0.03)
    assert line_internal_force_depth(s) < 0
    assert closure_screen(s) is None
    assert not force_closure(s).force_closure
