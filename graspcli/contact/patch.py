"""Rectangular surface contacts (``model: patch``): corners, net wrench, centre of pressure, CWC limits.

A patch of full edge lengths (a, b) along its frame's t1 and t2, centred at
its position p, transmits exactly the wrenches that four point contacts with
friction μ at its corners can apply: its contact wrench cone (CWC) is the
sum of the four corners' wrench cones (Caron, Pham & Nakamura, "Stability of
surface contacts for humanoid robots: closed-form formulae of the contact
wrench cone for rectangular support areas", ICRA 2015, §III). A wrench
system solves a patch as its corners on exact cones (:func:`patch_corners`);
this module turns the corner forces back into the patch's net force, centre
of pressure (CoP) and yaw moment and says how close each is to its limit.

Corner j sits at ``p + u_j t1 + v_j t2`` with (u_j, v_j) in the order
(+a/2, +b/2), (−a/2, +b/2), (−a/2, −b/2), (+a/2, −b/2) (counter-clockwise
about the normal). All patch quantities are in the patch's contact frame
(t1, t2, n):

- net force ``f = Σ_j f_j``;
- moment about the patch centre ``τ = Σ_j (u_j, v_j, 0) × f_j``;
- CoP ``(u, v) = (−τ_y, τ_x)/f_n`` (where the tangential moment vanishes),
  inside the rectangle whenever every corner pushes (fn_j ≥ 0);
- yaw moment: the moment about the normal through the CoP,
  ``τ_z − (u f_y − v f_x)`` (the free moment of the sole).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from graspcli.conic import ConicBuilder, solve_conic
from graspcli.contact.frames import contact_frame, unit
from graspcli.contact.models import Contact, ContactModel
from graspcli.tol import PATCH_EDGE_TOL
from graspcli.typed import ArrayLike, FloatArray

#: The corners' signs along (t1, t2), counter-clockwise about the normal.
CORNER_SIGNS = np.array([[1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0], [1.0, -1.0]])


def patch_frame(normal: ArrayLike, edge: ArrayLike | None = None) -> FloatArray:
    """The patch's frame [t1 t2 n] (3, 3): the contract's tangent rule, or t1 along ``edge``'s tangential part.

    Raises
    ------
    ValueError
        ``edge`` (nearly) parallel to the normal: it has no direction in the tangent plane.
    """
    if edge is None:
        return contact_frame(normal)
    n = unit(normal)
    e = np.asarray(edge, dtype=float)
    e = e / max(float(np.linalg.norm(e)), 1e-300)
    t = e - float(e @ n) * n
    if float(np.linalg.norm(t)) <= PATCH_EDGE_TOL:
        raise ValueError(f"edge: expected a direction not parallel to the normal, got {np.asarray(edge).tolist()}")
    t1 = t / float(np.linalg.norm(t))
    return np.column_stack((t1, np.cross(n, t1), n))


def corner_offsets(size: ArrayLike) -> FloatArray:
    """The corners' (u_j, v_j) along (t1, t2) [m], (4, 2), for full edge lengths ``size`` = (a, b)."""
    a, b = (float(v) for v in size)
    return CORNER_SIGNS * np.array([0.5 * a, 0.5 * b])


def patch_corners(patch: Contact) -> tuple[Contact, ...]:
    """The four corner point contacts of ``patch`` (its μ and frame), named ``NAME.c1`` … ``NAME.c4``."""
    R = patch.frame
    uv = corner_offsets(patch.size)
    out = []
    for j, (u, v) in enumerate(uv):
        pos = patch.position + u * R[:, 0] + v * R[:, 1]
        name = None if patch.name is None else f"{patch.name}.c{j + 1}"
        out.append(Contact(pos, patch.normal, ContactModel.POINT, patch.mu, 0.0, frame=R, name=name))
    return tuple(out)


def expand_patches(contacts: tuple[Contact, ...]) -> tuple[tuple[Contact, ...], tuple[tuple[int, int], ...]]:
    """(contacts with every patch replaced by its corners, ((source index, first corner index), ...) per patch)."""
    out: list[Contact] = []
    groups: list[tuple[int, int]] = []
    for i, c in enumerate(contacts):
        if c.model.is_surface:
            groups.append((i, len(out)))
            out.extend(patch_corners(c))
        else:
            out.append(c)
    return tuple(out), tuple(groups)


@dataclass(frozen=True)
class PatchWrench:
    """A patch's net wrench from its corner forces, in the patch frame.

    Attributes
    ----------
    force : (3,) float
        Net force [ft1, ft2, fn] [N].
    moment : (3,) float
        Moment about the patch centre [N·m].
    cop : (2,) float or None
        Centre of pressure [u, v] along t1, t2 [m]; None when fn = 0.
    yaw_moment : float
        Moment about the normal through the CoP (through the centre when fn = 0) [N·m].
    """

    force: FloatArray
    moment: FloatArray
    cop: FloatArray | None
    yaw_moment: float

    @property
    def wrench(self) -> FloatArray:
        """[f; τ] (6,) about the patch centre, patch frame [N, N·m]."""
        return np.concatenate((self.force, self.moment))


def patch_wrench(size: ArrayLike, corner_forces: ArrayLike) -> PatchWrench:
    """Net force, moment about the centre, CoP and yaw moment of corner forces (4, 3) in the patch frame."""
    F = np.asarray(corner_forces, dtype=float).reshape(4, 3)
    uv = corner_offsets(size)
    r = np.column_stack((uv, np.zeros(4)))
    f = F.sum(axis=0)
    tau = np.cross(r, F).sum(axis=0)
    if f[2] > 0.0:
        cop = np.array([-tau[1], tau[0]]) / f[2]
        yaw = float(tau[2] - (cop[0] * f[1] - cop[1] * f[0]))
    else:
        cop, yaw = None, float(tau[2])
    return PatchWrench(f, tau, cop, yaw)


def caron_cwc(size: ArrayLike, mu: float, wrench: ArrayLike) -> dict[str, float]:
    """Slacks of the closed-form CWC conditions of Caron, Pham & Nakamura (2015, eq. 13–16) [N or N·m].

    For a wrench [f; τ] about the centre of an a×b rectangle, in the patch
    frame, with X = a/2, Y = b/2 and the corners' friction pyramids
    |ft| ≤ μ fn per axis:

    |fx| ≤ μ fz,  |fy| ≤ μ fz,  |τx| ≤ Y fz,  |τy| ≤ X fz,  τmin ≤ τz ≤ τmax with
    τmin = −μ(X+Y) fz + |Y fx − μ τx| + |X fy − μ τy|,
    τmax = +μ(X+Y) fz − |Y fx + μ τx| − |X fy + μ τy|.

    Every slack is ≥ 0 exactly when the wrench is in the pyramids' CWC, which
    contains the exact (circular-cone) CWC: a patch wrench solved on exact
    cones satisfies all of them.
    """
    fx, fy, fz, tx, ty, tz = (float(v) for v in wrench)
    X, Y = 0.5 * float(size[0]), 0.5 * float(size[1])
    tmin = -mu * (X + Y) * fz + abs(Y * fx - mu * tx) + abs(X * fy - mu * ty)
    tmax = mu * (X + Y) * fz - abs(Y * fx + mu * tx) - abs(X * fy + mu * ty)
    return {
        "fx": mu * fz - abs(fx),
        "fy": mu * fz - abs(fy),
        "tau_x": Y * fz - abs(tx),
        "tau_y": X * fz - abs(ty),
        "tau_z_min": tz - tmin,
        "tau_z_max": tmax - tz,
    }


def yaw_limits(size: ArrayLike, mu: float, force: ArrayLike, moment: ArrayLike) -> tuple[float, float] | None:
    """(min, max) of τz about the centre over corner forces in their exact cones with the given f, τx, τy.

    Two small second-order-cone programs (12 variables, 5 equalities, 4
    cones each); None when either is not solved (f, τx, τy outside the CWC).
    """
    uv = corner_offsets(size)
    f = np.asarray(force, dtype=float)
    tau = np.asarray(moment, dtype=float)
    # rows of the linear map x (12,) → (f, τx, τy, τz): τ = Σ r_j × f_j with r_j = (u_j, v_j, 0)
    A = np.zeros((6, 12))
    for j, (u, v) in enumerate(uv):
        A[0:3, 3 * j : 3 * j + 3] = np.eye(3)
        A[3, 3 * j + 2] = v  # τx = v fn
        A[4, 3 * j + 2] = -u  # τy = −u fn
        A[5, 3 * j + 0], A[5, 3 * j + 1] = -v, u  # τz = u ft2 − v ft1
    out = []
    for sense in (1.0, -1.0):
        b = ConicBuilder()
        b.add_variables(12)
        b.equal(A[:5], np.concatenate((f, tau[:2])))
        for j in range(4):
            M = np.zeros((3, 12))
            M[0, 3 * j + 2] = mu
            M[1, 3 * j + 0] = 1.0
            M[2, 3 * j + 1] = 1.0
            b.in_soc(M, np.zeros(3))
        sol = solve_conic(b.build(q=sense * A[5]))
        if sol.status != "solved" or sol.z is None:
            return None
        out.append(float(A[5] @ sol.z))
    return out[0], out[1]


def cop_use(size: ArrayLike, cop: ArrayLike | None) -> float | None:
    """max(|u|/(a/2), |v|/(b/2)): 1 on the rectangle's edge, < 1 inside; None without a CoP."""
    if cop is None:
        return None
    return float(max(abs(cop[0]) / (0.5 * float(size[0])), abs(cop[1]) / (0.5 * float(size[1]))))


def net_friction_use(mu: float, force: ArrayLike, full_mu: float | None = None) -> float:
    """‖(ft1, ft2)‖/(μ fn) of the net force (0 when fn ≤ 0), against ``full_mu`` when given."""
    f = np.asarray(force, dtype=float)
    if f[2] <= 0.0:
        return 0.0
    return float(math.hypot(f[0], f[1]) / ((full_mu if full_mu is not None else mu) * f[2]))

