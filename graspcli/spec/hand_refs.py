"""What a spec says of a hand, checked without reading a hand file.

A grasp spec names a hand (``hand:``), the object's pose in the palm frame
(``object_pose:``) and, per contact, a ``finger:`` and its ``joints:``. The
schema types of those keys and the checks of a spec that names no hand live
here, apart from the hand files' own models (:mod:`graspcli.spec.hand`): a
spec without a hand (most specs) then builds none of the hand models and
loads none of the kinematic chains.
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Annotated, Any

import numpy as np
from pydantic import BeforeValidator

from graspcli.errors import Problem
from graspcli.spec.schema import Strict, Vector3

if TYPE_CHECKING:
    from graspcli.hands.model import Hand

#: ``joints: ik``: the finger's joint values are solved for, not given.
IK = "ik"


def _joint_values(v: Any):
    if isinstance(v, str):
        if v == IK:
            return IK
        raise ValueError(f"expected a list of joint values or 'ik', got {v!r}")
    if not isinstance(v, (list, tuple)) or not v:
        raise ValueError(f"expected a list of joint values [rad or m] or 'ik', got {v!r}")
    if not all(isinstance(x, (int, float)) and not isinstance(x, bool) and np.isfinite(x) for x in v):
        raise ValueError(f"expected finite joint values [rad or m], got {list(v)!r}")
    return tuple(float(x) for x in v)


#: ``joints:`` of a grasp contact: joint values [rad or m] in the finger's order, or ``ik``.
JointValues = Annotated[Any, BeforeValidator(_joint_values)]


class PoseModel(Strict):
    """A ``{position, rpy}`` pose.

    ``position`` [m] and roll-pitch-yaw about fixed x, y, z [rad] (default the identity); problems at
    ``<parent>.position`` and ``<parent>.rpy``.
    """

    position: Vector3 = (0.0, 0.0, 0.0)
    rpy: Vector3 = (0.0, 0.0, 0.0)


def finger_fallbacks(hand: Hand | None, finger: str | None) -> dict:
    """The contact properties a contact made by ``finger`` takes unless it sets them."""
    if hand is None or finger is None or finger not in hand.finger_names:
        return {}
    f = hand.finger(finger)
    return {"model": f.model.value, "mu": f.mu, "mu_torsion": f.mu_torsion}


def handless_problems(model: Any, path: str, problems: list[Problem]) -> None:
    """The hand keys of a spec that names no hand: each contact's ``finger``/``joints`` and ``object_pose``.

    ``model`` is the validated spec model (its ``contacts`` and ``object_pose``).
    """
    for i, c in enumerate(model.contacts or []):
        for key in ("finger", "joints"):
            if getattr(c, key) is not None:
                problems.append(Problem(path, f"contacts[{i}].{key}", "names a finger but the spec names no hand (set 'hand:')"))
    if model.object_pose is not None:
        problems.append(Problem(path, "object_pose", "the object's pose in the palm frame needs a hand (set 'hand:')"))


# The pose is published as graspcli.spec.hand's (re-exported there, where the hand-file models that use it
# live): a JSON Schema names the definition of a model by its class's module when two models share a name
# (cable.PoseModel), so `graspcli schema spec` keeps calling it graspcli__spec__hand__PoseModel. The fields
# were resolved in this module when the class was made; the module name is only the class's public address.
PoseModel.__module__ = "graspcli.spec.hand"
