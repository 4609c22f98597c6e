"""Grasp kinematics with rolling contacts (MLS ch. 5 §6.3): a hand moves a grasped object.

Fingertips are the hand's spheres; the object is a body with a chart of its
surface. The state is the object's pose g_po, the joint angles θ and each
contact's coordinates η_i = (α_fi, α_oi, ψ_i). For an object twist V(t) the
state moves by

.. math:: \\dot g_{po} = g_{po}\\hat V,\\qquad
          \\dot\\theta = \\text{coordinated motion}(G(\\eta), J_h(\\theta, x_o, \\eta), V),\\qquad
          \\dot\\eta_i = \\text{Montana}(\\eta_i, V_{l_o l_f, i}),

where the joint rates come from :func:`~graspcli.kinematics.coordination.coordinated_motion`
(MLS §5.7 Problem 6) and the relative velocity of each fingertip at its
contact follows from them (book eq. 5.40). At every grid time the grasp map
G(η) and the hand Jacobian J_h are rebuilt from the current contacts and the
grasp is tested for force closure (exact cones, :mod:`graspcli.closure`) and
manipulability (:mod:`graspcli.hands.properties`).

The check that comes with the trajectory is the contact gap: each fingertip's
contact point from forward kinematics of the integrated θ against the
object's contact point from the integrated pose and η — two routes that
agree only as long as the contact equations, the hand Jacobian and the
integration agree.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from graspcli.closure import ClosureResult, force_closure
from graspcli.contact.models import Contact, ContactModel
from graspcli.geometry.surface import ParametricSurface, PlacedChart, SphereChart, right_handed
from graspcli.hands.jacobian import contact_jacobian, hand_jacobian
from graspcli.hands.model import Finger
from graspcli.hands.placement import Placement
from graspcli.hands.properties import GraspProperties, grasp_properties
from graspcli.geometry.se3 import inverse, skew
from graspcli.kinematics.coordination import CoordinatedMotion, coordinated_motion
from graspcli.kinematics.integrate import Integration, Profile, TrajectoryStop, integrate, richardson_error
from graspcli.kinematics.montana import (LocalContact, SurfacePair, chart_edge, contact_coordinates, local_contact,
                                         montana_rates, orthonormalize)
from graspcli.typed import ArrayLike, FloatArray, frozen
from graspcli.wrench.system import WrenchSystem

TWIST_FRAMES = ("object", "palm")


@dataclass(frozen=True)
class RollingFinger:
    """A finger whose fingertip sphere touches the object at one contact.

    Attributes
    ----------
    finger : Finger
    surfaces : SurfacePair
        The fingertip sphere's chart in the fingertip frame (placed so that
        the first contact is at α_f = 0) and the object's chart.
    model : ContactModel
    mu, mu_torsion : float
    name : str or None
    """

    finger: Finger
    surfaces: SurfacePair
    model: ContactModel
    mu: float
    mu_torsion: float = 0.0
    name: str | None = None


@dataclass(frozen=True)
class RollingGrasp:
    """The fingers on the object, its torque reference point and the joint-speed bounds.

    Attributes
    ----------
    fingers : tuple of RollingFinger
        In contact order; θ is their joints concatenated in this order.
    reference_point : (3,) float
        Torque reference point (centre of mass), object frame [m].
    torque_length : float
        λ [m].
    speed_limits : (n,) float or None
        |θ̇| bounds in θ's order [rad/s or m/s]; inf where a joint has none.
    """

    fingers: tuple[RollingFinger, ...]
    reference_point: FloatArray
    torque_length: float
    speed_limits: FloatArray | None = None

    @property
    def k(self) -> int:
        return len(self.fingers)

    @property
    def offsets(self) -> tuple[int, ...]:
        out = [0]
        for f in self.fingers:
            out.append(out[-1] + f.finger.chain.n)
        return tuple(out)

    @property
    def dof(self) -> int:
        return self.offsets[-1]

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(n for f in self.fingers for n in f.finger.joint_names)

    def thetas(self, theta: FloatArray) -> list[FloatArray]:
        o = self.offsets
        return [theta[o[i]: o[i + 1]] for i in range(self.k)]


@dataclass(frozen=True)
class GraspState:
    """Object pose g_po (4, 4), joints θ (n,) and contact coordinates η (k, 5)."""

    object_pose: FloatArray
    theta: FloatArray
    eta: FloatArray

    def pack(self) -> FloatArray:
        return np.concatenate((self.object_pose[:3, 3], self.object_pose[:3, :3].ravel(), self.theta, self.eta.ravel()))

    @staticmethod
    def unpack(y: FloatArray, n: int, k: int) -> "GraspState":
        g = np.eye(4)
        g[:3, 3] = y[0:3]
        g[:3, :3] = y[3:12].reshape(3, 3)
        return GraspState(g, y[12: 12 + n], y[12 + n: 12 + n + 5 * k].reshape(k, 5))


def fingertip_chart(radius: float, direction: ArrayLike) -> PlacedChart:
    """The fingertip sphere's right-handed chart, turned so that α = (0, 0) is at ``direction``.

    ``direction`` (3,) is the unit vector from the sphere's centre to the
    contact, fingertip frame; the chart's u axis there points along the
    fingertip frame's z axis projected onto the tangent plane (x when z is
    along the direction), so the chart's poles stay a quarter turn away.
    """
    d = np.asarray(direction, dtype=float)
    d = d / np.linalg.norm(d)
    up = np.array([0.0, 0.0, 1.0]) if abs(d[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    z = up - (up @ d) * d
    z /= np.linalg.norm(z)
    # the right-handed sphere chart has c(0, 0) = ρ e_x and c_u(0, 0) ∥ e_z
    R = np.column_stack((d, np.cross(z, d), z))
    return PlacedChart(right_handed(SphereChart(radius)), R)


def start_state(fingers: Sequence[Finger], object_charts: Sequence[ParametricSurface], object_coordinates: ArrayLike,
                thetas: Sequence[ArrayLike], object_pose: ArrayLike, *, models: Sequence[tuple[ContactModel, float, float]],
                names: Sequence[str | None] | None = None, reference_point: ArrayLike = (0.0, 0.0, 0.0),
                torque_length: float = 1.0, speed_limits: ArrayLike | None = None) -> tuple[RollingGrasp, GraspState, FloatArray]:
    """The rolling grasp and its first state from where the fingers touch the object.

    Each contact is given by the object's chart coordinates α_oi and the
    finger's joints θ_i (placed by :func:`graspcli.hands.placement.place`).
    The fingertip sphere's chart is turned so that the contact is at
    α_f = (0, 0) when the fingertip touches exactly there.

    Returns
    -------
    (RollingGrasp, GraspState, gaps) — gaps (k,) [m]: how far each fingertip
    sphere is from touching its contact at the start.
    """
    g_po = np.asarray(object_pose, dtype=float)
    ao = np.asarray(object_coordinates, dtype=float).reshape(-1, 2)
    rolling, etas, gaps = [], [], []
    for i, (f, chart, th) in enumerate(zip(fingers, object_charts, thetas)):
        if not f.radius > 0:
            raise ValueError(f"finger {f.name!r}: a rolling fingertip needs a radius > 0 (a point fingertip has no surface)")
        go = chart.geometry(ao[i])
        g_pf = f.chain.forward(th)
        g_of = inverse(g_po) @ g_pf
        d = g_of[:3, :3].T @ (-go.normal[0])  # centre → contact, fingertip frame
        pair = SurfacePair(fingertip_chart(f.radius, d), chart)
        state = contact_coordinates(pair, g_of, go.point[0])
        model, mu, mut = models[i]
        rolling.append(RollingFinger(f, pair, ContactModel(model), mu, mut, None if names is None else names[i]))
        etas.append(state.eta)
        gaps.append(state.gap)
    grasp = RollingGrasp(tuple(rolling), frozen(reference_point), float(torque_length),
                         None if speed_limits is None else frozen(speed_limits))
    theta = np.concatenate([np.asarray(t, dtype=float) for t in thetas])
    return grasp, GraspState(frozen(g_po), frozen(theta), frozen(np.array(etas))), frozen(gaps)


def local_contacts(grasp: RollingGrasp, state: GraspState) -> list[LocalContact]:
    """Each contact's local geometry at ``state`` (raises ValueError at a chart's singular point)."""
    return [local_contact(rf.surfaces, eta) for rf, eta in zip(grasp.fingers, state.eta)]


def grasp_at(grasp: RollingGrasp, state: GraspState,
             local: list[LocalContact] | None = None) -> tuple[WrenchSystem, dict[int, FloatArray], FloatArray]:
    """(system with G(η), contact Jacobians, J_h(θ, x_o, η)) at ``state``.

    Contacts are the object's contact points with inward normals; their
    frames follow the contract's tangent rule, as every grasp map of graspcli.
    """
    contacts = []
    for rf, loc in zip(grasp.fingers, local if local is not None else local_contacts(grasp, state)):
        go = loc.object
        contacts.append(Contact(go.point[0], go.inward_normal[0], rf.model, rf.mu, rf.mu_torsion, name=rf.name))
    system = WrenchSystem(tuple(contacts), np.zeros(6), grasp.reference_point, grasp.torque_length)
    jac = {}
    for i, (rf, th) in enumerate(zip(grasp.fingers, grasp.thetas(state.theta))):
        pl = Placement(i, rf.finger, th, np.zeros(3), 0.0, "rolling")
        jac[i] = contact_jacobian(pl, contacts[i], state.object_pose)
    return system, jac, hand_jacobian(system, jac)


def body_twist_of(twist: FloatArray, frame: str, object_pose: FloatArray) -> FloatArray:
    """The object's body twist from a twist given in ``frame`` (``object``, or ``palm``: both parts in palm axes)."""
    if frame == "object":
        return twist
    R = object_pose[:3, :3]
    return np.concatenate((R.T @ twist[:3], R.T @ twist[3:]))


@dataclass(frozen=True)
class Instant:
    """The grasp's kinematics at one state: what the joints do and how each contact moves.

    Attributes
    ----------
    system : WrenchSystem
    jacobians : dict of (6, n_i) float
    hand_jacobian : (m, n) float
    motion : CoordinatedMotion
    relative : (k, 6) float
        Each fingertip's velocity relative to the object at its contact, in
        the finger's contact frame [vx, vy, vz, ωx, ωy, ωz].
    eta_rates : (k, 5) float
    pose_rate : (4, 4) float
        ġ_po.
    """

    system: WrenchSystem
    jacobians: dict
    hand_jacobian: FloatArray
    motion: CoordinatedMotion
    relative: FloatArray
    eta_rates: FloatArray
    pose_rate: FloatArray


def instant(grasp: RollingGrasp, state: GraspState, twist: ArrayLike, *, max_scale: bool = True,
            local: list[LocalContact] | None = None) -> Instant:
    """Coordinated motion (MLS Problem 6) and the contacts' rates for body twist ``twist`` (6,).

    ``local`` are the contacts' local geometries at ``state`` when already known.

    Raises
    ------
    ValueError
        At a singular point of a chart or of a relative curvature.
    """
    V = np.asarray(twist, dtype=float)
    local = local if local is not None else local_contacts(grasp, state)
    system, jac, Jh = grasp_at(grasp, state, local)
    motion = coordinated_motion(system, Jh, V, grasp.speed_limits, max_scale=max_scale)
    ref = grasp.reference_point
    rel, rates = np.zeros((grasp.k, 6)), np.zeros((grasp.k, 5))
    for i, th_dot in enumerate(grasp.thetas(motion.joint_rates)):
        p = system.contacts[i].position
        tip = jac[i] @ th_dot  # the finger's point at the contact and ω, object axes
        obj = np.concatenate((V[:3] + np.cross(V[3:], p - ref), V[3:]))
        F = local[i].frame
        d = tip - obj
        rel[i] = np.concatenate((F.T @ d[:3], F.T @ d[3:]))
        rates[i] = montana_rates(local[i], rel[i])
    R = state.object_pose[:3, :3]
    dg = np.zeros((4, 4))
    dg[:3, :3] = R @ skew(V[3:])
    dg[:3, 3] = R @ (V[:3] - np.cross(V[3:], ref))  # the frame origin's velocity from the COM's
    return Instant(system, jac, Jh, motion, frozen(rel), frozen(rates), frozen(dg))


@dataclass(frozen=True)
class Snapshot:
    """The grasp at one grid time, with its Table 5.4 verdicts and the contact check.

    Attributes
    ----------
    time : float [s]
    state : GraspState
    instant : Instant
    closure : ClosureResult
    properties : GraspProperties
    gap : (k,) float
        Fingertip contact point (forward kinematics, η) to the object's contact point (pose, η) [m].
    misalignment : (k,) float
        Angle between the fingertip normal and the object's reversed normal [rad].
    """

    time: float
    state: GraspState
    instant: Instant
    closure: ClosureResult
    properties: GraspProperties
    gap: FloatArray
    misalignment: FloatArray


def contact_check(grasp: RollingGrasp, state: GraspState,
                  local: list[LocalContact] | None = None) -> tuple[FloatArray, FloatArray]:
    """(gap [m], misalignment [rad]) per contact: do the fingertips still touch the object at η?"""
    gaps, angles = np.zeros(grasp.k), np.zeros(grasp.k)
    g_po = state.object_pose
    local = local if local is not None else local_contacts(grasp, state)
    for i, (rf, th, loc) in enumerate(zip(grasp.fingers, grasp.thetas(state.theta), local)):
        g_pf = rf.finger.chain.forward(th)
        gf, go = loc.finger, loc.object
        pf = g_pf[:3, :3] @ gf.point[0] + g_pf[:3, 3]
        po = g_po[:3, :3] @ go.point[0] + g_po[:3, 3]
        gaps[i] = np.linalg.norm(pf - po)
        c = -(g_pf[:3, :3] @ gf.normal[0]) @ (g_po[:3, :3] @ go.normal[0])
        angles[i] = np.arccos(np.clip(c, -1.0, 1.0))
    return gaps, angles


def snapshot(grasp: RollingGrasp, state: GraspState, twist: ArrayLike, time: float = 0.0) -> Snapshot:
    """Everything reported at one grid time: coordination, force closure, Table 5.4, the contact check."""
    local = local_contacts(grasp, state)
    ins = instant(grasp, state, twist, local=local)
    fc = force_closure(ins.system)
    props = grasp_properties(ins.system, ins.hand_jacobian, (fc.margin, fc.internal_force))
    gap, mis = contact_check(grasp, state, local)
    return Snapshot(float(time), state, ins, fc, props, gap, mis)


@dataclass(frozen=True)
class GraspTrajectory:
    """A grasped object moved along a twist profile.

    Attributes
    ----------
    snapshots : tuple of Snapshot
        One per grid time reached.
    method, order, step, steps : the integration
    error_estimate : (N, d) float or None
        Step-doubling estimate of the state's integration error (layout of
        :meth:`GraspState.pack`).
    stopped : str or None
        Why the motion ended before the profile did.
    """

    snapshots: tuple[Snapshot, ...]
    method: str
    order: int
    step: float
    steps: int
    error_estimate: FloatArray | None
    stopped: str | None


def _limits_problem(grasp: RollingGrasp, state: GraspState) -> str | None:
    for rf, th in zip(grasp.fingers, grasp.thetas(state.theta)):
        lim = rf.finger.chain.limits
        for name, t, (lo, hi) in zip(rf.finger.joint_names, th, lim):
            if t < lo or t > hi:
                return f"joint {name!r} leaves its limits [{lo:g}, {hi:g}] (θ = {t:.6g})"
    return _edges(grasp, state)


def _edges(grasp: RollingGrasp, state: GraspState, local: list[LocalContact] | None = None) -> str | None:
    for i, (rf, eta) in enumerate(zip(grasp.fingers, state.eta)):
        edge = chart_edge(rf.surfaces, eta, None if local is None else local[i])
        if edge is not None:
            return f"contact {i}: {edge}"
    return None


def motion_problem(grasp: RollingGrasp, motion: CoordinatedMotion) -> str | None:
    """Why the hand cannot follow the twist of ``motion`` (one line), or None when it can."""
    if motion.feasible:
        return None
    if not motion.direction_feasible:
        return (f"the hand cannot follow the object twist: G^T V leaves R(J_h) (relative residual "
                f"{motion.direction_residual:.3g}; the grasp is not manipulable in this direction)")
    names = [grasp.joint_names[j] for j in motion.at_limit]
    scale = "" if motion.max_scale is None else f" (at most {motion.max_scale:.3g} of the twist fits)"
    return (f"the hand cannot follow the object twist within its joint-speed limits: relative residual "
            f"{motion.relative_residual:.3g}{scale}; at their limit: {', '.join(names)}")


def _run(grasp: RollingGrasp, state0: GraspState, profile: Profile, step: float, method: str, frame: str,
         refine: int, keep: list | None) -> Integration:
    n, k = grasp.dof, grasp.k

    def rate(t: float, y: FloatArray, u: FloatArray) -> FloatArray:
        s = GraspState.unpack(y, n, k)
        try:
            local = local_contacts(grasp, s)
            edge = _edges(grasp, s, local)  # every stage: a step must not cross a chart's edge or pole
            if edge is None:
                ins = instant(grasp, s, body_twist_of(u, frame, s.object_pose), max_scale=False, local=local)
        except ValueError as exc:
            edge = str(exc)
        if edge is not None:
            raise TrajectoryStop(f"at t = {t:.6g} s: {edge}")
        return np.concatenate((ins.pose_rate[:3, 3], ins.pose_rate[:3, :3].ravel(), ins.motion.joint_rates,
                               ins.eta_rates.ravel()))

    def project(y: FloatArray) -> FloatArray:
        y = y.copy()
        y[3:12] = orthonormalize(y[3:12].reshape(3, 3)).ravel()
        return y

    def check(t: float, y: FloatArray) -> None:
        s = GraspState.unpack(y, n, k)
        V = body_twist_of(profile.at(t), frame, s.object_pose)
        problem = _limits_problem(grasp, s)
        if problem is None:
            try:
                if keep is not None:
                    snap = snapshot(grasp, s, V, t)
                    keep.append(snap)
                    motion = snap.instant.motion
                else:
                    motion = instant(grasp, s, V, max_scale=False).motion
            except ValueError as exc:
                problem = str(exc)
            else:
                problem = motion_problem(grasp, motion)
        if problem is not None:
            raise TrajectoryStop(f"at t = {t:.6g} s: {problem}")

    return integrate(rate, state0.pack(), profile, step, method, refine=refine, project=project, check=check)


def move_object(grasp: RollingGrasp, state0: GraspState, profile: Profile, step: float, method: str = "rk4", *,
                twist_frame: str = "object", estimate_error: bool = True) -> GraspTrajectory:
    """Move the grasped object along the twist ``profile`` ((K, 6) knots [m/s, rad/s]) with rolling fingertips.

    The motion stops at the first grid time where the hand cannot follow
    the twist (infeasible coordination), a joint leaves its position limits,
    or a contact leaves a chart; that time's snapshot is kept.
    """
    if twist_frame not in TWIST_FRAMES:
        raise ValueError(f"twist_frame: expected one of {', '.join(TWIST_FRAMES)}, got {twist_frame!r}")
    snaps: list[Snapshot] = []
    run = _run(grasp, state0, profile, step, method, twist_frame, 1, snaps)
    est = None
    if estimate_error and run.steps:
        fine = _run(grasp, state0, profile, step, method, twist_frame, 2, None)
        est = richardson_error(run, fine)
    return GraspTrajectory(tuple(snaps), run.method, run.order, float(step), run.steps,
                           None if est is None else frozen(est), run.stopped)
