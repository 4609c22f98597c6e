"""Hand records: fingers (a chain plus its fingertip and hardware limits) and hands."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspcli.contact.models import ContactModel
from graspcli.hands.bodies import CollisionBody
from graspcli.hands.chain import Chain
from graspcli.typed import FloatArray, frozen


@dataclass(frozen=True)
class Finger:
    """One finger of a hand.

    Parameters
    ----------
    name : str
    chain : Chain
        Palm → fingertip frame; the frame's origin is the fingertip sphere's centre.
    radius : float
        Fingertip sphere radius [m] (0: a point fingertip).
    max_force : float
        Bound on the norm of the contact force the fingertip may exert [N].
    model : ContactModel
    mu : float
        Coulomb friction coefficient [-].
    mu_torsion : float
        Torsional friction coefficient [m].
    bodies : tuple of CollisionBody
        The finger's collision geometry; each body's ``link`` counts this
        finger's joints (0: fixed to the palm).
    open_joints : (n,) float or None
        The pre-grasp opening [rad or m], within the limits; None: the lower
        limits (see :meth:`pregrasp`).
    """

    name: str
    chain: Chain
    radius: float
    max_force: float
    model: ContactModel = ContactModel.POINT
    mu: float = 0.5
    mu_torsion: float = 0.0
    bodies: tuple[CollisionBody, ...] = ()
    open_joints: FloatArray | None = None

    def __post_init__(self) -> None:
        if not (np.isfinite(self.radius) and self.radius >= 0):
            raise ValueError(f"finger {self.name!r}: radius must be a non-negative length, got {self.radius:g}")
        if not self.max_force > 0:
            raise ValueError(f"finger {self.name!r}: max_force must be positive, got {self.max_force:g}")
        object.__setattr__(self, "model", ContactModel(self.model))
        bodies = tuple(self.bodies)
        for b in bodies:
            if b.link > self.chain.n:
                raise ValueError(f"finger {self.name!r}: body {b.name!r} is fixed after joint {b.link}, but the finger has {self.chain.n}")
        object.__setattr__(self, "bodies", bodies)
        if self.open_joints is not None:
            q = np.asarray(self.open_joints, dtype=float)
            lim = self.chain.limits
            if q.shape != (self.chain.n,) or np.any(q < lim[:, 0]) or np.any(q > lim[:, 1]):
                raise ValueError(f"finger {self.name!r}: the opening needs {self.chain.n} joint values within the limits, got {q.tolist()}")
            object.__setattr__(self, "open_joints", frozen(q))

    def pregrasp(self) -> FloatArray:
        """Joint values of the open finger before it closes on a grasp [rad or m].

        The given opening, else the lower joint limits (a parallel jaw is open
        at its lower limits).

        Raises
        ------
        ValueError
            When a joint has no lower limit and no opening is given.
        """
        if self.open_joints is not None:
            return np.array(self.open_joints)
        lo = self.chain.limits[:, 0]
        if not np.all(np.isfinite(lo)):
            free = [j.name for j, v in zip(self.chain.joints, lo) if not np.isfinite(v)]
            raise ValueError(f"finger {self.name!r}: joints {free} have no lower limit, so the open finger is undefined")
        return lo.copy()

    @property
    def joint_names(self) -> tuple[str, ...]:
        return self.chain.names


@dataclass(frozen=True)
class Hand:
    """A multifingered hand: fingers in file order, all in the palm frame.

    ``joint_names`` is the hand's joint order (fingers in order, joints from
    the palm outwards): the order of every joint vector the profile writes.
    ``bodies`` are the palm's collision bodies; ``approach`` the palm-frame
    direction in which the hand moves towards an object (None: derived from
    the fingers, see :mod:`graspcli.hands.gripper`).
    """

    name: str
    fingers: tuple[Finger, ...]
    bodies: tuple[CollisionBody, ...] = ()
    approach: FloatArray | None = None

    def __post_init__(self) -> None:
        fingers = tuple(self.fingers)
        if not fingers:
            raise ValueError("a hand needs at least one finger")
        names = [f.name for f in fingers]
        if len(set(names)) != len(names):
            raise ValueError("finger names must be unique")
        joints = [j for f in fingers for j in f.joint_names]
        if len(set(joints)) != len(joints):
            raise ValueError("joint names must be unique across the hand")
        object.__setattr__(self, "fingers", fingers)
        bodies = tuple(self.bodies)
        if any(b.link != 0 for b in bodies):
            raise ValueError("palm bodies are fixed to the palm (link 0)")
        object.__setattr__(self, "bodies", bodies)
        if self.approach is not None:
            a = np.asarray(self.approach, dtype=float)
            na = float(np.linalg.norm(a))
            if a.shape != (3,) or not na > 0:
                raise ValueError("approach must be a non-zero 3-vector")
            object.__setattr__(self, "approach", frozen(a / na))

    def finger(self, name: str) -> Finger:
        for f in self.fingers:
            if f.name == name:
                return f
        raise KeyError(name)

    @property
    def finger_names(self) -> tuple[str, ...]:
        return tuple(f.name for f in self.fingers)

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(j for f in self.fingers for j in f.joint_names)

    @property
    def dof(self) -> int:
        return sum(f.chain.n for f in self.fingers)

    def describe(self) -> dict:
        """A JSON-able summary for reports."""
        return {
            "name": self.name,
            "fingers": [{"name": f.name, "joints": list(f.joint_names)} for f in self.fingers],
            "dof": self.dof,
        }


def home_positions(chain: Chain) -> FloatArray:
    """A joint vector inside every limit: the mid-range, or 0 on an unlimited side."""
    lim = chain.limits
    lo, hi = lim[:, 0], lim[:, 1]
    mid = np.where(np.isfinite(lo) & np.isfinite(hi), 0.5 * (lo + hi), 0.0)
    return np.clip(mid, lo, hi)
