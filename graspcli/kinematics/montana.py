"""Contact kinematics of two surfaces in rolling/sliding contact (MLS §5.3, Theorem 3).

A finger F and an object O touch at one point. Each carries a chart of its
surface in its own body frame (:mod:`graspcli.geometry.surface`); the
contact coordinates are

.. math:: \\eta = (\\alpha_f, \\alpha_o, \\psi) = (u_f, v_f, u_o, v_o, \\psi)

with α_f, α_o the contact point's chart coordinates and ψ the angle of
contact: the finger's Gauss-frame x axis is the object's turned by −ψ about
the object's normal, ``x_f = cos ψ x_o − sin ψ y_o``.

The relative motion is the finger's velocity relative to the object at the
contact, in the finger's contact frame (MLS's ``V_{l_o l_f}``): sliding
``(v_x, v_y)``, normal velocity ``v_z`` (0 while in contact), rolling
``(ω_x, ω_y)`` and spin ``ω_z``. Montana's equations give η̇:

.. math::
   \\dot\\alpha_f = M_f^{-1}(K_f + \\tilde K_o)^{-1}
        \\left(s_f\\begin{bmatrix}-\\omega_y\\\\ \\omega_x\\end{bmatrix} - \\tilde K_o v\\right),\\qquad
   \\dot\\alpha_o = M_o^{-1} Q^T (K_f + \\tilde K_o)^{-1}
        \\left(s_f\\begin{bmatrix}-\\omega_y\\\\ \\omega_x\\end{bmatrix} + K_f v\\right),

   \\dot\\psi = s_o\\,\\omega_z + s_o s_f\\,T_f M_f\\dot\\alpha_f + T_o M_o\\dot\\alpha_o,
   \\qquad \\tilde K_o = Q K_o Q^T,

where ``Q = [x_f y_f]ᵀ[x_o y_o]`` maps the object's tangent coordinates to
the finger's and ``s_f, s_o = det[x y N]`` are the hands of the two Gauss
frames. With both frames right-handed (s = +1) Q is MLS's reflection
``R_ψ = [[cos ψ, −sin ψ], [−sin ψ, −cos ψ]]`` and these are MLS eq. (5.28)
(Montana 1988) exactly; in the seed notes the second equation's ``+K̃_f v``
is a misprint of ``+K_f v`` (the derivation gives K_f). The signs for a
left-handed frame (MLS's own sphere chart, whose ``c_u × c_v`` points
inward) come from the same derivation with ``X × Y = s Z``: the
equations then describe the same physical motion in that chart's
coordinates. Angular-velocity components are the true components
``Eᵀω`` in the frame's axes for either hand.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspcli.geometry.surface import ParametricSurface, SurfaceGeometry
from graspcli.tol import CHART_CONDITION_LIMIT, RELATIVE_CURVATURE_RCOND
from graspcli.typed import ArrayLike, FloatArray
from graspcli.geometry.se3 import skew

#: Names of the six relative-velocity components, in order.
RELATIVE_VELOCITY = ("vx", "vy", "vz", "wx", "wy", "wz")


@dataclass(frozen=True)
class SurfacePair:
    """A finger surface and an object surface, each a chart in its own body's frame."""

    finger: ParametricSurface
    object: ParametricSurface

    def geometry(self, eta: ArrayLike) -> tuple[SurfaceGeometry, SurfaceGeometry]:
        """Geometric parameters (finger, object) at the contact η (5,)."""
        e = np.asarray(eta, dtype=float)
        return self.finger.geometry(e[0:2]), self.object.geometry(e[2:4])


def handedness(frame: FloatArray) -> float:
    """+1 for a right-handed (3, 3) frame [x y N], −1 for a left-handed one."""
    return 1.0 if np.linalg.det(frame) > 0 else -1.0


def tangent_map(psi: float, sigma: float = -1.0) -> FloatArray:
    """Q (2, 2): object tangent coordinates → finger tangent coordinates at angle ψ.

    ``Q = [[cos ψ, −sin ψ], [σ sin ψ, σ cos ψ]]`` with ``σ = −s_o s_f``;
    for two right-handed frames σ = −1 and Q is MLS's R_ψ.
    """
    c, s = np.cos(psi), np.sin(psi)
    return np.array([[c, -s], [sigma * s, sigma * c]])


@dataclass(frozen=True)
class LocalContact:
    """The two surfaces' geometry at a contact η, evaluated once.

    Attributes
    ----------
    eta : (5,) float
    finger, object : SurfaceGeometry
        Each at its contact point, in its own body's frame.
    s_f, s_o : float
        Hands of the Gauss frames (±1).
    Q : (2, 2) float
        Object tangent coordinates → finger tangent coordinates.
    frame : (3, 3) float
        The finger's Gauss frame (x_f, y_f, N_f) in object axes, as η places it:
        ``x_f = cos ψ x_o − sin ψ y_o``, ``y_f = σ(sin ψ x_o + cos ψ y_o)``, ``N_f = −N_o``.
    """

    eta: FloatArray
    finger: SurfaceGeometry
    object: SurfaceGeometry
    s_f: float
    s_o: float
    Q: FloatArray
    frame: FloatArray


    def pose(self) -> FloatArray:
        """g_of (4, 4) that puts the surfaces in contact at η (see :func:`contact_pose`)."""
        R = self.frame @ self.finger.frame[0].T
        g = np.eye(4)
        g[:3, :3] = R
        g[:3, 3] = self.object.point[0] - R @ self.finger.point[0]
        return g


def local_contact(pair: SurfacePair, eta: ArrayLike) -> LocalContact:
    """Both surfaces' geometry at η and the finger's frame in object axes.

    Raises
    ------
    ValueError
        At a singular point of either chart.
    """
    e = np.asarray(eta, dtype=float).reshape(5)
    gf, go = pair.geometry(e)
    sf, so = handedness(gf.frame[0]), handedness(go.frame[0])
    sigma = -so * sf
    c, s = np.cos(e[4]), np.sin(e[4])
    F = go.frame[0] @ np.array([[c, sigma * s, 0.0], [-s, sigma * c, 0.0], [0.0, 0.0, -1.0]])
    return LocalContact(e, gf, go, sf, so, tangent_map(e[4], sigma), F)


def chart_edge(pair: SurfacePair, eta: ArrayLike, local: LocalContact | None = None) -> str | None:
    """Why η cannot be used (outside a chart's box, or near a singular point), or None."""
    e = np.asarray(eta, dtype=float)
    for name, chart, uv in (("finger", pair.finger, e[0:2]), ("object", pair.object, e[2:4])):
        if not chart.inside(uv)[0]:
            return f"the contact leaves the {name}'s chart (coordinates {np.round(uv, 9).tolist()} outside its box)"
    try:
        loc = local if local is not None else local_contact(pair, e)
    except ValueError as exc:
        return str(exc)
    for name, g in (("finger", loc.finger), ("object", loc.object)):
        if np.linalg.cond(g.metric[0]) > CHART_CONDITION_LIMIT:
            return f"the contact reaches a singular point of the {name}'s chart (coordinates {np.round(loc.eta, 9).tolist()})"
    return None


def contact_pose(pair: SurfacePair, eta: ArrayLike) -> FloatArray:
    """g_of (4, 4): the finger frame in the object frame when the surfaces touch at η.

    ``R_of = F E_fᵀ`` (F: the finger's Gauss frame placed by η, E_f: the same
    frame in finger coordinates), ``p_of = c_o(α_o) − R_of c_f(α_f)``.
    """
    return local_contact(pair, eta).pose()


@dataclass(frozen=True)
class ContactState:
    """Contact coordinates found from a relative pose, with how well the surfaces touch.

    Attributes
    ----------
    eta : (5,) float
    gap : float
        ‖c_o(α_o) − g_of c_f(α_f)‖ [m].
    misalignment : float
        Angle between the finger's normal and the object's reversed normal [rad].
    """

    eta: FloatArray
    gap: float
    misalignment: float


def contact_coordinates(pair: SurfacePair, g_of: ArrayLike, point: ArrayLike) -> ContactState:
    """η of two bodies at relative pose ``g_of`` (4, 4) touching at ``point`` (3,), object frame [m].

    α_o and α_f are the charts' coordinates of the point (projected onto each
    surface); ψ follows from the two x axes.
    """
    g = np.asarray(g_of, dtype=float)
    R, p = g[:3, :3], g[:3, 3]
    q = np.asarray(point, dtype=float).reshape(3)
    ao = pair.object.coordinates(q)[0]
    af = pair.finger.coordinates(R.T @ (q - p))[0]
    gf, go = pair.finger.geometry(af), pair.object.geometry(ao)
    Xf = R @ gf.frame[0][:, 0]
    xo, yo = go.frame[0][:, 0], go.frame[0][:, 1]
    psi = float(np.arctan2(-Xf @ yo, Xf @ xo))
    gap = float(np.linalg.norm(go.point[0] - (R @ gf.point[0] + p)))
    cosang = float(np.clip(-(R @ gf.normal[0]) @ go.normal[0], -1.0, 1.0))
    return ContactState(np.concatenate((af, ao, [psi])), gap, float(np.arccos(cosang)))


def relative_velocity(pair: SurfacePair, eta: ArrayLike, twist: ArrayLike) -> FloatArray:
    """(6,) ``[vx, vy, vz, ωx, ωy, ωz]`` in the finger's contact frame from the finger's body twist.

    ``twist`` is V^b_of = [v; ω] (6,): the finger's velocity relative to the
    object in finger coordinates (v: velocity of the finger-frame origin
    [m/s], ω [rad/s]). The finger's material point at the contact moves with
    v + ω × c_f(α_f).
    """
    e = np.asarray(eta, dtype=float)
    gf = pair.finger.geometry(e[0:2])
    V = np.asarray(twist, dtype=float)
    E = gf.frame[0]
    u = V[:3] + np.cross(V[3:], gf.point[0])
    return np.concatenate((E.T @ u, E.T @ V[3:]))


def body_twist(pair: SurfacePair | SurfaceGeometry, eta: ArrayLike | None, rel: ArrayLike) -> FloatArray:
    """V^b_of (6,): the finger's body twist for relative velocity ``rel`` (6,) at η (inverse of
    :func:`relative_velocity`).

    ``pair`` may instead be the finger's geometry at the contact (``eta`` unused).
    """
    gf = pair if isinstance(pair, SurfaceGeometry) else pair.finger.geometry(np.asarray(eta, dtype=float)[0:2])
    r = np.asarray(rel, dtype=float)
    E = gf.frame[0]
    w = E @ r[3:]
    return np.concatenate((E @ r[:3] - np.cross(w, gf.point[0]), w))


def relative_curvature(pair: SurfacePair, eta: ArrayLike) -> FloatArray:
    """K_f + K̃_o (2, 2) [1/m] at η: the relative curvature of MLS §5.3."""
    loc = local_contact(pair, eta)
    return loc.finger.curvature[0] + loc.Q @ loc.object.curvature[0] @ loc.Q.T


def contact_rates(pair: SurfacePair, eta: ArrayLike, rel: ArrayLike) -> FloatArray:
    """η̇ (5,) from the relative velocity ``rel`` (6,) (Montana's equations; MLS Theorem 3).

    ``rel[2]`` (v_z) is ignored: the equations hold while the surfaces stay
    in contact, which the caller keeps (v_z = 0).

    Raises
    ------
    ValueError
        At a singular point of a chart, or where the relative curvature is
        singular (RELATIVE_CURVATURE_RCOND).
    """
    return montana_rates(local_contact(pair, eta), rel)


def montana_rates(loc: LocalContact, rel: ArrayLike) -> FloatArray:
    """η̇ (5,) at a contact already evaluated (see :func:`contact_rates`)."""
    r = np.asarray(rel, dtype=float)
    gf, go, Q = loc.finger, loc.object, loc.Q
    Kf, Ko_t = gf.curvature[0], Q @ go.curvature[0] @ Q.T
    A = Kf + Ko_t
    if 1.0 / np.linalg.cond(A) < RELATIVE_CURVATURE_RCOND:
        raise ValueError(f"the relative curvature K_f + K~_o is singular at eta = {np.round(loc.eta, 12).tolist()} "
                         "(MLS Proposition 5.12): the contact point is not determined by the motion")
    v, w = r[:2], r[3:]
    roll = loc.s_f * np.array([-w[1], w[0]])
    a = np.linalg.solve(A, roll - Ko_t @ v)  # M_f α̇_f [m/s]
    b = Q.T @ (a + v)  # M_o α̇_o [m/s]
    daf = np.linalg.solve(gf.metric[0], a)
    dao = np.linalg.solve(go.metric[0], b)
    dpsi = loc.s_o * w[2] + loc.s_o * loc.s_f * float(gf.torsion[0] @ a) + float(go.torsion[0] @ b)
    return np.concatenate((daf, dao, [dpsi]))


def rigid_rate(pose: FloatArray, twist: FloatArray) -> FloatArray:
    """ġ = g V̂ (4, 4) for a body twist V = [v; ω] (6,)."""
    out = np.zeros((4, 4))
    out[:3, :3] = pose[:3, :3] @ skew(twist[3:])
    out[:3, 3] = pose[:3, :3] @ twist[:3]
    return out


def orthonormalize(R: FloatArray) -> FloatArray:
    """The rotation nearest to R (3, 3) (polar factor by SVD)."""
    U, _, Vt = np.linalg.svd(R)
    Rn = U @ Vt
    if np.linalg.det(Rn) < 0:
        U[:, -1] = -U[:, -1]
        Rn = U @ Vt
    return Rn


def rotation_angle(R: FloatArray) -> float:
    """The angle [rad] of a rotation (3, 3), accurate for small angles too."""
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return float(np.arctan2(0.5 * np.linalg.norm(w), 0.5 * (np.trace(R) - 1.0)))
