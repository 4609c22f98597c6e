"""Trajectories of two surfaces in contact under a relative-velocity profile, with their evidence.

The state integrated is η (Montana's equations, :mod:`graspcli.kinematics.montana`),
the arc lengths the contact point travels on each surface, ``ṡ_f = ‖M_f α̇_f‖``
and ``ṡ_o = ‖M_o α̇_o‖``, and — independently of the contact equations — the
finger's pose relative to the object, ``ġ_of = g_of V̂^b`` with the body
twist that the relative velocity asks for. Two checks come with every
trajectory:

* ``pose_error``: the integrated pose against the pose the surfaces must have
  to touch at η (:func:`~graspcli.kinematics.montana.contact_pose`). Montana's
  equations are the condition for these to agree, so the gap is the
  integration error, O(h^p); a wrong contact equation shows as O(1).
* ``error_estimate``: step doubling (Richardson) on η.

Both are held against tolerances (:class:`Accuracy`): a position error beyond
``ROLLING_POSITION_RTOL`` of the bodies' length scale (the smallest radius of
curvature of either surface at the start contact) or an angle error beyond
``ROLLING_ANGLE_TOL`` means the fixed-step integration is not accurate (too
long a step for the rates asked for, or diverged), however far it got.

The relative curvature ``K_f + K̃_o`` is the second-order gap between the
surfaces near the contact: where it is not positive semidefinite (a ball too
big for the saddle of a torus) the bodies interpenetrate around the contact
point. Montana's equations do not need it (only that it is invertible), so the
motion is integrated as asked and :class:`Interpenetration` records where.

Rolling only (no sliding, v = 0) keeps ``s_f = s_o`` (MLS's corollary: the
contact point moves the same distance on both surfaces); with no spin either,
``ψ̇ = T_f M_f α̇_f + T_o M_o α̇_o``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspcli.kinematics.integrate import Integration, Profile, TrajectoryStop, integrate, richardson_error
from graspcli.kinematics.montana import (LocalContact, SurfacePair, body_twist, chart_edge, contact_pose, contact_rates,
                                         local_contact, montana_rates, orthonormalize, rigid_rate, rotation_angle)
from graspcli.tol import RELATIVE_CURVATURE_RCOND
from graspcli.typed import ArrayLike, FloatArray, frozen

# state layout: η (5), s_f, s_o, R_of (9, row-major), p_of (3)
_ETA, _ARC, _ROT, _POS = slice(0, 5), slice(5, 7), slice(7, 16), slice(16, 19)

#: A rolling trajectory's position errors (the integrated pose against the pose η implies, and the step-doubling
#: estimate of how far the contact point is off on either surface) must stay within this fraction of the bodies'
#: length scale. The shipped rk4 examples keep 1e-8 of it, and the coarsest steps worth reporting 1e-4 to 1e-5;
#: 1e-3 (20 µm on a 2 cm fingertip) is the first error that shows in a drawing or a
#: hardware set-point, and a diverged run (1e13 m on a 2 cm ball) is off by far more.
ROLLING_POSITION_RTOL = 1e-3

#: The same for angles [rad]: the pose's rotation error and the estimate of ψ's error (1e-3 rad = 0.06°).
ROLLING_ANGLE_TOL = 1e-3


@dataclass(frozen=True)
class Accuracy:
    """A rolling trajectory's integration errors against their tolerances.

    Attributes
    ----------
    length : float
        Length scale ℓ: the smallest radius of curvature of either surface at the start contact [m].
    position_tolerance, angle_tolerance : float
        ``ROLLING_POSITION_RTOL·ℓ`` [m] and ``ROLLING_ANGLE_TOL`` [rad].
    position_error, angle_error : float
        The largest position [m] and angle [rad] error along the trajectory, of the pose check and of the
        error estimate (its chart coordinates as arc lengths on each surface, ‖M δα‖); inf when not finite.
    exceeded_at : float or None
        First grid time [s] where either error exceeds its tolerance (None: never).
    """

    length: float
    position_tolerance: float
    angle_tolerance: float
    position_error: float
    angle_error: float
    exceeded_at: float | None

    @property
    def within(self) -> bool:
        return self.exceeded_at is None

    def message(self) -> str | None:
        """The warning of an inaccurate trajectory, or None."""
        if self.within:
            return None
        return (f"rolling: the integration error exceeds its tolerance from t = {self.exceeded_at:.6g} s "
                f"(position error {self.position_error:.3g} m, tolerance {self.position_tolerance:.3g} m; "
                f"angle error {self.angle_error:.3g} rad, tolerance {self.angle_tolerance:.3g} rad): the trajectory is "
                "not accurate; take a shorter step or a higher-order integrator")


@dataclass(frozen=True)
class Interpenetration:
    """Where the bodies first interpenetrate near the contact (relative curvature not positive semidefinite).

    Attributes
    ----------
    time : float
        First grid time [s] (the profile's start: at the start).
    eta : (5,) float
        The contact coordinates there.
    eigenvalues : (2,) float
        Of the relative curvature K_f + K̃_o there, ascending [1/m]; the first is negative.
    at_start : bool
    """

    time: float
    eta: FloatArray
    eigenvalues: FloatArray
    at_start: bool

    def message(self) -> str:
        where = "at the start" if self.at_start else f"from t = {self.time:.6g} s"
        lo, hi = (float(x) for x in self.eigenvalues)
        return (f"rolling: the bodies interpenetrate near the contact {where}: the relative curvature K_f + K~_o is "
                f"not positive semidefinite (eigenvalues {lo:.6g}, {hi:.6g} 1/m); the motion is integrated as asked")


def relative_curvature_eigenvalues(loc: LocalContact) -> FloatArray:
    """(2,) eigenvalues of the relative curvature K_f + K̃_o at a contact, ascending [1/m]."""
    A = loc.finger.curvature[0] + loc.Q @ loc.object.curvature[0] @ loc.Q.T
    return np.linalg.eigvalsh(0.5 * (A + A.T))


def interpenetrates(eigenvalues: ArrayLike) -> bool:
    """Whether a relative curvature with these eigenvalues has the bodies overlap near the contact.

    A negative eigenvalue beyond the singular cut (``RELATIVE_CURVATURE_RCOND`` of the largest, the cut below
    which the curvature counts as singular and Montana's equations refuse it) is a direction in which the
    second-order gap between the surfaces is negative.
    """
    e = np.asarray(eigenvalues, dtype=float)
    return bool(e.min() < -RELATIVE_CURVATURE_RCOND * float(np.max(np.abs(e))))


def length_scale(loc: LocalContact) -> float:
    """ℓ [m]: the smallest radius of curvature of either surface at the contact (1 / the largest |κ|)."""
    k = max(float(np.max(np.abs(np.linalg.eigvalsh(g.curvature[0])))) for g in (loc.finger, loc.object))
    return 1.0 / k if k > 0 else float("inf")


@dataclass(frozen=True)
class RollingTrajectory:
    """A rolling (and possibly sliding and spinning) contact over time.

    Attributes
    ----------
    times : (N,) float [s]
    eta : (N, 5) float
        (u_f, v_f, u_o, v_o, ψ); periodic coordinates are not wrapped.
    rates : (N, 5) float
        η̇ at each time.
    relative : (N, 6) float
        [vx, vy, vz, ωx, ωy, ωz] at each time (the profile's value) [m/s, rad/s].
    arc_length : (N, 2) float
        Distance the contact point has moved on the finger and on the object [m].
    finger_point, object_point : (N, 3) float
        The contact point in the finger and in the object frame [m].
    pose : (N, 4, 4) float
        g_of integrated from the body twist, independently of η.
    pose_error : (N, 2) float
        Position [m] and angle [rad] between ``pose`` and the pose η implies.
    error_estimate : (N, 5) float or None
        Leading-order integration error of η (step doubling).
    method : str
    order : int
    step : float
        Longest step asked for [s].
    steps : int
    stopped : str or None
        Why the trajectory ended before the profile did.
    accuracy : Accuracy or None
        The errors against their tolerances (None only for a record built by hand).
    interpenetration : Interpenetration or None
        Where the bodies first interpenetrate near the contact (None: nowhere on the grid).
    """

    times: FloatArray
    eta: FloatArray
    rates: FloatArray
    relative: FloatArray
    arc_length: FloatArray
    finger_point: FloatArray
    object_point: FloatArray
    pose: FloatArray
    pose_error: FloatArray
    error_estimate: FloatArray | None
    method: str
    order: int
    step: float
    steps: int
    stopped: str | None
    accuracy: Accuracy | None = None
    interpenetration: Interpenetration | None = None

    @property
    def warnings(self) -> tuple[str, ...]:
        """The report's warnings about this trajectory (interpenetration, then accuracy)."""
        out = [] if self.interpenetration is None else [self.interpenetration.message()]
        msg = None if self.accuracy is None else self.accuracy.message()
        return tuple(out + ([msg] if msg else []))


def _pack(eta: FloatArray, g: FloatArray) -> FloatArray:
    return np.concatenate((eta, [0.0, 0.0], g[:3, :3].ravel(), g[:3, 3]))


def _pose(y: FloatArray) -> FloatArray:
    g = np.eye(4)
    g[:3, :3] = y[_ROT].reshape(3, 3)
    g[:3, 3] = y[_POS]
    return g


def _integrate(pair: SurfacePair, eta0: FloatArray, profile: Profile, step: float, method: str, refine: int) -> Integration:
    def rate(t: float, y: FloatArray, rel: FloatArray) -> FloatArray:
        try:
            loc = local_contact(pair, y[_ETA])
        except ValueError as exc:
            raise TrajectoryStop(f"at t = {t:.6g} s: {exc}") from None
        edge = chart_edge(pair, y[_ETA], loc)  # every stage: a step must not cross a chart's edge or pole
        if edge is not None:
            raise TrajectoryStop(f"at t = {t:.6g} s {edge}")
        try:
            de = montana_rates(loc, rel)
        except ValueError as exc:
            raise TrajectoryStop(f"at t = {t:.6g} s: {exc}") from None
        gf, go = loc.finger, loc.object
        dg = rigid_rate(_pose(y), body_twist(gf, None, rel))
        arcs = [np.linalg.norm(gf.metric[0] @ de[0:2]), np.linalg.norm(go.metric[0] @ de[2:4])]
        return np.concatenate((de, arcs, dg[:3, :3].ravel(), dg[:3, 3]))

    def project(y: FloatArray) -> FloatArray:
        y = y.copy()
        y[_ROT] = orthonormalize(y[_ROT].reshape(3, 3)).ravel()
        return y

    return integrate(rate, _pack(eta0, contact_pose(pair, eta0)), profile, step, method, refine=refine, project=project)


def rolling_trajectory(pair: SurfacePair, eta0: ArrayLike, profile: Profile, step: float, method: str = "rk4",
                       *, estimate_error: bool = True) -> RollingTrajectory:
    """Integrate the contact of ``pair`` from η₀ under the relative-velocity ``profile`` ((K, 6) knots).

    Raises
    ------
    ValueError
        When η₀ itself is at a singular point of a chart or of the relative
        curvature (nothing can be integrated).
    """
    eta0 = np.asarray(eta0, dtype=float).reshape(5)
    contact_rates(pair, eta0, profile.at(profile.start))  # raises at an unusable start
    run = _integrate(pair, eta0, profile, step, method, 1)
    est = None
    if estimate_error and run.steps:
        fine = _integrate(pair, eta0, profile, step, method, 2)
        err = richardson_error(run, fine)
        est = None if err is None else frozen(err[:, _ETA])
    Y = run.states
    n = Y.shape[0]
    rel = np.array([profile.at(t) for t in run.times])
    rates = np.zeros((n, 5))
    fp, op = np.zeros((n, 3)), np.zeros((n, 3))
    perr = np.zeros((n, 2))
    eerr = np.zeros((n, 2))  # the error estimate as [arc length on either surface (m), ψ (rad)]
    overlap = None
    for i, y in enumerate(Y):
        loc = local_contact(pair, y[_ETA])  # every grid point was a valid stage start
        try:
            rates[i] = montana_rates(loc, rel[i])
        except ValueError:
            rates[i] = np.nan  # the singular point the trajectory stopped at
        fp[i], op[i] = loc.finger.point[0], loc.object.point[0]
        g_eta, g_int = loc.pose(), _pose(y)
        perr[i] = (np.linalg.norm(g_eta[:3, 3] - g_int[:3, 3]), rotation_angle(g_eta[:3, :3].T @ g_int[:3, :3]))
        if est is not None and i < est.shape[0]:
            eerr[i] = (max(np.linalg.norm(loc.finger.metric[0] @ est[i, 0:2]), np.linalg.norm(loc.object.metric[0] @ est[i, 2:4])),
                       abs(est[i, 4]))
        if overlap is None:
            ev = relative_curvature_eigenvalues(loc)
            if interpenetrates(ev):
                overlap = Interpenetration(float(run.times[i]), frozen(y[_ETA].copy()), frozen(ev), i == 0)
    ell = length_scale(local_contact(pair, eta0))
    accuracy = _accuracy(run.times, perr, eerr, ell)
    return RollingTrajectory(
        times=run.times, eta=frozen(Y[:, _ETA]), rates=frozen(rates), relative=frozen(rel), arc_length=frozen(Y[:, _ARC]),
        finger_point=frozen(fp), object_point=frozen(op), pose=frozen(np.array([_pose(y) for y in Y])),
        pose_error=frozen(perr), error_estimate=est, method=run.method, order=run.order, step=float(step),
        steps=run.steps, stopped=run.stopped, accuracy=accuracy, interpenetration=overlap,
    )


def _accuracy(times: FloatArray, pose_error: FloatArray, estimate: FloatArray, length: float) -> Accuracy:
    """The :class:`Accuracy` of errors per grid time ((N, 2) each: position [m], angle [rad])."""
    err = np.maximum(np.nan_to_num(pose_error, nan=np.inf), np.nan_to_num(estimate, nan=np.inf))
    ptol, atol = ROLLING_POSITION_RTOL * length, ROLLING_ANGLE_TOL
    over = np.flatnonzero((err[:, 0] > ptol) | (err[:, 1] > atol))
    first = float(times[over[0]]) if over.size else None
    return Accuracy(float(length), float(ptol), float(atol), float(err[:, 0].max()), float(err[:, 1].max()), first)
