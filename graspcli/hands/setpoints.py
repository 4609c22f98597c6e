"""Hardware set-points of a grasp and their margins to every limit of the hand.

For finger i on contact i with contact coordinates x_i: the force f_i and
moment m_i it applies to the object (object frame, moment about the contact
point: mn·n for soft contacts), the same in the fingertip frame, the joint
torques τ_i = J_iᵀ[f_i; m_i] (:func:`graspcli.forces.limits.joint_torques`,
the formulation the force program limits), and the margins

* torque: max_torque − |τ_ij| per joint [N·m or N],
* force: max_force − ‖f_i‖ [N],
* friction: the cone depth of x_i [N] (how much the load may grow before slip),
* joint position: distance of θ_ij to its nearer limit [rad or m] (None: unlimited).

For a hand with coupled (mimic) joints the set-points are those of the
actuated joints only: θ = E q + o per finger (:meth:`Hand.coupling_map`),
so the torque on actuated joint a is the folded τ_a = Σ_i (E_iᵀ τ_i)_a over
every finger its coupled joints drive, and each actuated joint is listed
by the finger it is on when that finger makes a contact, else by the
first finger making a contact that moves with it. The coupled joints'
positions are listed with their coupling (``coupled``), derived.

A set-point is within the hand's limits when no margin is negative. Torque
and force limits enter the force program shrunk by LIMIT_BACKOFF, so a
solution at one of them keeps a margin ≥ 0. The friction cone is the
foundation's exact cone, met to the solver's accuracy: a cone depth within
CONE_FEAS_TOL of the mean normal force below 0 is the boundary itself (the
solvers accept exactly these points as ``optimal``) and is written as a
margin of 0; anything deeper outside is a slip.
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from graspcli.contact.cones import cone_depth, friction_use
from graspcli.forces.limits import joint_torques
from graspcli.hands.placement import Placement
from graspcli.tol import CONE_FEAS_TOL, UNLOADED_RTOL
from graspcli.typed import ArrayLike, FloatArray
from graspcli.wrench.system import WrenchSystem


@dataclass(frozen=True)
class FingerSetpoint:
    """What one finger must do, and how far that is from each of its limits."""

    finger: str
    contact: int
    joint_names: tuple[str, ...]
    joint_positions: FloatArray
    joint_torques: FloatArray
    force_object: FloatArray
    moment_object: FloatArray
    force_fingertip: FloatArray
    moment_fingertip: FloatArray
    torque_margin: FloatArray
    force_norm: float
    force_margin: float
    friction_margin: float
    friction_use: float
    position_margin: FloatArray
    coupled: tuple[tuple[str, str, float, float, float], ...] = ()

    def violations(self) -> list[str]:
        """One line per limit this set-point breaks (empty when within every limit)."""
        out = []
        for name, tau, mg in zip(self.joint_names, self.joint_torques, self.torque_margin):
            if mg < 0:
                out.append(f"joint {name!r} needs torque {tau:.6g}, beyond its limit by {-mg:.3g}")
        if self.force_margin < 0:
            out.append(f"finger {self.finger!r} needs a force of {self.force_norm:.6g} N, beyond max_force by {-self.force_margin:.3g} N")
        if self.friction_margin < 0:
            out.append(f"finger {self.finger!r} slips: its force is {-self.friction_margin:.3g} N outside the friction cone")
        for name, th, mg in zip(self.joint_names, self.joint_positions, self.position_margin):
            if mg < 0:
                out.append(f"joint {name!r} at {th:.6g} is outside its position limits by {-mg:.3g}")
        return out


def actuated_torques(hand, placements: Sequence[Placement], taus: Mapping[int, FloatArray]) -> FloatArray:
    """τ_a = Σ_i E_iᵀ τ_i (n_a,): the torques on the hand's actuated joints [N·m or N]."""
    out = np.zeros(hand.dof)
    for pl in placements:
        E, _ = hand.coupling_map(pl.finger)
        out += E.T @ np.asarray(taus[pl.contact], dtype=float)
    return out


def actuated_listing(hand, placements: Sequence[Placement]) -> dict[str, tuple[int, float]]:
    """Actuated joint → (index of the placement that lists it, its value [rad or m]).

    The finger the joint is on, when placed; else the first placed finger
    with a coupled joint of non-zero multiplier on it (the value then
    derived through the inverse map).
    """
    out: dict[str, tuple[int, float]] = {}
    for k, pl in enumerate(placements):
        for name, v in zip(pl.finger.joint_names, pl.theta):
            if hand.coupling(name) is None:
                out[name] = (k, float(v))
    for k, pl in enumerate(placements):
        for name, v in zip(pl.finger.joint_names, pl.theta):
            c = hand.coupling(name)
            if c is not None and c.master not in out and c.multiplier != 0.0:
                out[c.master] = (k, (float(v) - c.offset) / c.multiplier)
    return out


def finger_setpoints(system: WrenchSystem, placements: Sequence[Placement], jacobians: Mapping[int, FloatArray],
                     object_pose: FloatArray, x: ArrayLike, hand=None) -> list[FingerSetpoint]:
    """Set-points of every placed finger for the stacked contact coordinates ``x`` (m,).

    With a ``hand`` that has coupled joints, each finger's joint set-points
    are those of the actuated joints it lists (see the module docstring).
    """
    x = np.asarray(x, dtype=float)
    taus = joint_torques(system, jacobians, x)
    coupled = hand is not None and bool(hand.couplings)
    if coupled:
        tau_a = actuated_torques(hand, placements, taus)
        listing = actuated_listing(hand, placements)
        act = {n: k for k, n in enumerate(hand.actuated_names)}
        lim_a = hand.actuated_limits()
        max_t = {j.name: j.max_torque for f in hand.fingers for j in f.chain.joints}
    forces = system.contact_forces(x)
    blocks = system.blocks(x)
    fn = x[system.normal_indices]
    unloaded = UNLOADED_RTOL * max(float(np.max(fn, initial=0.0)), 1e-300)
    at_boundary = friction_tolerance(system, x)
    R_po = object_pose[:3, :3]
    out = []
    for pl in placements:
        i = pl.contact
        c = system.contacts[i]
        f = forces[i]
        mom = (blocks[i][3] * c.normal) if c.model.has_torsion else np.zeros(3)
        R_pt = pl.finger.chain.forward(pl.theta)[:3, :3]
        R_to = R_pt.T @ R_po  # object frame → fingertip frame
        tau = taus[i]
        norm = float(np.linalg.norm(f))
        depth = cone_depth(c, blocks[i])
        if -at_boundary <= depth < 0:
            depth = 0.0  # on the cone's boundary, to the solver's accuracy
        names, theta, margin_t, margin_p, links = pl.finger.joint_names, np.asarray(pl.theta, dtype=float), None, pl.position_margin, ()
        if coupled:
            k = placements.index(pl)
            names = tuple(n for n in hand.actuated_names if listing.get(n, (-1,))[0] == k)
            theta = np.array([listing[n][1] for n in names])
            tau = np.array([tau_a[act[n]] for n in names])
            margin_t = np.array([max_t[n] for n in names]) - np.abs(tau)
            lim = lim_a[[act[n] for n in names]].reshape(-1, 2)
            margin_p = np.minimum(theta - lim[:, 0], lim[:, 1] - theta)
            links = tuple((n, cp.master, cp.multiplier, cp.offset, float(v)) for n, v in zip(pl.finger.joint_names, pl.theta)
                          if (cp := hand.coupling(n)) is not None)
        else:
            margin_t = pl.finger.chain.max_torques - np.abs(tau)
        out.append(FingerSetpoint(
            finger=pl.finger.name, contact=i, joint_names=names,
            joint_positions=theta, joint_torques=tau,
            force_object=f, moment_object=mom, force_fingertip=R_to @ f, moment_fingertip=R_to @ mom,
            torque_margin=margin_t,
            force_norm=norm, force_margin=pl.finger.max_force - norm,
            friction_margin=depth, friction_use=friction_use(c, blocks[i], unloaded),
            position_margin=margin_p, coupled=links,
        ))
    return out


def friction_tolerance(system: WrenchSystem, x: ArrayLike) -> float:
    """The cone-depth rounding a force solution is allowed [N] (as the solvers accept it)."""
    fn = np.asarray(x, dtype=float)[system.normal_indices]
    return CONE_FEAS_TOL * max(float(np.mean(np.abs(fn))), 1e-300)
