"""Wrench-space measures (Ferrari & Canny 1992): ε and volume, L1 and L∞, linearised and exact.

Grasp wrench spaces, all λ-scaled (torques divided by λ, so every wrench is
in N per N of normal force):

* L1, linearised: ``W_1 = conv(∪_i P_i)`` with P_i the contact's primitive
  wrenches — each unit-normal cone edge (tips on the true cone boundary) and,
  for soft contacts, the two pure-torsion primitives (contract §4). It is the
  set of wrenches the contacts can apply with Σ fn ≤ 1 (once 0 is inside).
* L∞, linearised: ``W_∞ = ⊕_i conv({0} ∪ P_i)``, the Minkowski sum: every
  fn_i ≤ 1. ``W_1 ⊂ W_∞ ⊂ k·W_1``, so both hold the origin in their interior
  together and ``ε_∞ ≥ ε_1``.
* L1, exact: ``conv(∪_i S G_i (FC_i ∩ {fn = 1}))`` on the true cones, whose
  support function is in closed form
  (:func:`graspcli.contact.cones.slice_support`).

ε is the distance from the origin to the boundary (0 when the origin is not
strictly inside), computed by the expanding-polytope search of
:mod:`graspcli.quality.expanding_polytope` (on the finite sets compiled, in
:mod:`graspcli.quality.hull_kernel`, with the Python search as the fallback);
the L1 volume by the compiled hull (qhull where it refuses an update).

An optional ``transform`` T (p, p) measures the set T·W instead (the task
ellipsoid {F : FᵀAF ≤ 1} becomes the unit ball under T = A^{1/2}).
"""
from __future__ import annotations

import numpy as np

from graspcli.contact.cones import cone_depth, primitive_forces, slice_support
from graspcli.contact.models import ContactModel
from graspcli.contact.primitives import model_primitive_forces, stacked_primitive_forces
from graspcli.quality.expanding_polytope import (
    MAX_POINTS,
    DistanceBracket,
    Support,
    boundary_distance,
)
from graspcli.typed import FloatArray
from graspcli.wrench.system import WrenchSystem
from graspcli.tol import (
    CONVEX_RTOL,
    EPSILON_BOUND_RTOL,
    EXACT_GAP_TOL,
    EXACT_VISIBLE_RTOL,
    FLAT_RTOL,
    HULL_INTERIOR_TOL,
    HULL_RANK_RTOL,
    LINEAR_GAP_RTOL,
    ORIGIN_RTOL,
    VISIBLE_RTOL,
)


#: The exact search stops beyond this many inner-polytope vertices and
#: reports its certified bracket (``converged`` false). Generic grasps
#: converge with fewer than 80; exactly symmetric ones pile up coplanar
#: facets whose cost grows quickly.
EXACT_MAX_POINTS = 200


#: ``volume_linf`` declines (null) above this many face tuples, about three
#: minutes of work: four point contacts at E = 8 need 2·10⁵, five need 10⁷,
#: four soft contacts 2.3·10⁷; five soft contacts would take hours.
VOLUME_LINF_MAX_TUPLES = 30_000_000


def _scaled_contact_maps(system: WrenchSystem, transform: FloatArray | None = None) -> list[FloatArray]:
    """λ-row-scaled G_i (p, m_i) of every contact (physical x_i), times T when given.

    Slices of the system's cached grasp map: no contact map is rebuilt.
    """
    Gr = system.torque_scaled_grasp_map
    if transform is not None:
        Gr = np.asarray(transform, dtype=float) @ Gr
    o = system.offsets
    return [Gr[:, o[i] : o[i + 1]] for i in range(system.k)]


def contact_primitives(system: WrenchSystem, edges: int, transform: FloatArray | None = None) -> list[FloatArray]:
    """Per contact, its (E_i, p) λ-scaled primitive wrenches (times Tᵀ when given)."""
    maps = _scaled_contact_maps(system, transform)
    return [primitive_forces(c, edges) @ Gi.T for c, Gi in zip(system.contacts, maps)]


def primitive_wrenches(system: WrenchSystem, edges: int, transform: FloatArray | None = None) -> FloatArray:
    """(N, p) λ-scaled primitive wrenches of all contacts, contact by contact."""
    return np.vstack(contact_primitives(system, edges, transform))


def stacked_contact_primitives(systems: list[WrenchSystem], edges: int) -> list[FloatArray]:
    """Per contact i, the (n, E_i, p) primitive wrenches of n systems of one shape (same models, in order).

    Entry for entry :func:`contact_primitives` of each system: the same
    primitive forces (:func:`graspcli.contact.cones.primitive_forces`, laid
    out row-wise for spatial point and soft contacts) times the same slices
    of each cached λ-scaled grasp map, multiplied matrix by matrix.
    """
    s0 = systems[0]
    Gr = np.stack([s.torque_scaled_grasp_map for s in systems])
    out = []
    for i in range(s0.k):
        o0, o1 = s0.offsets[i], s0.offsets[i + 1]
        prim = stacked_primitive_forces([s.contacts[i] for s in systems], edges)
        out.append(prim @ Gr[:, :, o0:o1].transpose(0, 2, 1))
    return out


def _hull(points: FloatArray):
    """qhull's convex hull, or None when the points do not span the space.

    Exactly symmetric grasps make highly degenerate point sets (many
    coplanar points) on which qhull's merging can fail; those are retried
    with joggled input ('QJ': points moved by ~1e-11 of their scale), which
    always gives a simplicial hull whose volume and facet offsets are off by
    that much only.
    """
    from scipy.spatial import ConvexHull, QhullError

    if points.shape[0] <= points.shape[1]:
        return None
    centred = points - points.mean(axis=0)
    if np.linalg.matrix_rank(centred, tol=HULL_RANK_RTOL * max(1.0, np.abs(centred).max())) < points.shape[1]:
        return None
    try:
        return ConvexHull(points)
    except QhullError:
        try:
            return ConvexHull(points, qhull_options="QJ")
        except QhullError:
            return None


def _exact_hull(points: FloatArray):
    """qhull's hull of points that span the space, or None where qhull fails without joggling them.

    A set that needs the joggle (an exactly symmetric grasp's coplanar points) goes to the compiled
    hull instead, which is slower there but exact where the joggle is off by ~1e-11.
    """
    from scipy.spatial import ConvexHull, QhullError

    try:
        return ConvexHull(points)
    except QhullError:
        return None


def hull_epsilon(points: FloatArray) -> float:
    """ε of conv(points) from a full qhull hull: the reference the fast search must match."""
    hull = _hull(points)
    if hull is None:
        return 0.0
    d = float((-hull.equations[:, -1]).min())  # unit facet normals: offset = −distance
    return d if d > HULL_INTERIOR_TOL else 0.0


def _epsilon(bracket: DistanceBracket) -> float:
    return bracket.lower if bracket.lower > HULL_INTERIOR_TOL else 0.0


#: Where the compiled search cannot finish (near-coplanar primitives: fine cones on a box's faces), ε falls back
#: to qhull's full hull only up to this many primitive wrenches. The full hull's facets grow steeply: 4 point
#: contacts on a cube took 3.8 s and 1.8·10⁵ facets at 256 (64 edges), 19 s at 384, and at 512 more than a
#: minute and gigabytes. Beyond it ε is the search's certified lower end, with the bracket in the evidence
#: (:func:`epsilon_with_bracket`): 1e-5 relative wide at 512, 1e-4 at 1024 in that case.
HULL_FALLBACK_MAX_POINTS = 256


def compiled_bracket(W: FloatArray, bounds: FloatArray | None = None, tol: float | None = None) -> DistanceBracket:
    """The expanding-polytope bracket of conv(W), or with ``bounds`` of ⊕_b conv({0} ∪ W[b]), compiled.

    The same search, tolerances and stopping rule as :func:`boundary_distance`
    on :func:`finite_support` (or :func:`minkowski_support`), seeded with W
    itself, in :mod:`graspcli.quality.hull_kernel`. ``tol`` defaults to
    :data:`LINEAR_GAP_RTOL` of the points' scale.
    """
    from graspcli.quality import hull_kernel

    W = np.ascontiguousarray(W, dtype=float)
    n, p = W.shape
    simplex, found = hull_kernel.initial_simplex(W, ORIGIN_RTOL, FLAT_RTOL)
    if not found:
        return DistanceBracket(0.0, 0.0, None, 0, True)
    scale = float(np.max(np.abs(W)))
    visible_tol = VISIBLE_RTOL * scale
    convex_tol = max(10.0 * visible_tol, CONVEX_RTOL * scale)
    minkowski = bounds is not None
    bnd = np.asarray(bounds if minkowski else (0, n), dtype=np.int64)
    tol = LINEAR_GAP_RTOL * scale if tol is None else float(tol)
    cap = MAX_POINTS if minkowski else min(MAX_POINTS, n + p + 1)
    lower, upper, points, converged = hull_kernel.boundary_distance(
        W, bnd, minkowski, simplex, tol, visible_tol, convex_tol, cap)
    return DistanceBracket(float(lower), float(upper), None, int(points), bool(converged))


def epsilon_l1(system: WrenchSystem, edges: int = 8, transform: FloatArray | None = None) -> float:
    """Ferrari–Canny ε of the linearised L1 wrench space [N per N].

    .. math:: \\varepsilon_1 = \\min_{\\|u\\|=1} \\max_j u \\cdot w_j \\text{ if } 0 \\in
              \\operatorname{int} \\operatorname{conv}\\{w_j\\}, \\text{ else } 0

    The radius of the largest origin-centred ball inside the hull of the
    primitive wrenches: the smallest (λ-scaled) disturbance that breaks the
    grasp per unit total normal force. Equal to the smallest facet distance
    of the full hull (:func:`hull_epsilon`) to ~1e-15, at a fraction of its
    cost; the full hull is the fallback should the search meet a
    degenerate configuration it cannot resolve.
    """
    W = primitive_wrenches(system, edges, transform)
    return epsilon_of_primitives(W)


def epsilon_l1_stack(W: FloatArray) -> FloatArray:
    """(n,) ε of conv(W[j]) for a stack (n, N, p) of primitive wrench sets: one compiled call, the full hull
    for a set whose search cannot finish. Each value is :func:`epsilon_of_primitives`'s."""
    return epsilon_l1_stack_exact(W)[0]


def epsilon_l1_stack_exact(W: FloatArray) -> tuple[FloatArray, np.ndarray]:
    """(:func:`epsilon_l1_stack`, (n,) bool): which values are exact, not the lower end of a bracket
    (a set of more than HULL_FALLBACK_MAX_POINTS whose search did not finish: :func:`epsilon_with_bracket`)."""
    from graspcli.quality import hull_kernel

    W = np.ascontiguousarray(W, dtype=float)
    eps, converged = hull_kernel.epsilon_stack(W, ORIGIN_RTOL, FLAT_RTOL, LINEAR_GAP_RTOL, VISIBLE_RTOL,
                                               CONVEX_RTOL, HULL_INTERIOR_TOL, MAX_POINTS)
    if W.shape[1] > HULL_FALLBACK_MAX_POINTS:  # the search's certified lower end stays
        return eps, converged
    for j in np.flatnonzero(~converged):
        eps[j] = hull_epsilon(W[j])
    return eps, np.ones(len(eps), dtype=bool)


def epsilon_upper_bounds(W: FloatArray) -> FloatArray:
    """(n,) upper bounds on ε of conv(W[j]) for a stack (n, N, p) of primitive wrench sets [N per N].

    ε is the smallest support value h(u) = max_j u·w_j over unit directions u
    when the origin is inside, else 0, so ``max(0, h(u))`` bounds it for any
    unit u. The directions tried per set are ±e_i and ± its right singular
    vectors: the last ones are the directions in which the set is thinnest
    (for two soft fingers, the torque about the line through them, which
    only torsion resists), where the support is nearly ε. One stacked SVD,
    no hull.
    """
    W = np.asarray(W, dtype=float)
    axes = np.max(W, axis=1), -np.min(W, axis=1)  # h(±e_i), (n, p) each
    Vt = np.linalg.svd(W, full_matrices=False)[2]  # (n, p, p): unit right singular vectors as rows
    s = np.einsum("njp,nkp->nkj", W, Vt)  # (n, p, N): u_k·w_j
    h = np.minimum(np.max(s, axis=2), -np.min(s, axis=2))  # the better of ±u_k
    best = np.minimum(np.minimum(axes[0], axes[1]).min(axis=1), h.min(axis=1))
    return np.maximum(best, 0.0)


def epsilon_l1_top(W: FloatArray, keep: int) -> FloatArray:
    """(n,) ε of the stack (n, N, p) where it can be among the ``keep`` largest, NaN where it cannot.

    A candidate ranking by ε needs the exact value of its best ``keep`` only.
    The ``keep`` sets of largest :func:`epsilon_upper_bounds` are measured
    first (:func:`epsilon_l1_stack`); their smallest ε, T, is then at most
    the keep-th largest ε of the stack, so a set whose bound lies below T by
    more than :data:`~graspcli.tol.EPSILON_BOUND_RTOL` of its scale ranks
    below the best ``keep`` whatever its ε, and is not measured (NaN, which
    ranks last). Every other set is measured. The finite values are
    :func:`epsilon_l1_stack`'s, so the best ``keep`` and their order are
    those of measuring every set.
    """
    W = np.asarray(W, dtype=float)
    n = W.shape[0]
    if n <= keep:
        return epsilon_l1_stack(W)
    if keep <= 0:
        return np.full(n, np.nan)
    bound = epsilon_upper_bounds(W)
    margin = EPSILON_BOUND_RTOL * np.max(np.abs(W), axis=(1, 2))
    order = np.argsort(-bound, kind="stable")
    out = np.full(n, np.nan)
    first = order[:keep]
    out[first] = epsilon_l1_stack(W[first])
    rest = order[keep:]
    rest = rest[bound[rest] + margin[rest] >= out[first].min()]
    if rest.size:
        out[rest] = epsilon_l1_stack(W[rest])
    return out


def primitives_of_maps(Gr: FloatArray, model: ContactModel, mu: float, mu_torsion: float, edges: int) -> FloatArray:
    """(n, k·E', p) primitive wrenches of n spatial grasps of k contacts of one model from their
    λ-row-scaled grasp maps Gr (n, p, k·m_i): :func:`primitive_wrenches` of each, as one stack."""
    model = ContactModel(model)
    dim = model.dim(False)
    prim = model_primitive_forces(model, mu, mu_torsion, edges)
    k = Gr.shape[2] // dim
    return np.concatenate([prim @ Gr[:, :, i * dim:(i + 1) * dim].transpose(0, 2, 1) for i in range(k)], axis=1)


def epsilon_of_primitives(W: FloatArray) -> float:
    """ε of conv(W) for (N, p) primitive wrenches: the compiled search, the full hull where it cannot finish
    (up to HULL_FALLBACK_MAX_POINTS primitives; beyond, the search's certified lower end: :func:`epsilon_with_bracket`)."""
    return epsilon_with_bracket(W)[0]


def epsilon_with_bracket(W: FloatArray) -> tuple[float, DistanceBracket | None]:
    """(:func:`epsilon_of_primitives`, the search's bracket when ε is its lower end, else None)."""
    br = compiled_bracket(W)
    if br.converged:
        return _epsilon(br), None
    if W.shape[0] > HULL_FALLBACK_MAX_POINTS:
        return _epsilon(br), br
    return hull_epsilon(W), None


def minkowski_support(blocks: list[FloatArray]) -> Support:
    """Support oracle of ⊕_i conv({0} ∪ blocks[i]) (each (E_i, p))."""
    stacked = np.vstack(blocks)
    bounds = np.cumsum([0] + [b.shape[0] for b in blocks])
    p = stacked.shape[1]

    def support(u: FloatArray) -> tuple[float, FloatArray]:
        s = stacked @ u
        total, point = 0.0, np.zeros(p)
        for a, b in zip(bounds[:-1], bounds[1:]):
            j = a + int(np.argmax(s[a:b]))
            if s[j] > 0.0:  # else the contact's best is to push nothing (the 0 vertex)
                total += float(s[j])
                point = point + stacked[j]
        return total, point

    return support


def epsilon_linf(system: WrenchSystem, edges: int = 8, transform: FloatArray | None = None) -> float:
    """ε of the linearised L∞ wrench space ⊕_i conv({0} ∪ P_i) [N per N].

    The largest disturbance (λ-scaled) resisted in every direction with every
    normal force ≤ 1. The Minkowski sum's support is the sum of the contacts'
    supports, so its vertices are never enumerated. ``ε_∞ ≥ ε_1``.
    """
    return epsilon_linf_of_blocks(contact_primitives(system, edges, transform))


def epsilon_linf_of_blocks(blocks: list[FloatArray]) -> float:
    """ε of ⊕_i conv({0} ∪ blocks[i]) for per-contact (E_i, p) primitive wrenches (see :func:`epsilon_linf`)."""
    return epsilon_linf_with_bracket(blocks)[0]


#: Where the compiled Minkowski search cannot finish, ε_∞ falls back to qhull's hull of the sum's vertices only
#: while that enumeration builds at most this many candidate points in a step. Its cost grows steeply: two soft
#: contacts took 1.1 s at 16 edges (361 candidates), 12 s at 32 (1225), and at 64 (4489) 164 s and 460 MB, at
#: 256 edges 4.2 GB. Beyond it ε_∞ is the search's certified lower end, with the bracket in the evidence.
MINKOWSKI_FALLBACK_MAX_POINTS = 1024


def epsilon_linf_with_bracket(blocks: list[FloatArray]) -> tuple[float, DistanceBracket | None, int]:
    """(:func:`epsilon_linf_of_blocks`, the search's bracket when ε is its lower end else None, and then the
    candidate points of the vertex enumeration's refused step, else 0)."""
    W = np.vstack(blocks)
    # W_1 ⊂ W_∞ and the origin is interior to one iff to the other: the
    # primitives are the seeds.
    bounds = np.cumsum([0] + [b.shape[0] for b in blocks])
    br = compiled_bracket(W, bounds, tol=LINEAR_GAP_RTOL * float(np.max(np.abs(W))) * len(blocks))
    if br.converged:
        return _epsilon(br), None, 0
    V, candidates = minkowski_vertices_within(blocks, MINKOWSKI_FALLBACK_MAX_POINTS)
    if V is None:
        return _epsilon(br), br, candidates
    return hull_epsilon(V), None, 0


def minkowski_vertices(blocks: list[FloatArray]) -> FloatArray:
    """Vertices of ⊕_i conv({0} ∪ blocks[i]), adding one contact at a time.

    Each partial sum is pruned to its hull vertices before the next contact
    is added, so the candidate count stays near (vertices so far) × (E + 1)
    rather than Π(E_i + 1).
    """
    return minkowski_vertices_within(blocks, None)[0]


def minkowski_vertices_within(blocks: list[FloatArray], limit: int | None) -> tuple[FloatArray | None, int]:
    """(:func:`minkowski_vertices`, 0), or (None, the step's candidate count) when a step would build more than
    ``limit`` candidate points (checked before that step's hull is built)."""
    p = blocks[0].shape[1]
    current = np.zeros((1, p))
    for b in blocks:
        if limit is not None and current.shape[0] * (b.shape[0] + 1) > limit:
            return None, current.shape[0] * (b.shape[0] + 1)
        cand = (current[:, None, :] + np.vstack((np.zeros((1, p)), b))[None, :, :]).reshape(-1, p)
        cand = np.unique(np.round(cand, 14), axis=0)
        hull = _hull(cand)
        current = cand if hull is None else cand[hull.vertices]
    return current, 0


#: volume_l1 declines (None) above this many primitive wrenches: a 6-D hull's facets, and with them its time
#: and memory, grow steeply with the points (qhull: 20 s and 0.7 GB at 2048 points, 256 point contacts with 8
#: edges; 86 s and 1.8 GB at 4096), and a default metric must not cost a batch its memory.
VOLUME_L1_MAX_POINTS = 2048


def volume_l1(system: WrenchSystem, edges: int = 8) -> float | None:
    """Volume of the linearised L1 wrench space [(N per N)^p]; 0 when it is flat; None above VOLUME_L1_MAX_POINTS."""
    return volume_of_primitives(primitive_wrenches(system, edges))


def volume_of_primitives(points: FloatArray) -> float | None:
    """:func:`hull_volume` of a grasp's primitive wrenches, or None (declined) above VOLUME_L1_MAX_POINTS of them."""
    return None if points.shape[0] > VOLUME_L1_MAX_POINTS else hull_volume(points)


#: Above this many points qhull's hull is the faster: its conflict lists find the facets a new point
#: sees, where the compiled insertion scans them all, and a 6-D hull of a few hundred points has 10⁵
#: facets. ``python benchmarks/quality.py --volume`` (random force-closure point grasps of a sphere, 8
#: edges) measured qhull/kernel time at 1.41 for 64 points, 0.81 for 128, 0.70 for 192 and 0.41 for 512;
#: the crossover moves with the grasp (inward normals on a sphere: 1.17 at 128, 0.94 at 192). The two
#: volumes agree to ~1e-14, on grasps on a box's faces too, whose nearly coplanar primitives fold the
#: compiled hull's surface (its signed sum over oriented facets cancels the fold; see hull_kernel.hull_volume).
KERNEL_HULL_POINTS = 128


def hull_volume(points: FloatArray) -> float:
    """Volume of conv(points) [(units)^p]: the compiled beneath–beyond hull up to KERNEL_HULL_POINTS points, qhull
    beyond that and where the compiled one refuses; 0 when flat."""
    from graspcli.quality import hull_kernel

    points = np.ascontiguousarray(points, dtype=float)
    idx, found = hull_kernel.affine_basis(points, HULL_RANK_RTOL)
    if not found:
        return 0.0
    if points.shape[0] > KERNEL_HULL_POINTS:
        hull = _exact_hull(points)
        if hull is not None:
            return float(hull.volume)
    scale = float(np.max(np.abs(points)))
    visible_tol = VISIBLE_RTOL * scale
    vol = float(hull_kernel.hull_volume(points, idx, visible_tol, max(10.0 * visible_tol, CONVEX_RTOL * scale)))
    if np.isfinite(vol):
        return vol
    hull = _hull(points)
    return 0.0 if hull is None else float(hull.volume)


def linf_polytopes(system: WrenchSystem, edges: int) -> list[FloatArray]:
    """Per contact, the vertices of C_i = conv({0} ∪ primitive forces) (E_i + 1, m_i)."""
    return [np.vstack((np.zeros((1, c.dim)), primitive_forces(c, edges))) for c in system.contacts]


def volume_linf(system: WrenchSystem, edges: int = 8, max_tuples: int = VOLUME_LINF_MAX_TUPLES) -> float | None:
    """Volume of the linearised L∞ wrench space ⊕_i conv({0} ∪ P_i) [(N per N)^p].

    By the coherent tiling of :mod:`graspcli.quality.minkowski` (no facets,
    exact up to rounding): W∞ = Σ_i S G_i C_i with C_i = conv({0} ∪
    primitive forces) in the contact's force coordinates. 0 when flat.
    None when the tiling would solve more than ``max_tuples`` face tuples
    (its cost, ~5 µs each; see :data:`VOLUME_LINF_MAX_TUPLES`).
    """
    from graspcli.quality.minkowski import minkowski_volume, tile_count

    maps = _scaled_contact_maps(system)
    polytopes = linf_polytopes(system, edges)
    if tile_count(polytopes, system.p) > max_tuples:
        return None
    return minkowski_volume(maps, polytopes)


# -- the exact cones ----------------------------------------------------------

def exact_support(system: WrenchSystem, transform: FloatArray | None = None) -> Support:
    """Support oracle of the exact L1 wrench space conv(∪_i S G_i (FC_i ∩ {fn = 1}))."""
    maps = _scaled_contact_maps(system, transform)

    def support(u: FloatArray) -> tuple[float, FloatArray]:
        best, point = -np.inf, None
        for c, Gi in zip(system.contacts, maps):
            v, x = slice_support(c, Gi.T @ u)
            if v > best:
                best, point = v, Gi @ x
        return float(best), point

    return support


def exact_seeds(system: WrenchSystem, internal_force: FloatArray | None, transform: FloatArray | None = None) -> FloatArray:
    """Points of the exact wrench space whose hull holds the origin when the grasp is closed.

    The 8-edge primitives, plus S G_i x_i/fn_i for an internal force x: those
    k points carry the origin as the convex combination with weights fn_i.
    """
    seeds = [primitive_wrenches(system, 8, transform)]
    if internal_force is not None:
        maps = _scaled_contact_maps(system, transform)
        for c, Gi, xi in zip(system.contacts, maps, system.blocks(internal_force)):
            fn = float(xi[c.normal_index])
            if fn > 0 and cone_depth(c, xi) >= 0:  # a point of the slice, so of W: keeps the bound certified
                seeds.append((Gi @ (xi / fn))[None, :])
    return np.vstack(seeds)


def epsilon_l1_exact_bracket(
    system: WrenchSystem,
    internal_force: FloatArray | None,
    *,
    tol: float = EXACT_GAP_TOL,
    transform: FloatArray | None = None,
) -> DistanceBracket:
    """The bracket [lower, upper] ∋ ε of the exact L1 wrench space.

    ``internal_force`` is the closure certificate, when there is one (its
    points let the search start on grasps too weak for the 8-edge cones).
    Without it the search starts from the 8-edge primitives alone: a grasp
    that is not force closure cannot have them around the origin (they lie
    in the exact wrench space), so its bracket is [0, 0].
    """
    seeds = exact_seeds(system, internal_force, transform)
    return boundary_distance(
        exact_support(system, transform), seeds, tol=tol, max_points=EXACT_MAX_POINTS,
        visible_rtol=EXACT_VISIBLE_RTOL, convex_tol=0.1 * tol, pencil=True,
    )


def epsilon_l1_exact(system: WrenchSystem, internal_force: FloatArray | None, tol: float = EXACT_GAP_TOL) -> float:
    """Ferrari–Canny ε on the exact friction cones [N per N], to within ``tol``.

    The certified lower end of a bracket [lower, upper] ∋ ε whose width is at
    most ``tol`` (:data:`EXACT_GAP_TOL`): the inner polytope of support
    points of the true wrench space has every facet at least ``lower`` from
    the origin, and the support in its closest facet's normal is ``upper``.
    Linearised cones are inscribed, so every ``epsilon_l1`` at any
    ``cone_edges`` is ≤ upper, and they converge to it as the edges grow.
    Exactly 0 when the grasp is not force closure on the exact cones.
    """
    return _epsilon(epsilon_l1_exact_bracket(system, internal_force, tol=tol))
