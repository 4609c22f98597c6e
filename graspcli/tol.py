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

#: A closed-form (pseudo-inverse) tension distribution balances the wrench
#: when ‖S(G t + w)‖ ≤ BALANCE_RTOL·(‖S w‖ + ‖S G‖·‖t‖) (S: λ-row scaling).
#: A least-squares solve of a full-rank system is exact to ~1e-15; a residual
#: of 1e-9 relative means the remaining cables have lost rank (cannot balance).
BALANCE_RTOL = 1e-9

#: Three support points whose turn (twice the triangle's area) is below this
#: fraction of the squared extent count as collinear: foot positions typed to
#: 1e-6 m on a 1 m stance give turns of ~1e-6 m², so 1e-9 only merges points
#: that are collinear up to rounding.
COLLINEAR_RTOL = 1e-9

#: Entries below this fraction of a result's largest entry are written as 0:
#: the solvers resolve forces to ~1e-11 relative, so smaller values are noise
#: that would differ between BLAS builds and make reports unstable.
CHOP_RTOL = 1e-13


#: Inverse kinematics stops when the fingertip sphere's centre is this close
#: to its target [m]: six orders below fingertip radii (~1e-2 m), and a
#: converged damped-least-squares iteration reaches it in a few steps.
IK_TOL = 1e-10

#: Initial damping λ of the damped-least-squares step [m]: about a tenth of a
#: finger link, so that far from the target (or near a singularity) steps
#: stay short; λ adapts from there.
IK_DAMPING = 1e-2

#: A fingertip counts as on its contact when its sphere centre is within this
#: distance of where the contact needs it [m]. Hand-typed joint angles carry
#: ~4 digits (1e-4 rad ≈ 1e-5 m on a 0.1 m finger); a larger gap means the
#: finger misses the contact.
PLACEMENT_TOL = 1e-4

#: Hardware limits (joint torques, fingertip force norms) enter the force
#: program shrunk by this fraction, so that a solution at a limit, accurate
#: to the solver's ~1e-11, still lies inside the true limit a profile checks
#: it against. 1e-8 of a limit is far below any actuator's resolution.
LIMIT_BACKOFF = 1e-8

#: Subspace inclusion R(A) ⊂ R(B) (manipulability) holds when the part of A
#: outside R(B) is below this fraction of ‖A‖: an included range leaves
#: ~1e-14 after projection; the rank cut of R(B) is RANK_RTOL, so anything
#: above 100·RANK_RTOL is a direction the fingers really cannot follow.
SUBSPACE_RTOL = 1e-7


def chop(values, scale: float | None = None, rtol: float = CHOP_RTOL) -> np.ndarray:
    """Copy of ``values`` with entries ≤ rtol·scale set to 0 (scale: largest |entry|)."""
    v = np.array(values, dtype=float)
    s = float(np.max(np.abs(v), initial=0.0)) if scale is None else float(scale)
    v[np.abs(v) <= rtol * s] = 0.0
    return v

#: Antipodal rays start this far inside the surface, relative to the object's
#: bounding-box diagonal: embree traverses in float32 (~6e-8 relative), so
#: 1e-5 keeps a ray from re-hitting its own face yet misses no wall thicker
#: than a hundred-thousandth of the object.
RAY_OFFSET_RTOL = 1e-5

#: A fingertip sphere touches the surface at its contact; it collides when it
#: penetrates the object (or another fingertip) deeper than this fraction of
#: its radius. Tangency itself must pass, and float32 ray hits and mesh
#: faceting leave ~1e-6 of the radius; 1e-3 is far below any real overlap.
FINGER_CLEARANCE_RTOL = 1e-3

#: Two-contact closure screen: the internal force along the line between the
#: contacts must stay this deep inside both cones (in units of the mean normal
#: force) to be accepted without the conic program: ten times
#: CLOSURE_MARGIN_TOL, so that the exact test always agrees.
SCREEN_MARGIN = 1e-6

#: Grasp synthesis stops when ψ (dimensionless) falls below this: ψ = 1e-12
#: leaves a net normal wrench of 1e-6 per unit normal force, far inside any
#: friction cone, so the unit normal forces are an internal force.
PSI_TOL = 1e-12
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


#: A two-finger hand's closing axis is the line between its open fingertip
#: centres, and its approach axis the part of the palm → grasp-centre (or the
#: given approach) direction orthogonal to it. Tips closer than this [m], or an
#: approach whose orthogonal part is shorter than this (in m for the derived
#: direction, relative for a given unit vector), define no axis: hand files
#: carry positions to ~1e-6 m, so anything shorter is a coincidence.
GRIPPER_DEGENERATE = 1e-6



# -- contact kinematics ---------------------------------------------------------

#: The relative curvature K_f + K̃_o is singular (MLS Proposition 5.12: η is
#: then not a smooth function of the relative pose, e.g. a cylinder lying on a
#: plane) when its reciprocal condition number falls below this; 1e-10 still
#: leaves four to six digits of α̇ at double precision.
RELATIVE_CURVATURE_RCOND = 1e-10

#: A contact is too near a singular point of its chart (a sphere chart's pole)
#: once cond(M) exceeds this: at 1e8 α̇ still has eight good digits, and a
#: trajectory stops there instead of stepping across the pole, where the
#: chart's frame turns over and the pole becomes a false fixed point.
CHART_CONDITION_LIMIT = 1e8

#: A joint rate within this fraction of its speed bound is reported as at its
#: limit: bounded least squares puts active variables exactly on their bounds,
#: and undoing the column normalisation moves them by a rounding error at most.
AT_LIMIT_RTOL = 1e-12


# -- graspcli.quality.wrench_space -----------------------------------------

#: An origin closer than this to a hull facet (N per N) is on the boundary:
#: qhull's facet offsets and the search's bracket are accurate to ~1e-13 for
#: unit-scale points.
HULL_INTERIOR_TOL = 1e-12

#: Bracket width at which the linearised searches stop, relative to the
#: points' scale: two orders above double rounding of a 6-term dot product,
#: and three below the 1e-9 agreement promised with a full convex hull.
LINEAR_GAP_RTOL = 1e-12

#: ``epsilon_l1_exact`` is refined until its bracket [lower, upper] is this
#: narrow [N per N]. The exact wrench space is curved, so the inner polytope
#: grows without end, and its facets near the answer become slivers whose
#: planes carry rounding amplified by their thinness: at 1e-9 about one
#: search in ten can no longer certify its updates convex. 1e-8 was reached
#: by every one of 240 random grasps (point, soft, soft-linear; k = 3–5) in
#: 24–75 support points, and is far below any linearisation error that
#: matters (E = 64 edges are off by ~1e-4·ε).
EXACT_GAP_TOL = 1e-8

#: Visibility tolerance of the exact search (relative to the points' scale):
#: support points of a curved set crowd together near the answer, and a
#: point that sees a facet by less than this is treated as coplanar with it.
EXACT_VISIBLE_RTOL = 1e-10

# -- graspcli.quality.algebraic --------------------------------------------

#: Newton's method on the analytic-centre problem stops when half the squared
#: Newton decrement (the predicted decrease of a self-concordant barrier) is
#: below this: the value is then within ~1e-12 of the minimum.
NEWTON_DECREMENT_TOL = 1e-12

#: Outer ascent over the task ellipsoid stops when a step gains less than this
#: (relative to |g|), after at most ``ASCENT_MAX_ITER`` steps per start.
ASCENT_RTOL = 1e-9

# -- graspcli.quality.expanding_polytope -----------------------------------

#: The origin is taken to be in the hull of the seed points when the
#: non-negative least-squares residual of Σ c_j w_j = 0, Σ c_j = 1 is below
#: this fraction of the points' scale: Lawson–Hanson is exact up to a few
#: ulps of the entries, so an origin on the hull's boundary passes (and then
#: gives ε = 0 through the search) while one outside by more than 1e-12 fails.
ORIGIN_RTOL = 1e-12

#: Seed points that all lie within this fraction of their scale of a
#: hyperplane do not span the space: the set is flat and ε = 0. Matches the
#: rank tolerance used for grasp maps (``graspcli.tol.RANK_RTOL``).
FLAT_RTOL = 1e-9

#: A point sees a facet when it lies beyond the facet's hyperplane by more
#: than this fraction of the scale. Points closer than that are coplanar and
#: are not added (they cannot move the answer by more than this much).
VISIBLE_RTOL = 1e-13

#: Every vertex of the inner polytope must lie within this fraction of the
#: scale inside each new facet (or ten visibility tolerances, if larger): a
#: sound update is convex to rounding (~1e-15); a failed one is off by far more.
CONVEX_RTOL = 1e-12

# -- graspcli.quality.minkowski --------------------------------------------

#: A vertex outside a face must score at least this much (relative to the
#: lifted scores' scale) below the face for the face to be c_i's maximiser:
#: the lifting is random, so genuine ties do not occur and near-ties are
#: rounding of the solve (~1e-13).
TIE_RTOL = 1e-10

# -- graspcli.forces.solvers.batched_ --------------------------------------

#: Primal and dual residual tolerance of the primal–dual method, relative to
#: ‖h‖ and ‖c‖ of the scaled problem: the slacks are then within 1e-10 of
#: the true ones, far inside the cone tolerance of the report.
GFO_TOL_K = 1e-10

#: Shifts tried on a Newton Hessian whose Cholesky factorisation meets a
#: non-positive pivot (graspcli.forces.lmi_kernels.safe_cholesky), relative to
#: its largest diagonal entry: from rounding level up to a shift that still
#: leaves the direction within ~1e-6 of Newton's. Hessians of log det near
#: the cone boundaries reach condition numbers of 1e18.
HESSIAN_SHIFT_MIN = 1e-14
HESSIAN_SHIFT_MAX = 1e-6

#: Dual residual tolerance: the dual point only certifies the gap (which is
#: also required to be ≤ GFO_GAP_RTOL between the primal and dual objectives),
#: and near the optimum W⁻² makes the reduced KKT matrix so ill-conditioned
#: that the dual residual stalls around 1e-8 while the gap keeps falling.
DUAL_TOL = 1e-7

#: With the primal point done (residual and gap certified), a dual residual
#: that has not fallen below DUAL_STALL_FACTOR of its best value for
#: DUAL_STALL_ITERATIONS iterations has stalled, and the primal point is the
#: answer (W⁻² grows without bound at the optimum).
DUAL_STALL_FACTOR = 0.9
DUAL_STALL_ITERATIONS = 5

# -- graspcli.geometry.mesh ------------------------------------------------

#: Faces with less area than this fraction of the mean face area are
#: degenerate (slivers from CAD export); they carry no normal.
DEGENERATE_AREA_RTOL = 1e-12

# -- graspcli.geometry.surface ---------------------------------------------

#: Chart points where ‖c_u‖ or ‖c_u × c_v‖ fall below this (relative to the
#: chart's size) are singular (a pole of a sphere chart): M is not invertible.
CHART_SINGULAR_RTOL = 1e-12

# -- seams: batch runs (workers, signals, output folders) -------------------

# -- seams: spec limits (sizes, aliases, counts) -----------------------------

# -- seams: numbers (cone checks scaled to the problem, size guards) ---------

#: Absolute floor of a force-feasibility tolerance [N]. A cone, bound or
#: balance check of a force solution accepts excursions up to
#: max(FORCE_ABS_FLOOR, CONE_FEAS_TOL · force scale), the force scale being
#: the largest of |w_ext| (torques over λ), the finite force bounds and |x|
#: (``ForceProgram.feasibility_tolerance``). clarabel's residuals are
#: bounded by SOLVER_TOL·max(1, ‖data‖), so on a problem whose data are all
#: below 1 N (a zero load above all) its errors are absolute, ~1e-11 N;
#: 1e-9 N keeps a factor 100 above that and is far below any force a grasp
#: resolves. A tolerance relative to the solution alone collapses to 0 at
#: zero load and calls rounding (depth −1.5e-24 N) a failure.
FORCE_ABS_FLOOR = 1e-9

#: A batched SOCP optimum (min_normal_sum, min_norm) is accepted only with a
#: certified bound f(y) − f* ≤ GFO_CERT_RTOL·|f| from a dual point z ∈ K
#: (weak duality, ``graspcli.forces.batch.certify_socp``); otherwise clarabel
#: solves that problem (and the solution says so). The README promises 1e-7
#: relative agreement with clarabel; half of it is certified here, the other
#: half left for clarabel's own error (~1e-11) and rounding. The dual residual alone is no
#: certificate: a stalled dual (residuals 1e-6 … 5e-2) bounds f − f* only to
#: about the residual times |f|, and 2 in 10,000 random soft problems were
#: accepted 1.8e-7 and 5.6e-7 away from the optimum that way.
GFO_CERT_RTOL = 5e-8

#: Active-set classification of the certificate's dual point: a Lorentz block
#: whose slack s_k has depth s0 − ‖s_v‖ below ACTIVE_RTOL·(force scale) is on
#: its cone's boundary (z_k along the reflected s_k), one with ‖s_k‖ below it
#: at the apex (z_k free in the cone), any other strictly inside (z_k = 0).
#: The kernel's slacks are accurate to ~1e-10 of the scale (GFO_TOL_K); 1e-8
#: keeps a factor 100, and a wrong guess only costs a fallback, never a
#: false certificate (the bound is computed for whatever z results).
ACTIVE_RTOL = 1e-8

#: clarabel asked for SOLVER_TOL (1e-11) on a force program sometimes stops
#: early with ``AlmostSolved`` (its reduced tolerances, ~1e-5): on 8 of
#: 10,000 random four-soft-contact min_norm problems that point was 5.7e-8
#: to 3.7e-7 above the certified optimum, strictly inside the cones. Such a solve
#: is repeated at these tolerances, the first ``Solved`` kept (1e-10 solved
#: those tried to 1e-10 of the optimum).
SOLVER_RETRY_TOLS = (1e-10, 1e-9)

# -- seams: meshes (units, pieces, inward normals) ---------------------------

# -- seams: grippers (mimic joints, opening, approach) -----------------------
