"""Force closure on exact cones: MLS theorems, Table 5.3, certificates, invariance."""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.closure import force_closure, verify_internal_force, verify_separating_wrench
from graspcli.contact import Contact
from graspcli.wrench import WrenchSystem

from conftest import box_contacts, random_rotation, sphere_grasp


def system(contacts, lam=0.05):
    d = contacts[0].position.size
    return WrenchSystem(tuple(contacts), np.zeros(3 if d == 2 else 6), np.zeros(d), lam)


def check_certificate(s, r):
    """Every verdict is re-checked from its certificate alone."""
    assert r.verified
    if r.force_closure:
        assert r.rank == s.p
        chk = verify_internal_force(s, r.internal_force)
        assert chk.ok and chk.value == pytest.approx(r.margin, rel=1e-9)
    else:
        assert r.margin == 0.0
        v = r.separating_wrench
        assert verify_separating_wrench(s, v).ok
        assert np.linalg.norm(v) == pytest.approx(1.0)


def _angle(a, b):
    return np.arccos(np.clip(a @ b / np.linalg.norm(a) / np.linalg.norm(b), -1, 1))


def test_planar_antipodal_theorem(rng):
    """MLS Theorem 5.6: two planar point contacts close iff the segment lies inside both cones."""
    checked = 0
    while checked < 150:
        p1, p2 = rng.uniform(-0.05, 0.05, 2), rng.uniform(-0.05, 0.05, 2)
        if np.linalg.norm(p2 - p1) < 1e-2:
            continue
        mu = rng.uniform(0.2, 1.0)
        d = p2 - p1
        n1 = d / np.linalg.norm(d) + rng.normal(size=2) * 0.6
        n2 = -d / np.linalg.norm(d) + rng.normal(size=2) * 0.6
        a1, a2 = _angle(d, n1), _angle(-d, n2)
        half = np.arctan(mu)
        if min(abs(a1 - half), abs(a2 - half)) < 2e-3:
            continue  # too near the boundary to be a fair test of a strict inequality
        s = system([Contact(p1, n1, "point", mu), Contact(p2, n2, "point", mu)])
        r = force_closure(s)
        assert r.force_closure == (a1 < half and a2 < half)
        check_certificate(s, r)
        checked += 1


def test_spatial_antipodal_theorem_with_soft_fingers(rng):
    """MLS Theorem 5.7: two soft contacts close iff the segment lies inside both cones."""
    checked = 0
    while checked < 60:
        p1, p2 = rng.uniform(-0.05, 0.05, 3), rng.uniform(-0.05, 0.05, 3)
        if np.linalg.norm(p2 - p1) < 1e-2:
            continue
        mu = rng.uniform(0.2, 1.0)
        d = (p2 - p1) / np.linalg.norm(p2 - p1)
        n1, n2 = d + rng.normal(size=3) * 0.5, -d + rng.normal(size=3) * 0.5
        a1, a2, half = _angle(d, n1), _angle(-d, n2), np.arctan(mu)
        if min(abs(a1 - half), abs(a2 - half)) < 2e-3:
            continue
        s = system([Contact(p1, n1, "soft", mu, 0.005), Contact(p2, n2, "soft", mu, 0.005)])
        r = force_closure(s)
        assert r.force_closure == (a1 < half and a2 < half)
        check_certificate(s, r)
        checked += 1


def test_table_5_3_two_point_contacts_never_close(rng):
    """No torque about the line through two point contacts: rank G ≤ 5."""
    for _ in range(30):
        s = sphere_grasp(rng, 2, "point", mu=rng.uniform(0.1, 2.0))
        r = force_closure(s)
        assert not r.force_closure and r.rank <= 5
        check_certificate(s, r)
        # the certificate is the torque about the contact line (up to the force part)
        line = s.contacts[1].position - s.contacts[0].position
        v = r.separating_wrench
        np.testing.assert_allclose(abs(v[3:] @ line) / np.linalg.norm(line), np.linalg.norm(v[3:]), rtol=1e-6)


def test_table_5_3_three_and_six_frictionless_never_close(rng):
    for k in (3, 6):
        for _ in range(20):
            s = sphere_grasp(rng, k, "frictionless")
            # perturb off the sphere so that torques are not all zero
            cs = [Contact(c.position * (1 + 0.3 * rng.uniform()), c.normal + 0.3 * rng.normal(size=3), "frictionless")
                  for c in s.contacts]
            s = system(cs)
            r = force_closure(s)
            assert not r.force_closure
            check_certificate(s, r)


def test_table_5_3_seven_frictionless_close_a_cube():
    """7 frictionless contacts suffice on a polyhedron (MLS Table 5.3)."""
    pts = [([0.05, -0.001, -0.031], [-1, 0, 0]), ([-0.05, 0.019, 0.01], [1, 0, 0]),
           ([0.035, 0.05, -0.006], [0, -1, 0]), ([0.019, -0.05, 0.017], [0, 1, 0]),
           ([0.007, -0.004, 0.05], [0, 0, -1]), ([0.041, -0.009, -0.05], [0, 0, 1]),
           ([-0.014, 0.05, 0.043], [0, -1, 0])]
    s = system([Contact(p, n, "frictionless") for p, n in pts], lam=0.0866)
    r = force_closure(s)
    assert r.force_closure
    check_certificate(s, r)
    # dropping any one contact breaks closure (7 is the minimum)
    for i in range(7):
        s6 = system([Contact(p, n, "frictionless") for j, (p, n) in enumerate(pts) if j != i], lam=0.0866)
        r6 = force_closure(s6)
        assert not r6.force_closure
        check_certificate(s6, r6)


def test_table_5_3_positive_cases():
    """Four point contacts close a cube, two soft contacts a box, three point contacts a disk."""
    s = system(box_contacts())
    r = force_closure(s)
    assert r.force_closure
    check_certificate(s, r)
    s = system([Contact([0, -0.05, 0], [0, 1, 0], "soft", 0.6, 0.01), Contact([0, 0.05, 0], [0, -1, 0], "soft", 0.6, 0.01)])
    assert force_closure(s).force_closure
    th = 2 * np.pi * np.arange(3) / 3
    disk = [Contact(0.04 * np.array([np.cos(t), np.sin(t)]), -np.array([np.cos(t), np.sin(t)]), "point", 0.3) for t in th]
    s = system(disk, lam=0.04)
    r = force_closure(s)
    assert r.force_closure
    check_certificate(s, r)
    # three frictionless contacts never close a planar grasp (p + 1 = 4 needed)
    s = system([Contact(c.position, c.normal, "frictionless") for c in disk], lam=0.04)
    r = force_closure(s)
    assert not r.force_closure
    check_certificate(s, r)


@pytest.mark.parametrize("model", ["point", "soft", "soft-linear", "frictionless"])
def test_certificates_verify_on_random_grasps(rng, model):
    verdicts = set()
    for _ in range(25):
        k = int(rng.integers(2, 6)) if model != "frictionless" else int(rng.integers(5, 10))
        s = sphere_grasp(rng, k, model, mu=rng.uniform(0.1, 1.0))
        cs = [Contact(c.position, c.normal + 0.2 * rng.normal(size=3), model, c.mu, c.mu_torsion) for c in s.contacts]
        s = system(cs)
        r = force_closure(s)
        check_certificate(s, r)
        verdicts.add(r.force_closure)
    if model != "frictionless":
        assert verdicts == {True, False}  # both branches were exercised


def test_rigid_motion_leaves_verdict_and_margin_unchanged(rng):
    for model in ("point", "soft", "soft-linear"):
        for _ in range(8):
            s = sphere_grasp(rng, 3, model, mu=0.6)
            r = force_closure(s)
            R, t = random_rotation(rng), rng.normal(size=3)
            r2 = force_closure(s.moved(R, t))
            assert r2.force_closure == r.force_closure
            assert r2.margin == pytest.approx(r.margin, abs=1e-7)


def test_length_scaling_leaves_margin_unchanged(rng):
    for _ in range(8):
        s = sphere_grasp(rng, 3, "soft", mu=0.5, mu_torsion=0.01)
        k = 7.0
        cs = [Contact(k * c.position, c.normal, c.model, c.mu, k * c.mu_torsion) for c in s.contacts]
        s2 = WrenchSystem(tuple(cs), s.external_wrench, k * s.reference_point, k * s.torque_length)
        r, r2 = force_closure(s), force_closure(s2)
        assert r.force_closure == r2.force_closure
        assert r2.margin == pytest.approx(r.margin, abs=1e-7)


def test_boundary_grasp_is_not_called_closed():
    """Planar antipodal pair with the segment exactly on both cone edges: not strictly inside."""
    mu = 0.5
    n = np.array([1.0, mu])  # the segment along x makes angle atan(mu) with n
    s = system([Contact([-0.05, 0.0], n, "point", mu), Contact([0.05, 0.0], [-1.0, mu], "point", mu)])
    r = force_closure(s)
    assert not r.force_closure
    check_certificate(s, r)


# -- closure_margin in closed form (README: the depth min_i (fn_i − ‖ft_i‖/μ) of the best internal
#    force with mean normal force 1; 1 when an internal force needs no friction) -----------------

def test_margin_is_one_for_opposed_normals():
    soft = [Contact([0, -0.05, 0], [0, 1, 0], "soft", 0.6, 0.01), Contact([0, 0.05, 0], [0, -1, 0], "soft", 0.6, 0.01)]
    planar = [Contact([-0.05, 0.0], [1.0, 0.0], "point", 0.3), Contact([0.05, 0.0], [-1.0, 0.0], "point", 0.3)]
    for s in (system(soft), system(box_contacts(), lam=0.05196152422706632), system(planar)):
        r = force_closure(s)
        assert r.force_closure
        assert r.margin == pytest.approx(1.0, abs=1e-7)
        check_certificate(s, r)


@pytest.mark.parametrize("theta1, theta2, mu", [(0.2, 0.2, 0.5), (0.3, 0.1, 0.6), (0.05, 0.4, 0.9), (0.0, 0.35, 0.4)])
def test_margin_of_a_tilted_planar_pair_has_its_closed_form(theta1, theta2, mu):
    """Two planar point contacts: the only internal force is a squeeze f along the segment, so
    fn_i = f cos θ_i, |ft_i| = f sin θ_i, Σ fn = 2 fixes f = 2/(cos θ1 + cos θ2), and the margin is
    min_i f (cos θ_i − sin θ_i/μ) (θ_i: angle between normal i and the segment)."""
    p1, p2 = np.array([-0.04, 0.01]), np.array([0.04, 0.01])
    n1 = np.array([np.cos(theta1), np.sin(theta1)])  # tilted up from +x (the segment from p1 to p2)
    n2 = np.array([-np.cos(theta2), -np.sin(theta2)])  # tilted down from −x: the pair is not a rotation of opposed normals
    s = system([Contact(p1, n1, "point", mu), Contact(p2, n2, "point", mu)])
    f = 2.0 / (np.cos(theta1) + np.cos(theta2))
    expected = min(f * (np.cos(t) - np.sin(t) / mu) for t in (theta1, theta2))
    assert expected < 1.0 - 1e-3
    r = force_closure(s)
    assert r.force_closure and r.margin == pytest.approx(expected, abs=1e-7)
    check_certificate(s, r)
    # the certificate is that squeeze: equal and opposite forces of size f along the segment
    forces = np.asarray(s.contact_forces(r.internal_force))[:, :2]
    np.testing.assert_allclose(forces[0], -forces[1], atol=1e-7)
    np.testing.assert_allclose(forces[0], f * (p2 - p1) / np.linalg.norm(p2 - p1), rtol=1e-6, atol=1e-7)


def test_an_unfinished_kernel_answer_goes_to_clarabel_and_says_so(monkeypatch, rng):
    """A margin program the kernel does not finish is solved by clarabel, with the same verdict and a message."""
    import importlib
    from dataclasses import replace

    from graspcli.conic import solve_conic
    from graspcli.forces.lmi.status import STALLED

    fc = importlib.import_module("graspcli.closure.force_closure")  # the module (the package exports the function)
    s = sphere_grasp(rng, 4, "point", 0.6)
    want = fc.closure_from_margin(s, s.p, fc.grasp_rank(s)[1], solve_conic(fc.margin_program(s)))
    real = fc.solve_margins

    def stalled(systems):
        sol = real(systems)
        return replace(sol, status=np.full_like(sol.status, STALLED))

    monkeypatch.setattr(fc, "solve_margins", stalled)
    got = fc.force_closure(s)
    assert got.force_closure == want.force_closure and got.margin == want.margin
    assert got.certificate()["message"].startswith("margin program: batched kernel stalled")
    assert "solved by clarabel" in got.message
    check_certificate(s, got)


@pytest.mark.parametrize("bad", ["zero", "wrong"])
def test_a_dual_wrench_that_fails_its_check_leaves_the_verdict_to_clarabel(monkeypatch, rng, bad):
    """Not force closure: a separating wrench of the kernel's dual that fails verification is never written."""
    import importlib
    from dataclasses import replace

    fc = importlib.import_module("graspcli.closure.force_closure")
    s = next(g for g in (sphere_grasp(rng, 3, "point", 0.2) for _ in range(200)) if not fc.force_closure(g).force_closure)
    rank, sv, _ = fc.grasp_rank(s)
    want = fc.separation_verdict(s, rank, sv, "batched kernel")  # clarabel's separation program
    assert want.verified
    real = fc.solve_margins

    def spoiled(systems):
        sol = real(systems)
        u = np.zeros_like(sol.separating) if bad == "zero" else -sol.separating  # −u separates nothing here
        return replace(sol, separating=u)

    monkeypatch.setattr(fc, "solve_margins", spoiled)
    got = fc.force_closure(s)
    assert not got.force_closure and got.verified
    np.testing.assert_array_equal(got.separating_wrench, want.separating_wrench)
    check_certificate(s, got)


def test_polyhedral_cones_keep_clarabels_wrench_and_the_dual_refutes_what_it_cannot(monkeypatch, rng):
    """Frictionless contacts (a linear separation program, whose optimal face can be wide): clarabel's wrench, bit for
    bit; when clarabel's separation program fails, the kernel's dual wrench refutes the grasp, verified, and says so."""
    import importlib

    from graspcli.conic import ConicSolution

    fc = importlib.import_module("graspcli.closure.force_closure")

    def decided_by_separation(g):  # full rank, and a margin program the kernel solved with t* ≤ 0
        sol = fc.solve_margins([g])
        return fc.grasp_rank(g)[0] == g.p and sol.status[0] == fc.SOLVED and sol.t[0] <= fc.CLOSURE_MARGIN_TOL

    def frictionless_grasp():  # random points and normals (a sphere's normals meet at its centre: rank 3)
        p = rng.normal(size=(8, 3))
        return WrenchSystem(tuple(Contact(a, -a + 0.6 * rng.normal(size=3), "frictionless") for a in p),
                            np.zeros(6), np.zeros(3), 1.0)

    s = next(g for g in (frictionless_grasp() for _ in range(500)) if decided_by_separation(g))
    assert not fc.curved_cones(s)
    rank, sv, _ = fc.grasp_rank(s)
    got = fc.force_closure(s)
    want = fc.separation_verdict(s, rank, sv, "batched kernel")
    np.testing.assert_array_equal(got.separating_wrench, want.separating_wrench)
    assert got.verified and got.message == ""

    def failing(program):
        return ConicSolution("failed", None, None, None, 0, "NumericalError", "clarabel stopped with status NumericalError")

    monkeypatch.setattr(fc, "solve_conic", failing)
    rescued = fc.force_closure(s)
    assert not rescued.force_closure and rescued.verified
    assert rescued.message.startswith("separating wrench from the margin kernel's dual point (no certificate either way")
    check_certificate(s, rescued)
