"""Serial chains in product-of-exponentials form: forward kinematics and Jacobians.

A finger is ``g(θ) = e^{ξ̂₁θ₁} ⋯ e^{ξ̂ₙθₙ} g(0)`` (MLS eq. 3.3) with every
twist ξⱼ and the fingertip frame g(0) given in the palm frame at θ = 0.
URDF chains are converted to this form once, when they are read.
"""
from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

import numpy as np

from graspcli.geometry.se3 import adjoint, inverse, twist_exp
from graspcli.tol import ROTATION_ATOL, UNIT_AXIS_TOL
from graspcli.typed import ArrayLike, FloatArray, frozen


class JointType(str, Enum):
    """One-degree-of-freedom joints a finger may have."""

    REVOLUTE = "revolute"
    PRISMATIC = "prismatic"


@dataclass(frozen=True)
class Joint:
    """One joint of a chain.

    Parameters
    ----------
    name : str
    kind : JointType
    twist : (6,) float
        Unit twist [v; ω] in the palm frame at θ = 0: ‖ω‖ = 1 (revolute) or
        ω = 0, ‖v‖ = 1 (prismatic).
    lower, upper : float
        Position limits [rad or m]; ±inf when the joint has none.
    max_torque : float
        |τ| ≤ max_torque [N·m for revolute, N for prismatic joints].
    """

    name: str
    kind: JointType
    twist: FloatArray
    lower: float = -np.inf
    upper: float = np.inf
    max_torque: float = np.inf

    def __post_init__(self) -> None:
        xi = np.asarray(self.twist, dtype=float)
        if xi.shape != (6,) or not np.all(np.isfinite(xi)):
            raise ValueError(f"joint {self.name!r}: twist must be a finite 6-vector")
        kind = JointType(self.kind)
        w = np.linalg.norm(xi[3:])
        if kind is JointType.REVOLUTE and abs(w - 1.0) > UNIT_AXIS_TOL:
            raise ValueError(f"joint {self.name!r}: a revolute twist needs a unit axis, got |ω| = {w:g}")
        if kind is JointType.PRISMATIC and (w != 0.0 or abs(np.linalg.norm(xi[:3]) - 1.0) > UNIT_AXIS_TOL):
            raise ValueError(f"joint {self.name!r}: a prismatic twist is [unit v; 0]")
        if not self.lower <= self.upper:
            raise ValueError(f"joint {self.name!r}: lower limit {self.lower:g} exceeds upper limit {self.upper:g}")
        if not self.max_torque > 0:
            raise ValueError(f"joint {self.name!r}: max_torque must be positive, got {self.max_torque:g}")
        object.__setattr__(self, "twist", frozen(xi))
        object.__setattr__(self, "kind", kind)
        object.__setattr__(self, "lower", float(self.lower))
        object.__setattr__(self, "upper", float(self.upper))
        object.__setattr__(self, "max_torque", float(self.max_torque))


@dataclass(frozen=True)
class Chain:
    """A serial chain from the palm to a fingertip frame.

    Parameters
    ----------
    joints : tuple of Joint
        In order from the palm outwards.
    home : (4, 4) float
        Fingertip frame in the palm frame at θ = 0 (its origin is the centre of
        the fingertip sphere) [m].
    """

    joints: tuple[Joint, ...]
    home: FloatArray

    def __post_init__(self) -> None:
        g = np.asarray(self.home, dtype=float)
        if g.shape != (4, 4) or not np.allclose(g[:3, :3].T @ g[:3, :3], np.eye(3), atol=ROTATION_ATOL):
            raise ValueError("home: expected a (4, 4) rigid transform")
        object.__setattr__(self, "joints", tuple(self.joints))
        object.__setattr__(self, "home", frozen(g))

    @property
    def n(self) -> int:
        """Number of joints."""
        return len(self.joints)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(j.name for j in self.joints)

    @property
    def limits(self) -> FloatArray:
        """(n, 2) position limits [lower, upper] [rad or m]."""
        return np.array([[j.lower, j.upper] for j in self.joints]).reshape(-1, 2)

    @property
    def max_torques(self) -> FloatArray:
        """(n,) torque limits [N·m or N]."""
        return np.array([j.max_torque for j in self.joints])

    def _check(self, theta: ArrayLike) -> FloatArray:
        th = np.asarray(theta, dtype=float).reshape(-1)
        if th.size != self.n:
            raise ValueError(f"expected {self.n} joint values, got {th.size}")
        return th

    def _products(self, theta: ArrayLike) -> list[FloatArray]:
        """[I, e^{ξ̂₁θ₁}, e^{ξ̂₁θ₁}e^{ξ̂₂θ₂}, …] (n + 1 poses)."""
        th = self._check(theta)
        out = [np.eye(4)]
        for j, t in zip(self.joints, th):
            out.append(out[-1] @ twist_exp(j.twist, t))
        return out

    def link_motion(self, theta: ArrayLike, j: int) -> FloatArray:
        """e^{ξ̂₁θ₁} ⋯ e^{ξ̂ⱼθⱼ} (4, 4): how the link after joint j has moved from θ = 0.

        A point fixed to that link at x (palm frame, θ = 0) is at
        ``link_motion(θ, j) @ x``; j = 0 is the palm itself (the identity).
        """
        if not 0 <= int(j) <= self.n:
            raise ValueError(f"link index {j} outside 0..{self.n}")
        return self._products(theta)[int(j)]

    def forward(self, theta: ArrayLike) -> FloatArray:
        """Fingertip frame g(θ) (4, 4) in the palm frame."""
        return self._products(theta)[-1] @ self.home

    def spatial_jacobian(self, theta: ArrayLike) -> FloatArray:
        """J^s(θ) (6, n): column j is Ad_{e^{ξ̂₁θ₁}⋯e^{ξ̂ⱼ₋₁θⱼ₋₁}} ξⱼ (MLS eq. 3.55).

        ``J^s θ̇ = (ġ g⁻¹)^∨``, the fingertip's spatial twist [v; ω] in the palm frame.
        """
        prods = self._products(theta)
        J = np.zeros((6, self.n))
        for j, joint in enumerate(self.joints):
            J[:, j] = adjoint(prods[j]) @ joint.twist
        return J

    def body_jacobian(self, theta: ArrayLike) -> FloatArray:
        """J^b(θ) = Ad_{g(θ)⁻¹} J^s(θ) (6, n): the twist in the fingertip frame (MLS eq. 3.54)."""
        return adjoint(inverse(self.forward(theta))) @ self.spatial_jacobian(theta)

    def tip_jacobian(self, theta: ArrayLike) -> FloatArray:
        """(3, n) velocity of the fingertip sphere centre in the palm frame [m per rad or m]."""
        J = self.spatial_jacobian(theta)
        p = self.forward(theta)[:3, 3]
        return J[:3] + np.cross(J[3:].T, p).T

    def tip_and_jacobian(self, theta: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """(p (3,), :meth:`tip_jacobian` (3, n)) from one pass over the joints."""
        prods = self._products(theta)
        p = (prods[-1] @ self.home)[:3, 3]
        J = np.zeros((3, self.n))
        for j, joint in enumerate(self.joints):
            g = prods[j]
            R = g[:3, :3]
            w = R @ joint.twist[3:]
            J[:, j] = R @ joint.twist[:3] + _cross(g[:3, 3], w) + _cross(w, p)
        return p, J


def _cross(a: FloatArray, b: FloatArray) -> FloatArray:
    """a × b of two 3-vectors (np.cross costs microseconds of axis handling per call)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])
