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

Rolling only (no sliding, v = 0) keeps ``s_f = s_o`` (MLS's corollary: the
contact point moves the same distance on both surfaces); with no spin either,
``ψ̇ = T_f M_f α̇_f + T_o M_o α̇_o``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspcli.kinematics.integrate import Integration, Profile, TrajectoryStop, integrate, richardson_error
from graspcli.kinematics.montana import (SurfacePair, body_twist, chart_edge, contact_pose, contact_rates, local_contact,
                                         montana_rates, orthonormalize, rigid_rate, rotation_angle)
from graspcli.typed import ArrayLike, FloatArray, frozen

# state layout: η (5), s_f, s_o, R_of (9, row-major), p_of (3)
_ETA, _ARC, _ROT, _POS = slice(0, 5), slice(5, 7), slice(7, 16), slice(16, 19)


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
    for i, y in enumerate(Y):
        loc = local_contact(pair, y[_ETA])  # every grid point was a valid stage start
        try:
            rates[i] = montana_rates(loc, rel[i])
        except ValueError:
            rates[i] = np.nan  # the singular point the trajectory stopped at
        fp[i], op[i] = loc.finger.point[0], loc.object.point[0]
        g_eta, g_int = loc.pose(), _pose(y)
        perr[i] = (np.linalg.norm(g_eta[:3, 3] - g_int[:3, 3]), rotation_angle(g_eta[:3, :3].T @ g_int[:3, :3]))
    return RollingTrajectory(
        times=run.times, eta=frozen(Y[:, _ETA]), rates=frozen(rates), relative=frozen(rel), arc_length=frozen(Y[:, _ARC]),
        finger_point=frozen(fp), object_point=frozen(op), pose=frozen(np.array([_pose(y) for y in Y])),
        pose_error=frozen(perr), error_estimate=est, method=run.method, order=run.order, step=float(step),
        steps=run.steps, stopped=run.stopped,
    )
