"""A given torque_length λ far from the object's size is refused: beyond it the verdicts came out wrong.

λ scales the grasp map's torque rows by 1/λ. On a soft two-contact box of
reach 0.087 m, λ = 1e-6 m gave ε = 0 beside a closure margin of 1, and
λ = 1e-11 m gave force closure false with an unverified certificate and a
failed force solve, all with exit 0.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import graspcli
from graspcli.errors import SpecError
from graspcli.spec.grasp import TORQUE_LENGTH_SPAN

BOX = {"name": "tl", "object": {"shape": {"box": [0.1, 0.1, 0.1]}, "mass": 0.2},
       "defaults": {"model": "soft", "mu": 0.5, "mu_torsion": 0.01},
       "contacts": [{"position": [0, -0.05, 0], "normal": [0, 1, 0]}, {"position": [0, 0.05, 0], "normal": [0, -1, 0]}],
       "analysis": {"quality": ["epsilon_l1", "min_singular"]}}
REACH = float(np.linalg.norm([0.05, 0.05, 0.05]))  # the box's centre to a corner: the default λ


def _with(lam: float) -> dict:
    return {**BOX, "object": {**BOX["object"], "torque_length": lam}}


@pytest.mark.parametrize("lam", [1e-11, 1e-6, 0.999 * REACH / TORQUE_LENGTH_SPAN,
                                 1.001 * REACH * TORQUE_LENGTH_SPAN, 1e6])
def test_a_torque_length_far_from_the_objects_size_is_refused(lam):
    with pytest.raises(SpecError, match=r"object\.torque_length: expected a length within a factor 1000 of the "
                                        r"object's reach \(0\.0866025 m, the default\)"):
        graspcli.load_spec(_with(lam))


def test_inside_the_span_the_answers_do_not_depend_on_it():
    # force closure and its margin do not depend on λ at all, ε and the singular values by its scaling
    default = graspcli.analyze(BOX).grasps[0]
    for lam in (1.001 * REACH / TORQUE_LENGTH_SPAN, 0.05, 0.999 * REACH * TORQUE_LENGTH_SPAN):
        g = graspcli.analyze(_with(lam)).grasps[0]
        assert g["force_closure"] is True and g["closure_margin"] == default["closure_margin"]
        assert g["certificate"]["verified"] is True
        assert g["quality"]["epsilon_l1"] > 0


def test_kinematics_specs_apply_the_same_span(tmp_path):
    import yaml

    shipped = Path(__file__).resolve().parents[2] / "specs" / "kinematics" / "mls-scara-box-roll.yaml"
    doc = yaml.safe_load(shipped.read_text())
    graspcli.load_spec(doc, base=shipped.parent)  # as shipped
    doc.setdefault("object", {})["torque_length"] = 1e-9
    with pytest.raises(SpecError, match=r"object\.torque_length: expected a length within a factor 1000"):
        graspcli.load_spec(doc, base=shipped.parent)
