"""Wrench-space measures: ε and volume (L1, L∞, exact cones) and the expanding-polytope search."""
from __future__ import annotations

import numpy as np
import pytest
from quality_cases import antipodal_point, cube4, planar_antipodal, random_closed, soft_box

from graspcli.closure import force_closure
from graspcli.contact.cones import dual_depth, slice_support
from graspcli.contact.cones import primitive_forces
from graspcli.quality import wrench_space as ws
from graspcli.quality.expanding_polytope import boundary_distance, finite_support, initial_simplex


def exact(system):
    fc = force_closure(system)
    return ws.epsilon_l1_exact_bracket(system, fc.internal_force if fc.force_closure else None)


# -- reference values (shared reference cases, cone_edges 8) ------------------

def test_reference_epsilon_and_volume():
    assert ws.epsilon_l1(cube4(), 8) == pytest.approx(0.132234, abs=1e-6)
    assert ws.volume_l1(cube4(), 8) == pytest.approx(0.0038032, abs=1e-7)
    assert ws.epsilon_l1(soft_box(), 8) == pytest.approx(0.188130, abs=1e-6)
    assert ws.epsilon_l1(antipodal_point(), 8) == 0.0
    assert ws.volume_l1(antipodal_point(), 8) == 0.0


@pytest.mark.parametrize("mu", [0.2, 0.5, 1.0, 2.0])
def test_planar_antipodal_closed_form(mu):
    # hull of (∓1, ∓μ, ∓μ)-type primitives: a disphenoid with inradius μ/√(μ² + 2)
    s = planar_antipodal(mu)
    want = mu / np.sqrt(mu**2 + 2)
    assert ws.epsilon_l1(s, 8) == pytest.approx(want, abs=1e-12)
    assert ws.volume_l1(s, 8) == pytest.approx(16 * mu**2 / 6, rel=1e-12)  # |det| = 16μ² over 3!
    # planar cones are exactly two edges: the exact-cone ε is the same number
    br = exact(s)
    assert br.converged and br.lower == pytest.approx(want, abs=1e-12)
    assert ws.epsilon_linf(s, 8) >= ws.epsilon_l1(s, 8)


# -- the fast search against a full hull ----------------------------------------

@pytest.mark.parametrize("k,model", [(3, "soft"), (4, "point"), (5, "point"), (4, "soft"), (3, "soft-linear")])
def test_search_matches_full_hull(k, model):
    rng = np.random.default_rng(10 + k)
    for _ in range(15):
        s = random_closed(rng, k, model)
        for E in (4, 8):
            W = ws.primitive_wrenches(s, E)
            assert ws.epsilon_l1(s, E) == pytest.approx(ws.hull_epsilon(W), abs=1e-9)


def test_search_matches_full_hull_planar():
    rng = np.random.default_rng(3)
    for _ in range(20):
        s = random_closed(rng, 3, "point", planar=True)
        W = ws.primitive_wrenches(s, 8)
        assert ws.epsilon_l1(s, 8) == pytest.approx(ws.hull_epsilon(W), abs=1e-9)


@pytest.mark.parametrize("E", [4, 8, 16, 32])
def test_search_on_symmetric_reference_grasps(E):
    for s in (cube4(), soft_box()):
        W = ws.primitive_wrenches(s, E)
        br = boundary_distance(finite_support(W), W, tol=1e-12)
        assert br.converged
        assert br.lower == pytest.approx(ws.hull_epsilon(W), abs=1e-9)


def test_search_bracket_is_certified():
    rng = np.random.default_rng(5)
    s = random_closed(rng, 4)
    W = ws.primitive_wrenches(s, 8)
    br = boundary_distance(finite_support(W), W, tol=1e-12)
    # the upper end is the support in the reported direction; the lower end is ≤ it
    assert br.upper == pytest.approx(float(np.max(W @ br.direction)), abs=1e-15)
    assert br.lower <= br.upper + 1e-15
    assert np.linalg.norm(br.direction) == pytest.approx(1.0)


def test_initial_simplex_holds_origin():
    rng = np.random.default_rng(0)
    W = ws.primitive_wrenches(random_closed(rng, 4), 8)
    S = initial_simplex(W)
    assert S.shape == (7, 6)
    # barycentric coordinates of the origin: all ≥ 0
    A = np.vstack((S.T, np.ones(7)))
    lam = np.linalg.solve(A, np.r_[np.zeros(6), 1.0])
    assert np.all(lam >= -1e-12)
    assert initial_simplex(W + 10.0) is None  # the origin is outside
    assert initial_simplex(W[:, :5] @ np.ones((5, 6))) is None  # flat set


# -- ε properties ---------------------------------------------------------------

def test_epsilon_zero_exactly_when_not_closed_exact_cones():
    assert exact(antipodal_point()).lower == 0.0
    rng = np.random.default_rng(7)
    closed = open_ = 0
    for _ in range(40):
        # random 3-contact point grasps are closed about half the time
        p = rng.normal(size=(3, 3))
        p /= np.linalg.norm(p, axis=1)[:, None]
        from graspcli.contact.models import Contact
        from graspcli.wrench.system import WrenchSystem

        s = WrenchSystem([Contact(q, -q + 0.3 * rng.normal(size=3), "point", 0.6) for q in p], np.zeros(6), np.zeros(3), 1.0)
        fc = force_closure(s)
        eps = ws.epsilon_l1_exact(s, fc.internal_force if fc.force_closure else None)
        assert (eps > 0) == fc.force_closure
        closed += fc.force_closure
        open_ += not fc.force_closure
    assert closed and open_


def test_linearised_epsilon_increases_and_converges_to_exact():
    rng = np.random.default_rng(21)
    for _ in range(4):
        s = random_closed(rng, 4, "point")
        br = exact(s)
        assert br.gap <= 1e-6 * br.upper  # 1e-8 when converged; a certified bracket either way
        prev = 0.0
        for E in (4, 8, 16, 32, 64, 128, 256):
            e = ws.epsilon_l1(s, E)
            assert e >= prev - 1e-12  # the 2E-gon contains the E-gon
            assert e <= br.upper + 1e-12  # inscribed cones: from below
            prev = e
        # an inscribed 256-gon loses at most 1 − cos(π/256) ≈ 7.5e-5 of μ
        assert br.lower - prev <= 1e-3 * br.lower


def test_exact_converges_on_generic_grasps():
    rng = np.random.default_rng(5)
    converged = 0
    for model in ("point", "soft"):
        for _ in range(5):
            br = exact(random_closed(rng, 4, model))
            converged += br.converged
            assert br.lower <= br.upper
            if br.converged:
                assert br.gap <= ws.EXACT_GAP_TOL
    assert converged >= 7


def test_soft_linearisation_stays_below_elliptic_cone():
    # the contract's soft primitives (edges + two torsion points) span the soft-linear
    # slice, inscribed in the elliptic one: the linearised values converge below it
    rng = np.random.default_rng(4)
    s = random_closed(rng, 3, "soft")
    br = exact(s)
    e128, e256 = ws.epsilon_l1(s, 128), ws.epsilon_l1(s, 256)
    assert e128 <= e256 <= br.upper + 1e-12
    assert e256 - e128 < 1e-2 * e256  # converged ...
    assert e256 < br.lower - 1e-2 * br.lower  # ... to something visibly below the elliptic cone's ε


def test_exact_on_symmetric_grasps_is_bracketed():
    for s, lin in ((cube4(), 0.1345393297541276), (soft_box(), 0.18964469895024733)):
        br = exact(s)
        assert br.lower <= br.upper
        assert br.upper - br.lower < 1e-3 * br.upper  # degenerate: the bracket may stop short of 1e-9
        assert ws.epsilon_l1(s, 32) == pytest.approx(lin, abs=1e-12)
        assert lin <= br.upper


def test_linf_at_least_l1_and_within_k_times():
    rng = np.random.default_rng(8)
    for k in (3, 4):
        for _ in range(5):
            s = random_closed(rng, k, "point")
            e1, einf = ws.epsilon_l1(s, 8), ws.epsilon_linf(s, 8)
            assert e1 <= einf + 1e-12
            assert einf <= k * e1 + 1e-9  # W_∞ ⊂ k·W_1


def test_linf_search_matches_hull_of_minkowski_vertices():
    rng = np.random.default_rng(9)
    s = random_closed(rng, 3, "point")
    V = ws.minkowski_vertices(ws.contact_primitives(s, 6))
    assert ws.epsilon_linf(s, 6) == pytest.approx(ws.hull_epsilon(V), abs=1e-9)


def test_volumes_planar_antipodal():
    s = planar_antipodal(0.5)
    # W_∞ = triangle(0, w1, w2) ⊕ triangle(0, w3, w4) in 3-D: 2.0 by direct hull
    assert ws.volume_linf(s, 8) == pytest.approx(2.0, rel=1e-12)
    assert ws.volume_linf(s, 8) >= ws.volume_l1(s, 8)


def test_slice_support_matches_dual_depth():
    rng = np.random.default_rng(2)
    for s in (random_closed(rng, 3, "soft"), random_closed(rng, 3, "soft-linear"), cube4(), planar_antipodal(0.4)):
        for c in s.contacts:
            for _ in range(10):
                y = rng.normal(size=c.dim)
                v, x = slice_support(c, y)
                assert v == pytest.approx(-dual_depth(c, -y), abs=1e-12)
                assert float(y @ x) == pytest.approx(v, abs=1e-12)
                assert x[c.normal_index] == 1.0


def test_transform_identity_is_epsilon():
    s = cube4()
    assert ws.epsilon_l1(s, 8, transform=np.eye(6)) == pytest.approx(ws.epsilon_l1(s, 8), abs=1e-15)
    assert ws.epsilon_l1(s, 8, transform=2 * np.eye(6)) == pytest.approx(2 * ws.epsilon_l1(s, 8), abs=1e-12)


# -- the L∞ volume by coherent tiling -------------------------------------------

def test_pyramid_faces():
    from graspcli.quality.minkowski import polytope_faces

    s = cube4()
    V = np.vstack((np.zeros((1, 3)), primitive_forces(s.contacts[0], 8)))
    counts = np.bincount([f.dim for f in polytope_faces(V)])
    assert counts.tolist() == [9, 16, 9, 1]  # apex + octagon: f-vector of a pyramid
    assert counts[0] - counts[1] + counts[2] == 2  # Euler
    base = [f for f in polytope_faces(V) if f.dim == 2 and 0 not in f.vertices][0]
    # the octagon's area in the basis of two of its edges: area / |det| of the basis
    B = base.basis
    gram = np.sqrt(np.linalg.det(B.T @ B))
    assert base.volume * gram == pytest.approx(2 * np.sqrt(2) * 0.3**2, rel=1e-12)  # regular octagon, circumradius μ


@pytest.mark.parametrize("case", ["planar", "point3", "soft2", "frictionless"])
def test_tiling_volume_matches_hull(case):
    rng = np.random.default_rng(30)
    s = {
        "planar": lambda: random_closed(rng, 3, "point", planar=True),
        "point3": lambda: random_closed(rng, 3, "point"),
        "soft2": lambda: random_closed(rng, 2, "soft"),
        "frictionless": lambda: random_closed(rng, 4, "point", planar=True).with_contacts(
            tuple(type(c)(c.position, c.normal, "frictionless") for c in random_closed(rng, 4, "point", planar=True).contacts)
        ),
    }[case]()
    E = 6
    want = ws._hull(ws.minkowski_vertices(ws.contact_primitives(s, E)))
    want = 0.0 if want is None else want.volume
    assert ws.volume_linf(s, E) == pytest.approx(want, rel=1e-9, abs=1e-15)


def test_tiling_volume_symmetric_and_flat():
    assert ws.volume_linf(cube4(), 8) == pytest.approx(1.2699420603199, rel=1e-9)  # qhull (joggled) agrees to 1e-11
    assert ws.volume_linf(soft_box(), 8) == pytest.approx(0.64512, rel=1e-12)
    assert ws.volume_linf(antipodal_point(), 8) == 0.0  # rank 5: flat


def test_tiling_volume_declines_above_its_budget():
    from graspcli.quality import QualityContext, evaluate

    assert ws.volume_linf(cube4(), 8, max_tuples=10) is None
    rng = np.random.default_rng(0)
    ctx = QualityContext(random_closed(rng, 5, "soft"), 8)
    assert evaluate(["volume_linf"], ctx) == {"volume_linf": None}  # 10⁹ tuples: declined at once
    ev = ctx.evidence()["volume_linf"]
    assert ev["status"] == "declined" and ev["face_tuples"] > ev["limit"]


def test_soft_box_exact_epsilon_is_the_torsion_limit():
    # the torque about the line through the two contacts is held by torsion alone:
    # |τ|/λ ≤ Σ μt fn/λ ≤ μt/λ = 0.2 per unit total normal force, and every other
    # direction is stronger, so ε = μt/λ exactly
    br = exact(soft_box())
    assert br.upper == pytest.approx(0.01 / 0.05, abs=1e-12)
    assert 0.2 - 1e-4 <= br.lower <= 0.2
    assert ws.epsilon_l1(soft_box(), 8) < br.lower  # the linearised one is weaker elsewhere
