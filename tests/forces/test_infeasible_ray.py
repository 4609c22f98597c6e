"""The batched kernel's stop on a dual ray: an infeasible program ends early with the exact Farkas certificate."""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.closure.certificates import verify_farkas_wrench
from graspcli.contact.models import Contact
from graspcli.forces import build_force_program, solve, solve_batch
from graspcli.tol import GFO_MAXIT
from graspcli.wrench.system import WrenchSystem

from gfo_problems import grasps


def _pulled_off_the_table(model: str, k: int = 4, lift: float = 2.0) -> WrenchSystem:
    """k contacts under a body, all pushing up, while the load lifts it: G x = −w_ext has
    solutions (the contacts span every wrench) but none with the forces in their cones."""
    ang = np.linspace(0.0, 2 * np.pi, k, endpoint=False) + 0.3
    cs = tuple(Contact(np.array([0.04 * np.cos(a), 0.03 * np.sin(a), -0.02]), np.array([0.0, 0.0, 1.0]), model, 0.5,
                       mu_torsion=0.01) for a in ang)
    return WrenchSystem(cs, np.array([0.1, -0.2, lift, 0.0, 0.0, 0.0]), np.zeros(3), 0.05)


@pytest.mark.parametrize("model", ["point", "soft"])
@pytest.mark.parametrize("objective", ["min_normal_sum", "min_norm"])
def test_an_infeasible_program_stops_early_with_clarabels_certificate(model, objective):
    program = build_force_program(_pulled_off_the_table(model), objective)
    assert np.linalg.matrix_rank(program.system.grasp_map) == 6  # consistent: only the cones make it infeasible
    sol = solve_batch([program])[0]
    ref = solve(program, "clarabel")
    assert sol.status == ref.status == "infeasible"
    assert sol.method == "batched" and "fallback" not in sol.extra and not sol.message
    assert 0 < sol.iterations < GFO_MAXIT  # before the stop it ran to the iteration limit and went to clarabel
    # one formulation of the certificate, whichever solver found the program infeasible
    np.testing.assert_array_equal(sol.certificate, ref.certificate)
    assert sol.certificate_margin == ref.certificate_margin
    assert verify_farkas_wrench(program.system, sol.certificate).ok


def test_feasible_neighbours_keep_their_answers_bit_for_bit():
    good = [build_force_program(s, "min_normal_sum") for s in grasps(31, 5, 4, "point")]
    bad = build_force_program(_pulled_off_the_table("point"), "min_normal_sum")
    alone = solve_batch(good)
    mixed = solve_batch(good[:2] + [bad] + good[2:])
    assert mixed[2].status == "infeasible"
    for a, b in zip(alone, mixed[:2] + mixed[3:]):
        assert a.status == b.status == "optimal"
        np.testing.assert_array_equal(a.x, b.x)
        assert a.iterations == b.iterations


def test_a_ray_without_a_certificate_is_solved_by_clarabel_and_says_so(monkeypatch):
    from graspcli.forces import stacked

    monkeypatch.setattr(stacked, "infeasible_solution",
                        lambda program, method, iterations=0, why="": stacked._failed(program, method, "no certificate"))
    sol = solve_batch([build_force_program(_pulled_off_the_table("point"), "min_normal_sum")])[0]
    assert sol.status == "infeasible"  # clarabel's verdict, with its own certificate
    assert sol.message.startswith("batched kernel stopped on a dual ray") and "solved by clarabel" in sol.message
    assert "fallback" in sol.extra


def test_random_programs_get_clarabels_verdicts_and_certificates():
    """Random 3–5-contact grasps under random loads, about a third of them infeasible: the batched
    solver's statuses are clarabel's, and its infeasible answers carry the same certificate without
    a clarabel solve of the primal (no fallback)."""
    rng = np.random.default_rng(5)
    programs = []
    for i in range(120):
        k = int(rng.integers(3, 6))
        d = rng.normal(size=(k, 3))
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        cs = tuple(Contact(0.05 * di, -di, ("point", "soft")[i % 2], mu=float(rng.uniform(0.2, 0.9)), mu_torsion=0.005)
                   for di in d)
        w = np.concatenate((rng.normal(size=3), 0.02 * rng.normal(size=3)))
        programs.append(build_force_program(WrenchSystem(cs, w, np.zeros(3), 0.05), ("min_normal_sum", "min_norm")[i % 3 == 0]))
    batch = solve_batch(programs)
    refs = [solve(p, "clarabel") for p in programs]
    assert [s.status for s in batch] == [r.status for r in refs]
    infeasible = [(s, r) for s, r in zip(batch, refs) if r.status == "infeasible"]
    assert len(infeasible) >= 20
    for s, r in infeasible:
        assert "fallback" not in s.extra, s.extra["fallback"]  # no clarabel solve of the primal
        np.testing.assert_array_equal(s.certificate, r.certificate)
    # most stop on the ray within a few dozen iterations; a few run until W⁻² outgrows double precision
    assert np.median([s.iterations for s, _ in infeasible]) < 40


def _random_loads(seed: int, count: int, k: int = 3) -> list:
    """Random point contacts (μ down to 0.05) under random loads: most cannot be carried."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(count):
        p = rng.normal(size=(k, 3))
        n = -p + 0.6 * rng.normal(size=(k, 3))
        cs = tuple(Contact(a, b, "point", rng.uniform(0.05, 0.9)) for a, b in zip(p, n))
        out.append(build_force_program(WrenchSystem(cs, rng.normal(size=6), np.zeros(3), 1.0), "min_normal_sum"))
    return out


def test_every_infeasible_random_load_gets_a_verified_certificate():
    """clarabel's reduced-accuracy optimum of the Farkas program can sit ~1e-9 outside a dual cone, beyond the
    check's rounding allowance: the program is solved again a little inside, so no such load ends ``failed``
    (13 of these 1,000 did before)."""
    programs = _random_loads(1, 1000)
    sols = solve_batch(programs)
    assert {s.status for s in sols} <= {"optimal", "infeasible"}
    infeasible = [(p, s) for p, s in zip(programs, sols) if s.status == "infeasible"]
    assert len(infeasible) > 700
    for p, s in infeasible:
        nu = s.extra.get("limit_multipliers")
        assert verify_farkas_wrench(p.system, s.certificate, p.fn_min, p.fn_max, p.ineq_A, p.ineq_b,
                                    None if nu is None else np.array(nu)).ok


def test_the_retry_only_runs_when_the_first_certificate_fails(monkeypatch):
    from graspcli.forces import certificates

    shifts = []
    real = certificates._farkas_certificate
    monkeypatch.setattr(certificates, "_farkas_certificate", lambda program, shift: shifts.append(shift) or real(program, shift))
    program = build_force_program(_pulled_off_the_table("point"), "min_normal_sum")
    assert certificates.farkas_certificate(program) is not None and shifts == [0.0]
    # a first answer that fails its check: the retry's, a little inside the dual cones, passes it
    monkeypatch.setattr(certificates, "_farkas_certificate",
                        lambda program, shift: shifts.append(shift) or (None if shift == 0.0 else real(program, shift)))
    shifts.clear()
    y, nu, split, margin = certificates.farkas_certificate(program)
    assert shifts == [0.0, certificates.FARKAS_RETRY_SHIFT]
    assert verify_farkas_wrench(program.system, y).ok and margin > 0


def test_a_ray_that_no_certificate_proves_says_so(monkeypatch):
    from graspcli.forces import stacked

    monkeypatch.setattr(stacked, "infeasible_solution",
                        lambda program, method, iterations=0, why="": stacked._failed(program, method, "no certificate"))
    monkeypatch.setattr(stacked, "_clarabel_fallback", lambda *a, **kw: None)
    sol = solve_batch([build_force_program(_pulled_off_the_table("point"), "min_normal_sum")])[0]
    assert sol.status == "failed"
    assert sol.message.startswith("batched stopped on a dual ray after") and "no Farkas certificate" in sol.message


@pytest.mark.parametrize("load", [1e10, 1e11, 1e12])
def test_a_huge_load_is_infeasible_with_a_certificate_not_failed(load):
    """Four feet on the ground, pushed sideways by ``load`` [N] (1e12 is the largest a spec accepts). From 1e11 on
    the certificate program's wrench term dwarfed its unit bounds and the solver stalled: the status was
    ``failed``, though y ∝ (1, 0, 1, 0, 0, 0) certifies at once."""
    feet = [(0.2, 0.15), (0.2, -0.15), (-0.2, 0.15), (-0.2, -0.15)]
    cs = tuple(Contact(np.array([x, y, 0.0]), np.array([0.0, 0.0, 1.0]), "point", 0.6) for x, y in feet)
    sysm = WrenchSystem(cs, np.array([load, 0.0, -117.72, 0.0, 0.0, 0.0]), np.array([0.03, 0.0, 0.3]), 0.3)
    program = build_force_program(sysm, "min_norm")
    for sol in (solve_batch([program])[0], solve(program, "clarabel")):
        assert sol.status == "infeasible", sol.message
        assert verify_farkas_wrench(program.system, sol.certificate).ok and sol.certificate_margin > 0
