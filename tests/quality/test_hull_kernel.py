"""The compiled wrench-space kernels against qhull: ε, ε∞ and the L1 volume, random and symmetric grasps."""
from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import ConvexHull, QhullError

from graspcli.contact.models import Contact
from graspcli.quality import wrench_space as ws
from graspcli.quality.expanding_polytope import boundary_distance
from graspcli.tol import LINEAR_GAP_RTOL
from graspcli.wrench.system import WrenchSystem


def _grasps(rng, model, k, count):
    out = []
    for _ in range(count):
        p = rng.normal(size=(k, 3))
        p /= np.linalg.norm(p, axis=1)[:, None]
        cs = tuple(Contact(q, -q + 0.4 * rng.normal(size=3), model, rng.uniform(0.3, 0.8),
                           0.02 if model == "soft" else 0.0) for q in p)
        out.append(WrenchSystem(cs, np.zeros(6), np.zeros(3), 1.0))
    return out


@pytest.mark.parametrize("model,k", [("point", 4), ("soft", 3), ("point", 5)])
def test_epsilon_matches_qhull(model, k):
    rng = np.random.default_rng(11)
    inside = 0
    for s in _grasps(rng, model, k, 30):
        W = ws.primitive_wrenches(s, 8)
        eps = ws.epsilon_of_primitives(W)
        assert abs(eps - ws.hull_epsilon(W)) <= 1e-9
        inside += eps > 0
    assert inside > 0  # some grasps hold the origin inside


def test_volume_matches_qhull():
    rng = np.random.default_rng(12)
    for s in _grasps(rng, "point", 4, 10):
        W = ws.primitive_wrenches(s, 8)
        assert ws.volume_l1(s, 8) == pytest.approx(ConvexHull(W).volume, rel=1e-12)


def test_large_sets_take_qhulls_hull_with_the_kernels_volume(monkeypatch):
    """Above KERNEL_HULL_POINTS qhull is the faster hull (benchmarks/quality.py --volume); the volume is the same."""
    from graspcli.quality import hull_kernel

    rng = np.random.default_rng(14)
    s = _grasps(rng, "point", 20, 1)[0]
    W = np.ascontiguousarray(ws.primitive_wrenches(s, 8))
    assert W.shape[0] > ws.KERNEL_HULL_POINTS
    compiled = ws.hull_volume(W[: ws.KERNEL_HULL_POINTS])  # at the limit: the compiled hull
    calls = []
    real = hull_kernel.hull_volume
    monkeypatch.setattr(hull_kernel, "hull_volume", lambda *a: calls.append(1) or real(*a))
    big = ws.hull_volume(W)
    assert calls == []  # qhull's hull
    assert big == pytest.approx(ConvexHull(W).volume, rel=1e-12)
    monkeypatch.setattr(ws, "KERNEL_HULL_POINTS", W.shape[0])  # the compiled hull of the same set
    assert ws.hull_volume(W) == pytest.approx(big, rel=1e-12) and calls == [1]
    monkeypatch.setattr(ws, "KERNEL_HULL_POINTS", 0)
    assert ws.hull_volume(W[: 128]) == pytest.approx(compiled, rel=1e-12)


def _compiled_volume(W):
    """The compiled beneath–beyond volume of W, as :func:`ws.hull_volume` calls it (nan: an update refused)."""
    from graspcli.quality import hull_kernel
    from graspcli.tol import CONVEX_RTOL, HULL_RANK_RTOL, VISIBLE_RTOL

    W = np.ascontiguousarray(W)
    idx, found = hull_kernel.affine_basis(W, HULL_RANK_RTOL)
    assert found
    scale = float(np.abs(W).max())
    return float(hull_kernel.hull_volume(W, idx, VISIBLE_RTOL * scale, max(10 * VISIBLE_RTOL * scale, CONVEX_RTOL * scale)))


def _box_face_grasp(rng, model):
    """3–5 contacts on the faces of an 8 cm box, normals into it: primitives nearly coplanar in many ways."""
    from graspcli.api import wrench_systems

    k = int(rng.integers(3, 6))
    pos, nrm = [], []
    for _ in range(k):
        axis, side = int(rng.integers(3)), float(rng.choice([-1.0, 1.0]))
        q = rng.uniform(-0.035, 0.035, 3)
        q[axis] = 0.04 * side
        n = np.zeros(3)
        n[axis] = -side
        pos.append(q.tolist())
        nrm.append(n.tolist())
    extra = {"mu_torsion": [rng.uniform(0.002, 0.01, k).tolist()]} if model == "soft" else {}
    (s,) = wrench_systems([pos], [nrm], mu=[rng.uniform(0.3, 1.0, k).tolist()], model=model, torque_length=0.04, **extra)
    return s


def test_the_compiled_volume_is_qhulls_whatever_the_points_order():
    """Four soft contacts on a box (a tester's case): the compiled insertion's surface folds over itself on
    near-coplanar primitives (three facets of 1324 lie over others in one hyperplane, the other way round).
    A sum of absolute cone volumes counted them twice: +7e-4 relative, in some point orders only. The
    signed sum over the combinatorially oriented facets cancels them."""
    from graspcli.api import wrench_systems

    pos = [[0.04, 0.029911983275940447, 0.013406264049391152], [-0.04, 0.0018677907134789118, -0.013321557696645234],
           [0.04, 0.006802003396778563, 0.012166140686355196], [-0.027822754596758346, -0.04, -0.007547919516392113]]
    nrm = [[-1.0, 0, 0], [1.0, 0, 0], [-1.0, 0, 0], [0, 1.0, 0]]
    (s,) = wrench_systems([pos], [nrm], mu=[[0.727, 0.952, 0.343, 0.535]], model="soft",
                          mu_torsion=[[0.0095, 0.0069, 0.0045, 0.0041]], torque_length=0.04)
    W = np.ascontiguousarray(ws.primitive_wrenches(s, 8))
    assert W.shape[0] <= ws.KERNEL_HULL_POINTS  # ws.hull_volume takes the compiled hull
    want = ConvexHull(W).volume
    rng = np.random.default_rng(0)
    for order in [np.arange(len(W))] + [rng.permutation(len(W)) for _ in range(6)]:
        assert _compiled_volume(W[order]) == pytest.approx(want, rel=1e-12)
        assert ws.hull_volume(W[order]) == pytest.approx(want, rel=1e-12)


@pytest.mark.parametrize("model", ["point", "soft"])
def test_the_compiled_volume_of_box_face_grasps_is_qhulls(model):
    """Random grasps on a box's faces, two point orders each: the compiled volume is qhull's to 1e-12 wherever it
    gives one (before the oriented sum, 11 of 900 point and 18 of 900 soft volumes were off, by up to 4e-2)."""
    rng = np.random.default_rng(3 if model == "point" else 4)
    given = 0
    for _ in range(100):
        W = np.ascontiguousarray(ws.primitive_wrenches(_box_face_grasp(rng, model), 8))
        try:
            want = ConvexHull(W).volume
        except QhullError:  # flat (all contacts on one face) or exactly symmetric: not the reference here
            continue
        for order in (np.arange(len(W)), rng.permutation(len(W))):
            v = _compiled_volume(W[order])
            if np.isfinite(v):  # nan: an update refused, and ws.hull_volume takes qhull's
                given += 1
                assert v == pytest.approx(want, rel=1e-12)
            assert ws.hull_volume(W[order]) == pytest.approx(want, rel=1e-12)
    assert given >= 150  # most of the 200 volumes are the compiled hull's


def test_a_large_set_qhull_cannot_take_unjoggled_goes_to_the_kernel(monkeypatch):
    from scipy.spatial import QhullError
    import scipy.spatial

    rng = np.random.default_rng(15)
    W = np.ascontiguousarray(ws.primitive_wrenches(_grasps(rng, "point", 20, 1)[0], 8))
    want = ConvexHull(W).volume

    def refuses(points, qhull_options=None):
        raise QhullError("QH6154 initial simplex is flat")

    monkeypatch.setattr(scipy.spatial, "ConvexHull", refuses)
    assert ws.hull_volume(W) == pytest.approx(want, rel=1e-12)  # the compiled hull, not a joggled one


@pytest.mark.parametrize("stacked", [False, True])
def test_volume_l1_declines_above_its_point_limit_and_says_so(monkeypatch, stacked):
    """Above VOLUME_L1_MAX_POINTS primitive wrenches the L1 volume is None, with the count in the evidence."""
    from graspcli.quality import QualityContext, evaluate
    from graspcli.quality.stack import evaluate_stack

    rng = np.random.default_rng(16)
    systems = _grasps(rng, "point", 4, 2) + _grasps(rng, "point", 3, 1)  # 32 and 24 primitive wrenches
    monkeypatch.setattr(ws, "VOLUME_L1_MAX_POINTS", 31)
    contexts = [QualityContext(s, 8) for s in systems]
    values = (evaluate_stack(["volume_l1"], contexts) if stacked
              else [evaluate(["volume_l1"], c) for c in contexts])
    assert [v["volume_l1"] is None for v in values] == [True, True, False]
    assert values[2]["volume_l1"] == pytest.approx(ConvexHull(ws.primitive_wrenches(systems[2], 8)).volume, rel=1e-12)
    assert contexts[0].evidence()["volume_l1"] == {"status": "declined", "primitive_wrenches": 32, "limit": 31}
    assert "volume_l1" not in contexts[2].evidence()


def test_epsilon_of_a_set_too_large_for_the_full_hull_is_the_certified_lower_end():
    """Fine cones on a cube's faces (512 primitives): the search cannot finish, and qhull's full hull took minutes
    and gigabytes; ε is the search's certified lower end, the bracket in the evidence, alike on both paths."""
    from graspcli.quality import QualityContext, evaluate
    from graspcli.quality.stack import evaluate_stack

    from graspcli.api import wrench_systems

    pos = [[0.03, 0, 0.01], [-0.03, 0, 0.01], [0, 0.03, -0.01], [0, -0.03, -0.01]]
    nrm = [[-1.0, 0, 0], [1.0, 0, 0], [0, -1.0, 0], [0, 1.0, 0]]
    (s,) = wrench_systems([pos], [nrm], mu=0.3)  # λ: the farthest contact from the reference point
    W = ws.primitive_wrenches(s, 128)
    assert W.shape[0] > ws.HULL_FALLBACK_MAX_POINTS
    br = ws.compiled_bracket(W)
    assert not br.converged and 0 < br.lower < br.upper <= br.lower * (1 + 1e-4)
    single, stacked = QualityContext(s, 128), QualityContext(s, 128)
    a = evaluate(["epsilon_l1"], single)["epsilon_l1"]
    (b,) = evaluate_stack(["epsilon_l1"], [stacked])
    assert a == b["epsilon_l1"] == br.lower
    want = {"status": "bracket", "lower": br.lower, "upper": br.upper, "primitive_wrenches": 512, "limit": 256}
    assert single.evidence()["epsilon_l1"] == stacked.evidence()["epsilon_l1"] == want
    # with 64 edges (256 primitives) the search finishes: ε is exact and no bracket is recorded
    small = QualityContext(s, 64)
    assert evaluate(["epsilon_l1"], small)["epsilon_l1"] == pytest.approx(
        ws.hull_epsilon(ws.primitive_wrenches(s, 64)), abs=1e-9)
    assert "epsilon_l1" not in small.evidence()


@pytest.mark.parametrize("stacked", [False, True])
def test_linf_bracket_where_the_minkowski_vertices_are_too_many(monkeypatch, stacked):
    """Where the Minkowski search stops short and the sum's vertex enumeration would build more than its limit of
    candidates (two soft contacts at 64 edges took 164 s and 460 MB that way), ε_∞ is the search's certified lower
    end and the bracket is in the evidence; within the limit the fallback's exact hull stays."""
    from graspcli.api import wrench_systems
    from graspcli.quality import QualityContext, evaluate
    from graspcli.quality.stack import evaluate_stack

    def epsilon_linf(s, edges):
        ctx = QualityContext(s, edges)
        value = (evaluate_stack(["epsilon_linf"], [ctx])[0] if stacked else evaluate(["epsilon_linf"], ctx))
        return value["epsilon_linf"], ctx.evidence()

    def search(s, edges):
        blocks = ws.contact_primitives(s, edges)
        W = np.vstack(blocks)
        bounds = np.cumsum([0] + [len(b) for b in blocks])
        return ws.compiled_bracket(W, bounds, tol=LINEAR_GAP_RTOL * len(blocks) * float(np.abs(W).max()))

    (s,) = wrench_systems([[[0, -0.05, 0], [0, 0.05, 0]]], [[[0, 1, 0], [0, -1, 0]]], mu=0.6, model="soft",
                          mu_torsion=0.01, torque_length=0.05)
    exact = search(s, 30)
    assert exact.converged
    monkeypatch.setattr(ws, "MAX_POINTS", 100)  # the search stops short, as it does at 64 edges
    br = search(s, 30)
    eps, evidence = epsilon_linf(s, 30)  # 32 primitives a contact: 33² = 1089 candidates
    assert not br.converged and eps == br.lower <= exact.lower < br.upper
    assert evidence["epsilon_linf"] == {"status": "bracket", "lower": br.lower, "upper": br.upper,
                                        "minkowski_points": 1089, "limit": ws.MINKOWSKI_FALLBACK_MAX_POINTS}
    monkeypatch.setattr(ws, "MAX_POINTS", 40)
    assert not search(s, 8).converged
    eps, evidence = epsilon_linf(s, 8)  # 10 a contact: 121 candidates, the exact hull
    assert eps == ws.hull_epsilon(ws.minkowski_vertices(ws.contact_primitives(s, 8))) and evidence == {}


def test_linf_matches_python_search():
    rng = np.random.default_rng(13)
    from graspcli.quality.wrench_space import contact_primitives, minkowski_support

    for s in _grasps(rng, "point", 3, 6):
        blocks = contact_primitives(s, 8)
        W = np.vstack(blocks)
        br = boundary_distance(minkowski_support(blocks), W, tol=LINEAR_GAP_RTOL * float(np.abs(W).max()) * 3)
        want = br.lower if br.lower > 1e-12 else 0.0
        assert ws.epsilon_linf(s, 8) == pytest.approx(want, abs=1e-9)


def test_symmetric_box_grasp():
    """Four point contacts on the faces of a cube: many coplanar primitives (the degenerate case)."""
    pos = [[0.05, 0, 0], [-0.05, 0, 0], [0, 0.05, 0.01], [0, -0.05, -0.01]]
    cs = tuple(Contact(np.array(p), -np.array(p) / np.linalg.norm(p), "point", 0.5) for p in pos)
    s = WrenchSystem(cs, np.zeros(6), np.zeros(3), 0.05)
    W = ws.primitive_wrenches(s, 8)
    assert abs(ws.epsilon_l1(s, 8) - ws.hull_epsilon(W)) <= 1e-9
    assert ws.volume_l1(s, 8) == pytest.approx(ConvexHull(W, qhull_options="QJ").volume, rel=1e-6)


def test_origin_outside_is_zero():
    cs = tuple(Contact(np.array([x, 0.0, 0.05]), np.array([0, 0, -1.0]), "point", 0.5) for x in (-0.05, 0.05, 0.0))
    s = WrenchSystem(cs, np.zeros(6), np.zeros(3), 0.05)
    assert ws.epsilon_l1(s, 8) == 0.0


def test_evaluate_stack_equals_evaluate():
    """The stacked metrics give, bit for bit, the values of the one-context path (mixed shapes)."""
    from graspcli.quality import QualityContext, evaluate
    from graspcli.quality.stack import evaluate_stack

    rng = np.random.default_rng(21)
    systems = _grasps(rng, "point", 4, 6) + _grasps(rng, "soft", 3, 6) + _grasps(rng, "point", 3, 4)
    names = ["epsilon_l1", "min_singular", "isotropy", "volume_l1", "epsilon_linf", "ellipsoid_volume", "psi"]
    got = evaluate_stack(names, [QualityContext(s, 8) for s in systems])
    for s, values in zip(systems, got):
        assert values == evaluate(names, QualityContext(s, 8))
        assert list(values) == names
    with pytest.raises(KeyError, match="unknown quality metric"):
        evaluate_stack(["no_such_metric"], [QualityContext(systems[0], 8)])
