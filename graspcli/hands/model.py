"""Hand records: fingers (a chain plus its fingertip and hardware limits) and hands."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspcli.contact.models import ContactModel
from graspcli.hands.bodies import CollisionBody
from graspcli.hands.chain import Chain
from graspcli.typed import ArrayLike, FloatArray, frozen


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
        The pre-grasp opening [rad or m], within the limits; None: found
        from the limits and kinematics when the finger is part of a gripper
        (:func:`graspcli.hands.gripper.widest_opening`).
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

        The given opening, else the lower joint limits: where the widest
        opening search of :func:`graspcli.hands.gripper.widest_opening` starts
        (and what it keeps unless something is wider); calling it checks that
        the finger's joints have lower limits.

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
class Coupling:
    """A coupled (URDF ``<mimic>``) joint: θ_joint = multiplier · θ_master + offset.

    ``master`` is an actuated joint of the same hand (possibly on another
    finger, as a parallel gripper's second jaw follows the first); mimic
    chains are resolved to their actuated joint when the hand is read.
    """

    joint: str
    master: str
    multiplier: float = 1.0
    offset: float = 0.0

    def __post_init__(self) -> None:
        if self.joint == self.master:
            raise ValueError(f"joint {self.joint!r} cannot mimic itself")
        for key in ("multiplier", "offset"):
            v = float(getattr(self, key))
            if not np.isfinite(v):
                raise ValueError(f"joint {self.joint!r}: mimic {key} must be finite, got {v:g}")
            object.__setattr__(self, key, v)


@dataclass(frozen=True)
class Hand:
    """A multifingered hand: fingers in file order, all in the palm frame.

    ``joint_names`` is the hand's joint order (fingers in order, joints from
    the palm outwards): the order of every joint vector the kinematics uses.
    ``couplings`` are its coupled (mimic) joints; the others are the
    ``actuated_names``, the order of every set-point vector the profile
    writes (the same as ``joint_names`` for a hand without couplings).
    ``bodies`` are the palm's collision bodies; ``approach`` the palm-frame
    direction in which the hand moves towards an object (None: derived from
    the fingers, see :mod:`graspcli.hands.gripper`).

    With couplings every finger's joint vector is an affine function of the
    actuated joints q: θ = E q + o (:meth:`coupling_map`), so a Jacobian J
    over θ becomes J E over q (a coupled joint's column folded into its
    master's, times the multiplier), and torques on the actuators are
    Eᵀ τ.
    """

    name: str
    fingers: tuple[Finger, ...]
    bodies: tuple[CollisionBody, ...] = ()
    approach: FloatArray | None = None
    couplings: tuple[Coupling, ...] = ()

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
        couplings = tuple(self.couplings)
        coupled = [c.joint for c in couplings]
        if len(set(coupled)) != len(coupled):
            raise ValueError("a joint mimics at most one other joint")
        for c in couplings:
            if c.joint not in joints:
                raise ValueError(f"coupled joint {c.joint!r} is on no finger of the hand")
            if c.master not in joints:
                raise ValueError(f"joint {c.joint!r} mimics {c.master!r}, which is on no finger of the hand")
            if c.master in coupled:
                raise ValueError(f"joint {c.joint!r} mimics {c.master!r}, itself coupled: resolve the chain to its actuated joint")
        object.__setattr__(self, "couplings", couplings)
        if couplings:
            lim = self.actuated_limits()
            empty = [n for n, (lo, hi) in zip(self.actuated_names, lim) if not lo <= hi]
            if empty:
                raise ValueError(f"joint {empty[0]!r}: no value within its limits keeps its coupled joints within theirs")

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
        """Degrees of freedom: the actuated joints (all joints without couplings)."""
        return len(self.actuated_names)

    @property
    def actuated_names(self) -> tuple[str, ...]:
        """The joints that are not coupled to another, in the hand's joint order."""
        coupled = {c.joint for c in self.couplings}
        return tuple(j for j in self.joint_names if j not in coupled)

    def coupling(self, joint: str) -> Coupling | None:
        """The coupling of ``joint`` (None for an actuated joint)."""
        for c in self.couplings:
            if c.joint == joint:
                return c
        return None

    def coupling_map(self, finger: Finger | str) -> tuple[FloatArray, FloatArray]:
        """(E (n_f, n_a), o (n_f,)) with the finger's θ = E q + o for the actuated joints q.

        Row j of E is the unit vector of the joint itself when it is actuated,
        else its multiplier in its master's column.
        """
        f = self.finger(finger) if isinstance(finger, str) else finger
        act = {n: k for k, n in enumerate(self.actuated_names)}
        E = np.zeros((f.chain.n, len(act)))
        o = np.zeros(f.chain.n)
        for j, name in enumerate(f.joint_names):
            c = self.coupling(name)
            if c is None:
                E[j, act[name]] = 1.0
            else:
                E[j, act[c.master]] = c.multiplier
                o[j] = c.offset
        return E, o

    def joint_values(self, q: ArrayLike) -> dict[str, FloatArray]:
        """Every finger's joint values θ (finger name → (n_f,)) for the actuated joints q (n_a,)."""
        q = np.asarray(q, dtype=float).reshape(-1)
        if q.size != self.dof:
            raise ValueError(f"expected {self.dof} actuated joint values, got {q.size}")
        out = {}
        for f in self.fingers:
            E, o = self.coupling_map(f)
            out[f.name] = E @ q + o
        return out

    def actuated_limits(self) -> FloatArray:
        """(n_a, 2) position limits of the actuated joints, their coupled joints' limits included.

        A coupled joint's lo ≤ m q + o ≤ hi bounds its master q to
        [(lo − o)/m, (hi − o)/m] (the ends swapped for m < 0); the master's
        limits are its own intersected with every such interval. A coupled
        joint with m = 0 does not bound its master (its fixed value is
        checked against its limits when the hand is read).
        """
        names = self.actuated_names
        lim = {j.name: [j.lower, j.upper] for f in self.fingers for j in f.chain.joints}
        out = np.array([lim[n] for n in names], dtype=float).reshape(-1, 2)
        idx = {n: k for k, n in enumerate(names)}
        for c in self.couplings:
            lo, hi = lim[c.joint]
            m, off = c.multiplier, c.offset
            if m == 0.0:
                continue
            a, b = (lo - off) / m, (hi - off) / m
            a, b = (a, b) if m > 0 else (b, a)
            k = idx[c.master]
            out[k, 0] = max(out[k, 0], a)
            out[k, 1] = min(out[k, 1], b)
        return out

    def describe(self) -> dict:
        """A JSON-able summary for reports."""
        return {
            "name": self.name,
            "fingers": [{"name": f.name, "joints": list(f.joint_names)} for f in self.fingers],
            "dof": self.dof,
        }


def mid_range(limits: ArrayLike) -> FloatArray:
    """(n,) a joint vector inside every limit of ``limits`` (n, 2) [rad or m]: the mid-range, or 0 on an unlimited side.

    The mid-range is taken only where both limits are finite (a ``continuous`` joint's
    ±inf would give inf − inf); the result is then clipped into [lo, hi].
    """
    lim = np.asarray(limits, dtype=float).reshape(-1, 2)
    lo, hi = lim[:, 0], lim[:, 1]
    both = np.isfinite(lo) & np.isfinite(hi)
    mid = np.zeros(len(lim))
    mid[both] = 0.5 * (lo[both] + hi[both])
    return np.clip(mid, lo, hi)


def home_positions(chain: Chain) -> FloatArray:
    """A joint vector inside every limit: the mid-range, or 0 on an unlimited side."""
    return mid_range(chain.limits)
