"""The grasp properties of MLS Table 5.4 for a multifingered grasp Ω = (G, FC, J_h).

=================  ==================================================  =============================
property           meaning                                             test
=================  ==================================================  =============================
force closure      resists any applied wrench                          G(FC) = R^p (graspcli.closure)
manipulable        accommodates any object motion                      R(Gᵀ) ⊂ R(J_h)
internal forces    contact forces with no net object wrench            f_N ∈ N(G) ∩ int(FC)
internal motions   finger motions that cause no object motion          θ̇_N ∈ N(J_h)
structural forces  object wrenches that need no joint torques          G⁺F ∈ N(J_hᵀ)
=================  ==================================================  =============================

All subspaces are computed in the λ-scaled coordinates of the grasp map
(``scaled_grasp_map``: torques over λ, soft moments as mn/λ), with the rows of
J_h scaled alike (a soft contact's torsion row times λ, so every row is a
velocity in m/s) and its columns normalised; inclusions and null spaces do
not depend on these scalings, but ranks are decided on commensurate numbers.
G⁺ is the pseudo-inverse in these coordinates. Bases are reported in physical
units in a canonical (reduced echelon) form: the identity on the first rows that
span it, so a subspace always gets the same basis.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspcli.tol import RANK_RTOL, SUBSPACE_RTOL, TWIST_TIE_RTOL, chop
from graspcli.typed import FloatArray
from graspcli.wrench.system import WrenchSystem


def _svd_split(A: FloatArray, rtol: float = RANK_RTOL,
               scale: float | None = None) -> tuple[int, FloatArray, FloatArray, FloatArray]:
    """(rank, σ, range basis, null-space basis) of A by SVD, cut at ``rtol`` times ``scale`` (A's own σmax by default).

    ``scale``: the size A's singular values are rounding next to, when A is a product whose factors have
    known norms; a product that is zero but for rounding then has rank 0, where a cut relative to its own
    σmax would call its noise a direction.
    """
    U, s, Vt = np.linalg.svd(A, full_matrices=True)
    smax = (s[0] if s.size and s[0] > 0 else 0.0) if scale is None else scale
    r = int(np.sum(s > rtol * smax)) if smax > 0 else 0
    return r, s, U[:, :r], Vt[r:].T


#: A row becomes the next pivot of :func:`canonical_basis` when its part outside the span of the pivots so far
#: is at least this fraction of the largest such part: the first such row in row order, so that rows tied in
#: magnitude (a symmetric grasp's) are decided by their order, not by rounding, and entries stay of order 1/fraction.
PIVOT_FRACTION = 0.1



def canonical_basis(B: FloatArray) -> FloatArray:
    """The reduced echelon basis of R(B) (n, d): identity on d pivot rows, unique for the subspace.

    The pivots are the first rows, in order, that add a direction (by :data:`PIVOT_FRACTION`), which
    depends on the subspace only: not on the basis B is given in, nor on how rounding breaks ties of
    equal magnitudes (a pivoted QR's choice did, and machines with other BLAS kernels reported other,
    equally valid, bases of one subspace).
    """
    n, d = B.shape
    if d == 0:
        return np.zeros((n, 0))
    Q, _ = np.linalg.qr(B)
    rest = Q.copy()  # each row's part outside the span of the pivot rows so far (coordinates in R^d)
    rows: list[int] = []
    for _ in range(d):
        norms = np.linalg.norm(rest, axis=1)
        norms[rows] = 0.0
        i = int(np.flatnonzero(norms >= PIVOT_FRACTION * norms.max())[0])
        rows.append(i)
        u = rest[i] / norms[i]
        rest -= np.outer(rest @ u, u)
    rows.sort()
    out = Q @ np.linalg.inv(Q[rows])
    return chop(out, 1.0)


def canonical_direction(v: FloatArray) -> FloatArray:
    """``v`` (nonzero) as a unit vector whose first entry of at least half the largest magnitude is positive."""
    v = v / np.linalg.norm(v)
    a = np.abs(v)
    first = int(np.flatnonzero(a >= 0.5 * a.max())[0])
    return -v if v[first] < 0 else v


def column_normalizer(J: FloatArray) -> FloatArray:
    """(n,) factors that give J's columns unit norm, 1 for a column that is zero up to rounding.

    A column below RANK_RTOL of the largest (a joint that moves no constrained
    direction, e.g. a spread joint against a frictionless contact) is left as
    it is: normalised, its rounding noise would become a unit column and add
    a spurious direction to R(J).
    """
    cn = np.linalg.norm(J, axis=0)
    live = cn > RANK_RTOL * float(np.max(cn, initial=0.0))
    return np.where(live, 1.0 / np.where(live, cn, 1.0), 1.0)


def _rel(num: float, den: float) -> float:
    return float(num / den) if den > 0 else 0.0


@dataclass(frozen=True)
class GraspProperties:
    """Table 5.4 for one grasp, each property with its evidence.

    Attributes
    ----------
    hand_jacobian : (m, n) float
        J_h, contacts in order, each finger's joints in chain order.
    jh_rank, g_rank : int
        Ranks of (scaled) J_h and G.
    jh_singular_values : (min(m, n),) float
        Of the scaled, column-normalised J_h.
    manipulable : bool
    manipulability_residual : float
        ‖(I − P_J) Ĝᵀ‖ / ‖Ĝᵀ‖: the part of R(Gᵀ) outside R(J_h) (0 when manipulable).
    unfollowable_twist : (6,) float or None
        Unit object twist [v; ω] (object frame) that no finger motion
        accommodates: the evidence that the grasp is not manipulable.
    unfollowable_fraction : float
        The fraction of ‖Gᵀ V‖ outside R(J_h) for that twist.
    internal_forces : (m, d) float
        Basis of N(G) (contact coordinates).
    internal_force_residual : float
        ‖Ĝ N‖ / (‖Ĝ‖‖N‖).
    internal_force : (m,) float or None
        An internal force strictly inside FC (mean fn 1), when one exists.
    internal_force_margin : float
        Its smallest cone depth per unit mean normal force (0 when none).
    internal_motions : (n, d) float
        Basis of N(J_h) (joint rates).
    internal_motion_residual : float
        ‖Ĵ N‖ / (‖Ĵ‖‖N‖).
    structural_forces : (6, d) float
        Basis of the object wrenches F with G⁺F ∈ N(J_hᵀ) [N, N·m].
    structural_force_residual : float
        ‖Ĵᵀ Ĝ⁺ F̂‖ / (‖Ĵ‖‖Ĝ⁺ F̂‖) over the basis.
    """

    hand_jacobian: FloatArray
    jh_rank: int
    g_rank: int
    jh_singular_values: FloatArray
    manipulable: bool
    manipulability_residual: float
    unfollowable_twist: FloatArray | None
    unfollowable_fraction: float
    internal_forces: FloatArray
    internal_force_residual: float
    internal_force: FloatArray | None
    internal_force_margin: float
    internal_motions: FloatArray
    internal_motion_residual: float
    structural_forces: FloatArray
    structural_force_residual: float

    def report(self, joint_names: tuple[str, ...], force_closure: bool | None) -> dict:
        """The report's ``grasp_properties`` block."""
        Jh = self.hand_jacobian
        cols = lambda B: [chop(c, 1.0).tolist() for c in B.T]  # noqa: E731 - a basis as a list of vectors
        out = {
            "hand_jacobian": {
                "shape": list(Jh.shape), "rank": self.jh_rank, "joints": list(joint_names),
                "singular_values": self.jh_singular_values.tolist(), "matrix": chop(Jh).tolist(),
            },
            "force_closure": force_closure,
            "manipulable": {
                "value": self.manipulable, "residual": self.manipulability_residual,
                "rank_J_h": self.jh_rank, "rank_G": self.g_rank,
            },
            "internal_forces": {
                "dimension": int(self.internal_forces.shape[1]), "basis": cols(self.internal_forces),
                "residual": self.internal_force_residual, "interior": self.internal_force is not None,
                "margin": self.internal_force_margin,
            },
            "internal_motions": {
                "dimension": int(self.internal_motions.shape[1]), "basis": cols(self.internal_motions),
                "residual": self.internal_motion_residual,
            },
            "structural_forces": {
                "dimension": int(self.structural_forces.shape[1]), "basis": cols(self.structural_forces),
                "residual": self.structural_force_residual,
            },
        }
        if self.unfollowable_twist is not None:
            out["manipulable"]["unfollowable_twist"] = chop(self.unfollowable_twist).tolist()
            out["manipulable"]["unfollowable_fraction"] = self.unfollowable_fraction
        if self.internal_force is not None:
            out["internal_forces"]["internal_force"] = chop(self.internal_force).tolist()
        return out


def grasp_properties(system: WrenchSystem, hand_jacobian: FloatArray,
                     internal_force: tuple[float, FloatArray | None] = (0.0, None)) -> GraspProperties:
    """Table 5.4 of ``system`` grasped with hand Jacobian ``hand_jacobian`` (m, n).

    ``internal_force`` is (margin, x) of :func:`graspcli.closure.best_internal_force`
    (force closure and interior internal forces are decided on the exact cones
    there, not here).
    """
    Jh = np.asarray(hand_jacobian, dtype=float)
    if Jh.shape[0] != system.m:
        raise ValueError(f"hand_jacobian: expected {system.m} rows, got {Jh.shape[0]}")
    cs, rs = system.col_scale, system.row_scale
    Gs = system.scaled_grasp_map  # (p, m)
    Js = cs[:, None] * Jh  # rows in m/s
    D = column_normalizer(Js)
    JsD = Js * D[None, :]

    j_rank, j_sv, j_range, j_null = _svd_split(JsD)
    g_rank, _, _, g_null = _svd_split(Gs)  # g_null: N(Ĝ) ⊂ R^m
    norm_GT = float(np.linalg.norm(Gs, 2))
    norm_J = float(np.linalg.norm(JsD, 2))

    # manipulability: R(Ĝᵀ) ⊂ R(Ĵ)
    E = Gs.T - j_range @ (j_range.T @ Gs.T)
    _, e_s, e_vt = np.linalg.svd(E)
    resid = _rel(float(e_s[0]) if e_s.size else 0.0, norm_GT)
    manip = resid <= SUBSPACE_RTOL
    twist, frac = None, 0.0
    if not manip:
        tied = int(np.sum(e_s >= (1.0 - TWIST_TIE_RTOL) * e_s[0]))  # the most unfollowable twists: a subspace when tied
        v_hat = e_vt[0] if tied == 1 else canonical_basis(e_vt[:tied].T)[:, 0]
        twist = canonical_direction(rs * v_hat)
        gv = Gs.T @ (twist / rs)
        frac = _rel(float(np.linalg.norm(gv - j_range @ (j_range.T @ gv))), float(np.linalg.norm(gv)))

    # internal forces N(G), in contact coordinates x = cs ⊙ x̂
    N_x = canonical_basis(cs[:, None] * g_null)
    if N_x.shape[1]:
        Nh = N_x / cs[:, None]
        f_res = _rel(float(np.linalg.norm(Gs @ Nh, 2)), norm_GT * float(np.linalg.norm(Nh, 2)))
    else:
        f_res = 0.0

    # internal motions N(J_h), in joint rates θ̇ = D ⊙ θ̂
    M = canonical_basis(D[:, None] * j_null)
    if M.shape[1]:
        Mh = M / D[:, None]
        m_res = _rel(float(np.linalg.norm(JsD @ Mh, 2)), norm_J * float(np.linalg.norm(Mh, 2)))
    else:
        m_res = 0.0

    # structural forces: F̂ = Ĝ y with y ∈ R(Ĝᵀ) ∩ N(Ĵᵀ)
    _, _, QG, _ = _svd_split(Gs.T)  # R(Ĝᵀ) ⊂ R^m
    K = JsD.T @ QG
    # QG is orthonormal, so K's singular values are on Ĵ's scale: a hand that moves only internal forces (a
    # jaw's squeeze, Ĵ ⊂ N(Ĝ)) has K = 0 but for rounding, and every wrench is structural; cut on K's own
    # σmax, its rounding was one direction, another on each BLAS (a 5-dimensional subspace, not 6)
    _, _, _, c_null = _svd_split(K, scale=norm_J) if K.size else (0, None, None, np.eye(QG.shape[1]))
    F_hat = Gs @ (QG @ c_null)
    S = canonical_basis(F_hat / rs[:, None]) if F_hat.shape[1] else np.zeros((system.p, 0))
    if S.shape[1]:
        Sh = rs[:, None] * S
        y = np.linalg.pinv(Gs, rcond=RANK_RTOL) @ Sh
        s_res = _rel(float(np.linalg.norm(JsD.T @ y, 2)), norm_J * float(np.linalg.norm(y, 2)))
    else:
        s_res = 0.0

    margin, x = internal_force
    return GraspProperties(
        hand_jacobian=Jh, jh_rank=j_rank, g_rank=g_rank, jh_singular_values=j_sv,
        manipulable=manip, manipulability_residual=resid, unfollowable_twist=twist, unfollowable_fraction=frac,
        internal_forces=N_x, internal_force_residual=f_res, internal_force=x, internal_force_margin=margin,
        internal_motions=M, internal_motion_residual=m_res,
        structural_forces=S, structural_force_residual=s_res,
    )
