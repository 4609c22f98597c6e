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

#: Normals, joint axes and approach directions shorter than this are treated as
#: zero vectors (an input error): spec values are written in decimals at the
#: scale of metres, so a meant direction is never within twelve decades of zero.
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

#: When the Farkas program's optimum fails its check (clarabel's reduced-accuracy
#: "AlmostSolved" points sit up to ~1e-9 outside a dual cone, beyond DUAL_ROUNDING),
#: it is solved once more with every unbounded contact's g_i asked to lie this far
#: inside FC_i* along its axis (r_i ≥ this, not 0): 100× clarabel's SOLVER_TOL, so
#: the answer's rounding stays inside, at a cost to the margin of this order.
FARKAS_RETRY_SHIFT = 1e-7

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

#: Grasp synthesis stops when ψ (dimensionless) falls below this (the default
#: of a spec's ``synthesis.tolerance``): ψ = 1e-12
#: leaves a net normal wrench of 1e-6 per unit normal force, far inside any
#: friction cone, so the unit normal forces are an internal force.
PSI_TOL = 1e-12

# GFO, in the names below, is grasp-force optimisation: the LMI methods of graspcli.forces that choose
# contact forces by an objective on the positive-definite matrix P(x) of the contact constraints
# (MLS §5.6, and the DEXMART project's online GFO: the analytic centre and the barrier objectives).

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

# -- graspcli.forces.solvers.batched ---------------------------------------

#: Primal and dual residual tolerance of the primal–dual method, relative to
#: ‖h‖ and ‖c‖ of the scaled problem: the slacks are then within 1e-10 of
#: the true ones, far inside the cone tolerance of the report.
GFO_TOL_K = 1e-10

#: Shifts tried on a Newton Hessian whose Cholesky factorisation meets a
#: non-positive pivot (graspcli.forces.lmi.linalg.safe_cholesky), relative to
#: its largest diagonal entry: from rounding level up to a shift that still
#: leaves the direction within ~1e-6 of Newton's. Hessians of log det near
#: the cone boundaries reach condition numbers of 1e18.
HESSIAN_SHIFT_MIN = 1e-14
HESSIAN_SHIFT_MAX = 1e-6

#: A lane of the primal–dual kernel whose certified bound on f − f* has fallen
#: by less than this factor in an iteration made no real progress (see
#: CERT_STALL_ITERATIONS).
DUAL_STALL_FACTOR = 0.9

# -- graspcli.geometry.mesh ------------------------------------------------

#: Faces with less area than this fraction of the mean face area are
#: degenerate (slivers from CAD export); they carry no normal.
DEGENERATE_AREA_RTOL = 1e-12

# -- graspcli.geometry.surface ---------------------------------------------

#: Chart points where ‖c_u‖ or ‖c_u × c_v‖ fall below this (relative to the
#: chart's size) are singular (a pole of a sphere chart): M is not invertible.
CHART_SINGULAR_RTOL = 1e-12

# -- seams: batch runs (workers, signals, output folders) -------------------

#: Largest run record or previous report that ``--resume`` reads back [bytes]:
#: far above any report graspcli writes (a 10,000-grasp report is ~50 MB), low
#: enough that a record swapped for a huge file cannot exhaust memory.
MAX_RECORD_BYTES = 1 << 30

#: Longest message of one problem on stderr [characters]: an exception's
#: text can hold a whole input (a 600-byte alias bomb, a 1 MB scalar); past
#: this it is cut and ends in "...". 500 keeps a path, a field and a
#: sentence of explanation whole.
ERROR_MESSAGE_CHARS = 500

#: The longest file name [bytes] where the file system does not say
#: (pathconf PC_NAME_MAX): 255 on ext4, xfs, btrfs, APFS, NTFS.
FILE_NAME_BYTES = 255

#: Bytes of a file name kept free for what graspcli appends to a report
#: name (".workspace.csv" is the longest today, 14 bytes; the rest is room
#: for new tables). A name longer than the folder's NAME_MAX minus this is
#: an input error, found before any work.
NAME_SUFFIX_BYTES = 32

#: How often a pool worker checks that its parent is still alive [s] (the
#: portable fallback to Linux's parent-death signal): a worker outlives a
#: killed parent by at most this plus STOP_GRACE_SECONDS.
WATCHDOG_SECONDS = 0.5

#: Time a worker gets to stop after SIGTERM (finish or remove the file it
#: is writing) before it is killed [s]. A write takes milliseconds; a long
#: numerical call (a solver in C) returns to Python within a few 100 ms.
STOP_GRACE_SECONDS = 2.0

#: Times a unit whose worker was lost (killed by a signal, the out-of-memory
#: killer) is retried, alone, in a fresh worker before it is reported failed.
WORKER_RETRIES = 1

#: TCP connect timeout of the check that a --scheduler is reachable [s]. A
#: scheduler on the same network answers in milliseconds; Dask's own
#: default waits 30 s before a traceback.
SCHEDULER_CONNECT_SECONDS = 3.0

#: Timeout of the Dask client's handshake once the port answers [s].
SCHEDULER_HANDSHAKE_SECONDS = 10.0

# -- seams: spec limits (sizes, aliases, counts) -----------------------------

#: Largest spec or hand file read [bytes]: the biggest shipped file is 3 kB;
#: 16 MiB leaves room for long generated lists and stops /dev/zero-like inputs
#: before they cost memory.
MAX_SPEC_BYTES = 16 * 1024 * 1024

#: Files up to this size without an alias ('*') are composed directly: they
#: cannot nest deeper than their byte count, which libyaml's recursive
#: composer handles (it crashes the process near 60,000 levels), nor hold
#: more nodes. Larger files, or any with an alias, are first counted on the
#: event stream (about 0.5 ms for a small spec).
YAML_FAST_BYTES = 4096

#: Most YAML nodes a spec may expand to, aliases counted at their full
#: expansion (an alias bomb of 600 bytes expands to 10⁹): the largest shipped
#: file has 367 nodes, and the list limits below need at most ~10⁵. Building
#: 2.5·10⁵ nodes takes ~1 s and ~80 MB.
MAX_YAML_NODES = 250_000

#: Deepest nesting of YAML collections (aliases expanded): specs need 7
#: levels; Python's recursion limit (~1000) must never be the one that stops
#: a deep document.
MAX_YAML_DEPTH = 32

#: Characters of an offending value shown in an error message: enough to
#: recognise it, and a huge value never makes a huge line.
MAX_SHOWN_CHARS = 200

#: Longest string value of a spec (paths, metric and method names): a path
#: holds at most 4096 bytes (PATH_MAX).
MAX_STRING_CHARS = 4096

#: Longest report name [UTF-8 bytes]: a file name holds 255 bytes, and the
#: longest suffix written beside a report (".workspace.csv.partial" and the
#: like) needs the rest.
MAX_NAME_BYTES = 200

#: Largest |x| of any number in a spec: no SI quantity of a grasp, a robot
#: or its load comes near 10¹²; products of a few such numbers stay finite
#: and far inside float64's range (a mass of 10³⁰⁸ times g is inf).
MAX_ABS_NUMBER = 1e12

#: Largest coordinate, length or size [m] (positions, anchors, shapes after
#: scale, centres of mass): 1000 km, beyond any robot or object; beyond it a
#: value is a unit slip and squares of it reach the solvers' scale limits.
MAX_LENGTH = 1e6

#: Smallest size of a primitive object after scale [m]: 0.1 µm. Measured on
#: a soft four-contact box: 60 nm still gives the 6 cm box's ε and forces,
#: 60 pm loses force closure and stalls clarabel (absolute tolerances of the
#: solvers are not scaled below it).
MIN_SIZE = 1e-7

#: Largest mass [kg]: a 1000 t load (the largest cable robots carry ~30 t).
MAX_MASS = 1e6

#: Largest friction coefficient μ [-]: at μ = 100 the cone's half-angle is
#: 89.4°; beyond it the cone is numerically a half-space (its edges
#: n + μ t are tangent to working precision) and the exact-cone programs lose
#: their interior (μ = 1e300 makes the solvers fail).
MAX_MU = 100.0

#: Smallest friction coefficient μ [-]: measured on a four-contact cube, ε
#: follows μ down to 1e-6 and is lost to rounding below 1e-9 (μ = 1e-300
#: makes clarabel stop without progress); below 1e-6 the cone is a ray for
#: every purpose: use model 'frictionless'.
MIN_MU = 1e-6

#: Smallest positive mu_torsion of a soft model [m]: a nanometre; 1e-300
#: makes clarabel stop without progress; below it use model 'point'.
MIN_MU_TORSION = 1e-9

#: Largest count of contacts, feet or cables in one spec: force programs
#: grow like its square; 1024 is two orders above any hand or robot.
MAX_CONTACTS = 1024

#: Largest sampling.candidates: memory grows ~750 B per candidate
#: (10⁷ reached 7.5 GB); 10⁶ is ~1 GB at most and an hour of one core.
MAX_CANDIDATES = 1_000_000

#: Largest sampling.max_draws (first contacts drawn): 20 per candidate, the
#: default's ratio, at the largest candidate count.
MAX_DRAWS = 20 * MAX_CANDIDATES

#: Largest sampling.approaches / sampling.approach_steps (poses checked per
#: grasp with a gripper): one per degree, 360.
MAX_APPROACHES = 360

#: Largest analysis.task_wrenches count: the task polytope's hull in 6-D
#: costs ~n log n; 10⁴ wrenches is far beyond any task description.
MAX_TASK_WRENCHES = 10_000

#: Largest analysis.robust.samples: each perturbed grasp costs a full
#: metric evaluation (ms); Dex-Net uses tens to hundreds.
MAX_ROBUST_SAMPLES = 10_000

#: Largest analysis.cone_edges: the linearised metrics' cost grows like
#: edges^k over k contacts; at 256 edges the linearisation error is 8e-5.
MAX_CONE_EDGES = 256

#: Largest synthesis.max_iterations.
MAX_SYNTHESIS_ITERATIONS = 100_000

#: Largest cable workspace grid (positions): a typo (1000 per axis) would
#: otherwise mean 10⁹ force programs.
MAX_WORKSPACE_POINTS = 1_000_000

#: Default σ's of the robust metrics when analysis.robust leaves them out:
#: Dex-Net-like uncertainty (Mahler et al. 2016) — μ ± 0.05, positions
#: ± 2 mm per axis, normals tilted by 0.05 rad (3°). Zero perturbation would
#: make 100 identical samples.
ROBUST_MU_SIGMA = 0.05
ROBUST_POSITION_SIGMA = 0.002
ROBUST_NORMAL_SIGMA = 0.05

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
#: (weak duality, ``graspcli.forces.certificates.certify_socp``); otherwise clarabel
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

#: Explicit contact normals may differ from the surface's inward normal at the
#: nearest surface point by this angle [deg] (``object.normal_tolerance``).
#: Hand-typed normals on faceted or rounded objects are off by a few degrees;
#: an outward normal is 180° off. 30° also admits a normal within 30° of a
#: box edge's faces or their bisector, and it is the mesh crease angle.
NORMAL_TOLERANCE_DEG = 30.0

#: Inward normals equal to this many decimals are one direction when the
#: candidates at an edge or corner are averaged: the triangles of one planar
#: face agree to ~1e-15, two distinct faces differ by far more than 1e-12.
NORMAL_DECIMALS = 12

#: Largest extent of a mesh object [m] outside [MIN, MAX] draws a units
#: warning: 1 mm is below any fingertip, 2 m above any object a hand holds;
#: a millimetre file loaded as metres is 1000x too big, so it lands outside.
MESH_EXTENT_MIN = 1e-3
MESH_EXTENT_MAX = 2.0

#: Mass over enclosed volume [kg/m^3] outside [MIN, MAX] draws a units warning:
#: expanded polystyrene is ~15 kg/m^3, osmium 22,590 kg/m^3; a millimetre file
#: read as metres makes a 0.3 kg object 1e-9 of water's density.
DENSITY_MIN = 10.0
DENSITY_MAX = 25000.0

#: Pieces of a multi-piece mesh touch or overlap when their bounding boxes do,
#: grown by this fraction of the object's diagonal (coplanar touching faces
#: must count; float rounding of exported vertices is ~1e-7 relative).
PIECE_TOUCH_RTOL = 1e-6

#: A piece's face is internal (inside the union) when a point this far outside
#: it, relative to the object's diagonal, lies inside another piece: off the
#: face's plane, so a coplanar touching face of a neighbour counts as covering
#: it, yet far below any real feature.
PIECE_OFFSET_RTOL = 1e-6

#: Pieces whose bounding boxes overlap but whose union loses less than this
#: fraction of their area do not overlap (the union's area is theirs to
#: rounding, ~1e-15 relative in float64): the mesh is left as read.
PIECE_AREA_RTOL = 1e-9

#: Generalised winding number above which a point is inside a closed surface
#: (1 inside, 0 outside; halfway is the surface itself).
WINDING_INSIDE = 0.5

# -- seams: grippers (mimic joints, opening, approach) -----------------------
#: A gripper keeps its lower joint limits as its opening unless another
#: configuration puts the fingertips farther apart by more than this fraction
#: of the width: well above the golden-section search's rounding (~1e-9 of a
#: limit span after 40 steps), so a jaw open at its lower limits keeps them
#: bit for bit, and far below any opening that matters.
OPENING_RTOL = 1e-6
#: Seeded draws inside the limit box that start the widest-opening search of
#: a gripper whose fingers have more than two free variables (a one- or
#: two-variable gripper is searched on a 33-point grid per variable): with the
#: box's corners and three golden-section sweeps this finds the widest
#: opening of serial fingers of a few joints; a spec may always give `open:`.
OPENING_SEARCH_DRAWS = 256
#: Given joint values of a coupled (mimic) joint and its master must satisfy
#: θ = m·θ_master + o to this [rad or m]: a tenth of PLACEMENT_TOL, so that a
#: consistent set of values written to 6 significant digits passes and the
#: fingertip error a mismatch could cause stays below the placement check.
COUPLING_TOL = 1e-5
#: A palm offset along the approach this small [m] is the rounding of a
#: joint solve that did not need the palm to move (a prismatic jaw closes
#: across the approach, so its offset column is orthogonal to the residual):
#: it is written as 0, six decades below PLACEMENT_TOL.
PALM_OFFSET_TOL = 1e-10
#: Clearances of two bodies (or of one body at two poses of the check) this
#: close [m] are a tie: a symmetric jaw's open fingertips are at one distance
#: but for the rounding of their poses (~1e-18 m), which another BLAS rounds
#: the other way. The first in the check's order is reported.
CLEARANCE_TIE_TOL = 1e-12


# -- core (redesign) ----------------------------------------------------------
# graspcli.contact.models
#: A given contact frame must be orthonormal, and its last column the unit
#: normal, to this absolute tolerance [-]: frames written to ~10 significant
#: digits pass, a frame off by a rounding that matters (or a mistyped entry)
#: does not.
FRAME_TOL = 1e-9
# graspcli.conic.clarabel_
#: clarabel's κ/τ ratio below which it declares infeasibility or
#: unboundedness (its own default): well above SOLVER_TOL, because the ratio
#: of a certificate shrinks more slowly than the residuals of an optimum.
CLARABEL_KTRATIO_TOL = 1e-8
# graspcli.quality.wrench_space
#: Primitive wrenches whose centred matrix has rank below p at this fraction
#: of their largest coordinate span a flat set: qhull is not called on them
#: (it would fail or return a sliver of rounding-sized volume).
HULL_RANK_RTOL = 1e-10
# graspcli.quality.algebraic
#: The analytic-centre Newton line search gives up halving below this step
#: [-]: the direction no longer decreases the barrier to double precision.
NEWTON_MIN_STEP = 1e-12
#: The ascent over the task ellipsoid stops halving its step below this
#: [-]: the sphere is then resolved far beyond the value's rounding.
ASCENT_MIN_STEP = 1e-10
#: Singular values of the scaled grasp map within this fraction of the
#: largest are one repeated value (a symmetric grasp's: equal to ~1e-15); the
#: ascent's starts project onto the whole eigenspace, not onto a basis of it.
ASCENT_EIGENSPACE_RTOL = 1e-6
#: An ascent start shorter than this fraction of the longest (a projection
#: that symmetry makes zero, ~1e-16) is dropped, and two whose |cos| is within
#: this of 1 are one start (±v are both tried).
ASCENT_DIRECTION_RTOL = 1e-9
# graspcli.quality.minkowski
#: Vertices within this fraction of the polytope's scale (at least 1) of a
#: facet's plane lie on it; the same tolerance decides a face's affine
#: dimension. Coordinates are cone primitives of size ~μ, exact to ~1e-16.
FACE_RTOL = 1e-9
#: A tile whose p×p system has |det| below this fraction of its largest
#: entry to the p-th power is degenerate (a lower-dimensional face tuple)
#: and has no volume.
TILE_SINGULAR_RTOL = 1e-12
# -- geometry, hands, sampling (redesign) ----------------------------------
#: |sin pitch| above 1 − this is gimbal lock for roll–pitch–yaw: roll and yaw
#: turn about the same axis, so roll is taken as 0. A few thousand ulps of 1,
#: so a rotation built at pitch = ±π/2 is caught after rounding.
RPY_GIMBAL_LOCK = 1e-12
#: Ellipsoid closest point: zero coordinates are nudged to this fraction of
#: the largest semi-axis so the Lagrange multiplier's pole is unambiguous for
#: points on an axis; the answer moves by O(this) relative only.
ELLIPSOID_POLE_NUDGE = 1e-10
#: The multiplier's bisection stops when its bracket is this small relative
#: to the multiplier: below float64's resolution (~2.2e-16), so it runs until
#: the bracket stops shrinking, i.e. to the last representable step.
ELLIPSOID_BISECTION_RTOL = 1e-17
#: Ellipsoid farthest point, Nelder–Mead refinement of the dense scan: angle
#: [rad] and distance [m] tolerances far below the scan's 1° spacing, so the
#: refinement reaches the maximum to rounding.
ELLIPSOID_FAR_XATOL = 1e-12
ELLIPSOID_FAR_FATOL = 1e-15
#: A given rotation (a chart's placement, a hand body's pose, a chain's home)
#: must satisfy ‖RᵀR − I‖ ≤ this elementwise: rotations written to ~9
#: significant digits pass, a scaled or sheared matrix does not.
ROTATION_ATOL = 1e-9
#: A revolute twist's axis (and a prismatic twist's direction) must be unit to
#: this: URDF axes normalised in float64 pass, an unnormalised axis does not.
UNIT_AXIS_TOL = 1e-9
#: Levenberg–Marquardt IK: after an accepted step the damping halves but never
#: below this fraction of the starting damping, so JᵀJ + λI stays well
#: conditioned at singular configurations.
IK_DAMPING_FLOOR = 1e-6
#: A motion segment is cut into ceil(Δt/h − this) steps, so that a duration
#: that is a whole number of steps up to rounding (0.3/0.1) is not given one more.
STEP_COUNT_ROUNDING = 1e-9
#: Grasp synthesis (MLS 5.5): Armijo sufficient-decrease constant (Nocedal &
#: Wright's usual value).
SYNTHESIS_ARMIJO_C = 1e-4
#: A step that moves every contact less than this fraction of the torque
#: length λ is no step: the descent has stalled (at a kink of a mesh, or at a
#: chart boundary).
SYNTHESIS_MIN_MOVE_RATIO = 1e-12
#: Non-periodic chart coordinates are kept this fraction of their range away
#: from the bounds, where charts such as the ellipsoid's are singular.
SYNTHESIS_BOUND_MARGIN = 1e-7
#: ψ (a sum of squared unit-free residuals) at or below this is converged: a
#: grasp with ψ = 0 to rounding.
SYNTHESIS_PSI_TOL = 1e-12
#: Pictures: the force scale bar is the first 1, 2, 5 × 10^k not below the
#: largest force less this relative rounding, so a force of exactly 2 N gets a
#: 2 N bar, not 5 N.
FORCE_BAR_RTOL = 1e-12
#: Pictures: a ground axis within this of a world axis (|u_k| > 1 − this) is
#: labelled as that axis; the contract's frame rule gives exact world axes for
#: axis-aligned gravity, so this only absorbs rounding of a tilted one.
WORLD_AXIS_TOL = 1e-9
#: Pictures: a workspace whose margins span less than this relative range is
#: drawn in one colour (the spread is rounding), with a readable colour bar.
FLAT_COLOUR_RANGE_RTOL = 1e-6
# -- pipeline (redesign) ----------------------------------------------------
#: Least elapsed time [s] a progress bar divides by for its units-per-second
#: rate: a clock tick far below any unit's cost, so the first unit's rate is
#: finite and every later one is the true rate.
PROGRESS_MIN_SECONDS = 1e-9
# -- graspcli.forces (redesign) ----------------------------------------------

#: Householder QR of Gᵀ (graspcli.forces.lmi.lane_qr) is trusted when
#: min |R_jj| / max |R_jj| exceeds this; below it (near rank deficiency, where
#: unpivoted QR can misjudge the rank) the SVD with RANK_RTOL decides. 1e-6
#: keeps every well-posed grasp on QR.
QR_RANK_RATIO = 1e-6

#: G x₀ = −w_ext counts as solved (graspcli.forces.lmi.reduction) when the
#: residual of the least-squares x₀ is below this fraction of the load's
#: scale: rounding of a QR or SVD solve is ~1e-15 relative, an inconsistent
#: load leaves a residual of the load's own size.
CONSISTENCY_RTOL = 1e-9

#: Floor [N] on the scale of the blocks at x₀ in the closed-form squeeze
#: start: the first step along the cone axes is at least this long, so a
#: start at the apex (no load) still moves inside.
SQUEEZE_SCALE_FLOOR = 1e-12

#: The exact line search (graspcli.forces.lmi.barrier) stops when Newton's
#: step on φ(α) changes α by less than this fraction of α (quadratic
#: convergence: ~1e-18 in φ) ...
LINE_SEARCH_STEP_RTOL = 1e-9
#: ... or the slope φ'(α) is below this fraction of the slope at α = 0.
LINE_SEARCH_SLOPE_RTOL = 1e-12

#: Damped Newton (graspcli.forces.lmi.newton) accepts a step that does not
#: decrease f once λ² is below NEWTON_ROUNDING_DECREMENT, if f grows by at
#: most NEWTON_ROUNDING_RTOL·|f| (two ulps: the step is then rounding).
NEWTON_ROUNDING_DECREMENT = 1e-6
NEWTON_ROUNDING_RTOL = 4e-16

#: Path following starts at t = ν / max(|f₀|, PATH_START_FLOOR): a floor
#: far below any objective value, which only avoids a division by zero.
PATH_START_FLOOR = 1e-12
#: Absolute Newton-decrement tolerance of each centring step of the path.
PATH_CENTRING_TOL = 1e-10
#: The last re-centring asks for rounding level, so that the ν/t bound on
#: the optimality gap holds to rounding.
PATH_FINAL_CENTRING_TOL = 1e-16

#: The Dikin step stays strictly inside the Dikin ellipsoid: α ≤ 1 − 1e-9
#: keeps P ≻ 0 with a margin above rounding (graspcli.forces.solvers.dikin).
DIKIN_STEP_CAP = 1.0 - 1e-9

#: Armijo fraction of the non-monotone gradient-flow step test (the usual
#: 1e-4 of Nocedal & Wright: almost any decrease is accepted).
ARMIJO_FRACTION = 1e-4

#: The primal–dual SOCP kernel (graspcli.forces.solvers.batched) moves its
#: start s inside the cones by 1 + α when it is outside by at most this
#: (CVXOPT coneqp's threshold), else by α + 1 from the boundary.
SOCP_START_SHIFT_TOL = 1e-8

#: Iterative refinement of the reduced KKT solve starts once the gap is
#: below this fraction of |f|: before that W⁻² is mild and the plain
#: Cholesky solve is accurate enough.
REFINE_BELOW = 1e-5

#: Pivot floor of the Cholesky factorisation of the equilibrated (unit-diagonal)
#: reduced KKT matrix: keeps it defined as W⁻² grows without bound; the
#: refinement on the full KKT system removes the perturbation.
REGULARIZATION = 1e-13

#: A multiplier of an active ray this far below zero (relative to the
#: largest) in the polished SOCP dual point is rounding and is set to 0
#: (graspcli.forces.certificates.certify_socp).
DUAL_ROUNDING_RTOL = 1e-14

#: generalized_inverse: G⁺(−w_ext) balances the load when its residual is
#: below this fraction of max(1, ‖w_ext‖); otherwise the load is outside the
#: range of G and the program is infeasible.
BALANCE_RTOL_GI = 1e-9

#: A weight matrix of an LMI objective is symmetric when M − Mᵀ is below
#: this fraction of max(1, max|M|) (graspcli.forces.program): rounding of a
#: matrix written in a spec, not an asymmetric one.
WEIGHT_SYMMETRY_RTOL = 1e-12
# -- spec (redesign) ----------------------------------------------------------

#: ``analysis.task_matrix`` is symmetric when A and Aᵀ agree to rtol 1e-9 and atol 1e-12·max|A|:
#: entries written to 9+ significant digits (or computed A = LLᵀ) pass, a typo in one entry does not.
TASK_MATRIX_SYMMETRY_RTOL = 1e-9
TASK_MATRIX_SYMMETRY_ATOL = 1e-12
# -- cable workspaces (capacity margin, wrench closure, interference) ---------

#: A choice of p − 1 generators of the available-wrench zonotope spans a facet
#: when their generalised cross product (generators scaled to unit length) is
#: longer than this: it is the product of the sines between them, ~1 for a
#: well-spread robot, exactly 0 (up to rounding, ~1e-16) for dependent ones
#: (cables in one plane through the attachment, parallel cables).
ZONOTOPE_FACET_RTOL = 1e-10

#: A pose is wrench-feasible over the required set when its capacity margin is
#: at least −this·max(1, Σ_i (t_max,i − t_min,i)) [N]: a required vertex on a
#: facet of the available set (rounding of the facet's offset, ~1e-16 relative
#: per cable) counts as inside, as the exact tension program says.
CAPACITY_FEASIBLE_RTOL = 1e-9

#: Two cables share an anchor or an attachment point closer than this [m]
#: (hand-typed coordinates repeat exactly; 1 µm is far below any winch or eyelet):
#: they meet there by design, so the pair is not tested for interference.
SHARED_CABLE_POINT_ATOL = 1e-6

#: Two segments are parallel (closest points not unique) when
#: (‖u‖²‖v‖² − (u·v)²) ≤ this·‖u‖²‖v‖², i.e. the sine of their angle below 1e-6.
SEGMENT_PARALLEL_RTOL = 1e-12

#: Against the platform's own shape, this much of each cable's centre line
#: beyond its attachment point (relative to the shape's bounding diagonal) is
#: left out: the cable starts on the platform by construction, and the
#: attachment point sits on the shape's surface only to the precision of
#: hand-typed coordinates (1e-4 of the platform's size).
CABLE_EXIT_RTOL = 1e-4

#: At most this many choices of p − 1 cables (facet candidates of the available
#: wrench set, binom(k, p − 1)) per pose for the capacity margin: 24 cables in
#: space (42 504), 316 in the plane; the largest built robots have 8–16 cables,
#: and each choice costs p determinants per pose.
MAX_CAPACITY_FACET_CHOICES = 50_000

# -- surface contacts, critical friction, friction margin (issue 18) -------------

#: ``min_friction``: the certified bracket lo ≤ μ* ≤ hi is closed once hi − lo
#: is below this (absolute, in units of μ) — the issue's stated accuracy; each
#: bound is proved in closed form, so the tolerance is not limited by the
#: solver's, only the number of steps it takes.
MIN_FRICTION_TOL = 1e-9

#: ``min_friction``: most exact-cone programs solved while closing the bracket.
#: Bisection alone halves it each step (60 steps take μ ≤ 1e9 to 1e-9); the
#: certificates usually close it in far fewer.
MIN_FRICTION_MAX_STEPS = 80

#: ``patch`` contacts: an ``edge`` direction whose part in the tangent plane is
#: shorter than this (for a unit edge) is parallel to the normal to rounding
#: and cannot orient the patch (sin of 1e-9 rad: no one means such an edge).
PATCH_EDGE_TOL = 1e-9
# -- graspcli.forces: the stacked driver and its kernels (issue 16) -----------

#: Iterative refinement of the batched SOCP kernel's KKT solve goes on while
#: each step cuts the residual ‖rhs − H Δy‖∞ to below this fraction of the
#: previous one (clarabel stops at a factor 5 as well): on the equilibrated
#: matrix a useful step gains digits, a step that gains less than a factor 5
#: is at the rounding floor of the residual itself.
REFINE_STOP_RATIO = 0.2

#: The batched SOCP kernel stops a problem whose certified bound on f − f*
#: (weak duality with its own dual iterate) has not fallen below
#: DUAL_STALL_FACTOR of its best value for this many iterations, and answers
#: with its best iterate (accepted only if that bound is within
#: GFO_CERT_RTOL·|f|). Past the optimum's last digits the bound only grows
#: (the dual residual is rounding amplified by W⁻²); three iterations tell a
#: real stall from one short step.
CERT_STALL_ITERATIONS = 3

# -- quality.hull_kernel (compiled NNLS start of the expanding polytope) --------

#: The compiled Lawson-Hanson NNLS stops when no column's gradient exceeds
#: this × machine ε × ‖A‖₁ × max(m, n): scipy.optimize.nnls's own rule, so the
#: compiled start picks the passive set the Python search's scipy call does.
NNLS_TOL_FACTOR = 10.0

# -- graspcli.closure: margin programs in the batched SOCP kernel (issue 16) ----

#: The margin program of a grasp is solved in the batched SOCP kernel only when
#: the cone axis a (Σ fn) keeps this fraction of its length ‖a‖ = √k off the
#: row space of the scaled grasp map (|R_pp| of the QR of [S G; aᵀ]ᵀ); below it
#: a·x = k is inconsistent with S G x = 0 to rounding and the reduced program
#: would be scaled by 1/R_pp. Such grasps take clarabel's path. The ratio is
#: QR_RANK_RATIO's, for the same reason (Householder QR without pivoting).
CLOSURE_AXIS_RTOL = 1e-6

#: Certified relative accuracy asked of the kernel on the margin program
#: (objective 2 − t, so |f| ∈ [1, 2] on closure grasps and the tolerance is
#: absolute in t to a factor 2). Far below GFO_GAP_RTOL: the kernel then
#: iterates until its certified bound stops falling (CERT_STALL_ITERATIONS)
#: and answers with its best certified iterate, ~1e-12 from t* instead of
#: ~1e-9 at GFO_GAP_RTOL (13 iterations instead of 9 for 4 point contacts,
#: 15 instead of 11 for 4 soft: twice the kernel's time, a tenth of a stacked
#: closure decision's), so that closure_margin is right to the report's 12
#: digits but for the last one or two. The acceptance rule is unchanged
#: (≤ GFO_CERT_RTOL·|f|, otherwise clarabel solves the grasp and says so).
CLOSURE_KERNEL_RTOL = 1e-13

# -- spec loading: the per-spec cost of reading a spec (issue 16, start-up) ----

#: A contact normal is screened as fine without the exact deviation when its
#: angle to one candidate inward normal, in scalar arithmetic, is below the
#: tolerance by this much [deg]: far above the rounding of either computation
#: (≈ 1e-12 rad, candidates rounded to NORMAL_DECIMALS), far below any
#: tolerance a spec states, so the screen never hides a reported normal.
NORMAL_SCREEN_MARGIN_DEG = 1e-6

# -- quality/sampling: candidate ranking, serialised reports (issue 16, pipeline) --

#: A sampled candidate ranked by ε is not measured when an upper bound on its
#: ε (a support value, graspcli.quality.wrench_space.epsilon_upper_bounds)
#: lies below the keep-th best measured ε by more than this fraction of its
#: primitive wrenches' scale. The bound and the compiled search each carry
#: ~1e-15 of the scale in rounding, qhull's joggled fallback ~1e-11: a margin
#: far above both keeps a rounding-level tie from dropping a candidate that
#: would rank in.
EPSILON_BOUND_RTOL = 1e-9

# -- forces: the batched kernel's stop on a dual ray (issue 16, whole CLI) ------

#: The batched SOCP kernel stops a lane whose dual iterate z (in the cone) has
#: ‖Nᵀz‖ ≤ this × (−h·z): z/(−h·z) is then a Farkas ray to this accuracy, so
#: the program has no admissible force, and further iterations only inflate z
#: (before this stop an infeasible program ran to GFO_MAXIT, 200 iterations, and
#: held its whole lane block that long). clarabel's own test of primal
#: infeasibility uses 1e-8; the stop only triggers the exact Farkas certificate
#: (graspcli.forces.certificates.farkas_certificate), and a program without
#: one is solved by clarabel as before, so the tolerance decides time, not verdicts.
#: (On 400 random programs, 153 infeasible, 148 stopped here within 31
#: iterations; the 5 others ran until the KKT matrix could not be factored,
#: and the driver's Farkas check took them too.)
SOCP_RAY_RTOL = 1e-8


# -- hands and synergies: ties and limits ------------------------------------
# graspcli.hands.properties
#: Singular values within this relative distance of the largest count as tied with it (a subspace of equally
#: unfollowable twists, whose representative is then the canonical one, not the one rounding gives).
TWIST_TIE_RTOL = 1e-9
# graspcli.kinematics.synergies
#: A posture set varies when its largest centred singular value exceeds this
#: fraction of the set's Frobenius norm. Centring identical postures leaves
#: rounding of ~1e-16 of their size (variance ~1e-32 rad²); joint angles are
#: measured or written to at most ~9 digits, so a spread below 1e-9 of the
#: postures' size is no motion of the hand.
POSTURE_VARIATION_RTOL = 1e-9
#: A posture is outside a joint limit when it passes it by more than this
#: [rad or m]: posture files written to nine decimals put a posture at a limit
#: within 1e-9 of it, which is at the limit, not past it.
POSTURE_LIMIT_SLACK = 1e-9
