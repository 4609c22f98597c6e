"""Named numerical tolerances, in one place.

Each constant says why it has its size. Values are dimensionless unless a
unit is given.
"""
from __future__ import annotations

import numpy as np

#: Relative singular-value threshold for the rank of the λ-scaled grasp map.
#: Double precision SVD is accurate to ~1e-15·σmax; contact geometry given to
#: six digits perturbs singular values by ~1e-7, so 1e-9 separates genuinely
#: rank-deficient maps (antipodal point contacts) from merely poor ones.
RANK_RTOL = 1e-9

#: A grasp is force closure when an internal force with mean normal force 1
#: stays at least this deep inside every cone (see ``closure_margin``). The
#: interior-point solver is run to ~1e-10; 1e-7 keeps a factor 1000 of safety
#: so that grasps *on* a cone boundary are never called closed by rounding.
CLOSURE_MARGIN_TOL = 1e-7

#: A separating wrench v (unit norm) is accepted when every dual-cone depth
#: h_i(G_iᵀ v) is ≥ -SEPARATION_TOL. Boundary grasps give depths of order the
#: solver accuracy (1e-9); anything worse is not a certificate.
SEPARATION_TOL = 1e-6

#: An internal force certificate must balance to this relative accuracy:
#: ‖G x‖ ≤ INTERNAL_FORCE_RTOL · ‖G‖·‖x‖.
INTERNAL_FORCE_RTOL = 1e-8

#: Interior-point accuracy asked of clarabel. The report promises
#: ‖G x + w‖ ≤ 1e-9·‖w‖, so feasibility is driven two orders below that.
SOLVER_TOL = 1e-11

#: A force solution is accepted as ``optimal`` only if every contact's cone
#: depth is ≥ -CONE_FEAS_TOL·(mean normal force): rounding-level excursions.
CONE_FEAS_TOL = 1e-7

#: A Farkas wrench y (unit norm) proves infeasibility when
#: y·w_ext + Σ_i min_{x_i ∈ C_i} y·G_i x_i exceeds this margin [N]. Smaller
#: margins are indistinguishable from solver noise on forces of order 1 N.
FARKAS_TOL = 1e-9

#: Normals shorter than this are treated as zero vectors (input error).
ZERO_NORMAL = 1e-12

#: Explicit contacts may lie this far from the surface, relative to the
#: object's bounding-box diagonal: hand-typed positions carry 3–4 digits.
SURFACE_RTOL = 1e-3

#: Normal forces below this fraction of the largest one count as zero when
#: friction use is computed (avoids 0/0 on unloaded contacts).
UNLOADED_RTOL = 1e-9

#: A dual-cone depth h_i ≥ −DUAL_ROUNDING·max(1, ‖g_i‖) on an unbounded contact
#: counts as 0 in a Farkas check: solver certificates sit on the dual cone's
#: boundary to ~1e-14, and an exact zero cannot be asked of floating point.
DUAL_ROUNDING = 1e-10

#: Entries below this fraction of a result's largest entry are written as 0:
#: the solvers resolve forces to ~1e-11 relative, so smaller values are noise
#: that would differ between BLAS builds and make reports unstable.
CHOP_RTOL = 1e-13


def chop(values, scale: float | None = None, rtol: float = CHOP_RTOL) -> np.ndarray:
    """Copy of ``values`` with entries ≤ rtol·scale set to 0 (scale: largest |entry|)."""
    v = np.array(values, dtype=float)
    s = float(np.max(np.abs(v), initial=0.0)) if scale is None else float(scale)
    v[np.abs(v) <= rtol * s] = 0.0
    return v

#: Newton-type LMI methods (newton, interior_point, batched) stop when half the
#: squared Newton decrement, which bounds f − f* for a self-concordant f near
#: the optimum, is below GFO_TOL·(1 + |f|): 1e-12 leaves four orders of margin
#: under the 1e-8 relative agreement promised between methods, and Newton's
#: quadratic convergence makes the last digits cost one iteration.
GFO_TOL = 1e-12

#: The first-order methods (dikin, gradient_flow) test the same bound every
#: few steps at 1e-11: they converge linearly, and 1e-11 still keeps three
#: orders under the 1e-8 agreement.
GFO_FIRST_ORDER_TOL = 1e-11

#: The batched interior-point method for min_normal_sum and min_norm stops when
#: the barrier's duality gap ν/t is below this fraction of the objective: a
#: certified 1e-9, two orders under the promised 1e-7 agreement with clarabel
#: (whose own default tolerance is 1e-8).
GFO_GAP_RTOL = 1e-9

#: Iteration caps: Newton-type methods take 5–30 steps on well-posed grasps;
#: first-order methods are linear and may need tens of thousands on ill-conditioned
#: ones (limits nearly binding); a step costs about a microsecond.
GFO_MAXIT = 200
GFO_FIRST_ORDER_MAXIT = 200000
