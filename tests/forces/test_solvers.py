"""The seeds' algorithms reach one optimum, checked against independent formulations."""
from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import null_space
from scipy.optimize import minimize

from graspcli.contact.cones import lmi_block
from graspcli.forces import build_force_program, solve
from graspcli.forces.lmi.model import build_lmi_model, lmi_matrix
from graspcli.tol import GFO_FIRST_ORDER_MAXIT, GFO_FIRST_ORDER_TOL, GFO_MAXIT, GFO_TOL

from gfo_problems import cube_four_point, grasps, relative_gap

METHODS = ("newton", "interior_point", "dikin", "gradient_flow", "batched")

#: Each method's stated iteration cap (graspcli.tol): Newton-type and first-order methods.
ITERATION_CAP = {"newton": GFO_MAXIT, "interior_point": GFO_MAXIT, "batched": GFO_MAXIT,
                 "dikin": GFO_FIRST_ORDER_MAXIT, "gradient_flow": GFO_FIRST_ORDER_MAXIT}
#: Each method's stopping tolerance on half the squared Newton decrement, relative to 1 + |f|.
STOP_TOL = {"newton": GFO_TOL, "interior_point": GFO_TOL, "batched": GFO_TOL,
            "dikin": GFO_FIRST_ORDER_TOL, "gradient_flow": GFO_FIRST_ORDER_TOL}


def certified(sol) -> bool:
    """The reported Newton decrement λ certifies the stop: λ²/2 ≤ tol·(1 + |f|) (a bound on f − f*)."""
    lam = sol.extra["newton_decrement"]
    return lam is not None and 0.5 * lam ** 2 <= STOP_TOL[sol.method] * (1 + abs(sol.value))


def explicit_objective(sysm, objective, x, Wp=None, Wb=None):
    """Φ from the contacts' own LMI blocks (graspcli.contact.cones), not from the solvers' z-coordinates."""
    blocks = [lmi_block(c, xi) for c, xi in zip(sysm.contacts, sysm.blocks(x))]
    total = 0.0
    r = 0
    for c, P in zip(sysm.contacts, blocks):
        d = P.shape[0]
        if np.min(np.linalg.eigvalsh(P)) <= 0:
            return np.inf
        wp = np.eye(d) if Wp is None else Wp[r:r + d, r:r + d]
        wb = np.eye(d) if Wb is None else Wb[r:r + d, r:r + d]
        if objective == "analytic_center":
            total += np.trace(P).real - np.log(np.linalg.det(P).real)
        else:
            total += np.trace(wp @ P).real + np.trace(wb @ np.linalg.inv(P)).real
        r += d
    return total


def check_optimality(sysm, objective, x, **w):
    """P ≻ 0 and the gradient of Φ orthogonal to the constraint subspace ker G (central differences)."""
    lam = min(np.min(np.linalg.eigvalsh(lmi_block(c, xi))) for c, xi in zip(sysm.contacts, sysm.blocks(x)))
    assert lam > 0
    V = null_space(sysm.grasp_map)
    h = 1e-7 * max(1.0, float(np.max(np.abs(x))))

    def slope(v):
        return (explicit_objective(sysm, objective, x + h * v, **w) - explicit_objective(sysm, objective, x - h * v, **w)) / (2 * h)

    projected = np.array([slope(v) for v in V.T])
    full = np.array([slope(e) for e in np.eye(sysm.m)])
    assert np.linalg.norm(projected) <= 1e-4 * np.linalg.norm(full)


@pytest.mark.parametrize("objective", ["analytic_center", "barrier"])
@pytest.mark.parametrize("model,k", [("point", 3), ("point", 4), ("soft", 3), ("mixed", 5)])
def test_every_method_reaches_the_same_optimum(objective, model, k):
    for sysm in grasps(10 + k, 3, k, model):
        prog = build_force_program(sysm, objective)
        sols = {m: solve(prog, m) for m in METHODS}
        for m, s in sols.items():
            assert s.status == "optimal", (m, s.message)
            assert s.residual < 1e-9 * max(1, np.linalg.norm(sysm.external_wrench))
            assert s.extra["min_eigenvalue"] > 0
            # a generic start is not optimal: every method iterates, within its stated cap, and stops
            # on its certificate (half the squared Newton decrement under its tolerance, graspcli.tol)
            assert 0 < s.iterations <= ITERATION_CAP[m], (m, s.iterations)
            assert certified(s), (m, s.extra["newton_decrement"], s.value)
        ref = sols["newton"].value
        for m, s in sols.items():
            assert relative_gap(s.value, ref) < 1e-8, (m, s.value, ref)
        check_optimality(sysm, objective, sols["newton"].x)
        # independent: the explicit-matrix objective minimised by scipy over ker G
        V = null_space(sysm.grasp_map)
        x0 = sols["newton"].x + 0.05 * V @ np.ones(V.shape[1]) * np.mean(np.abs(sols["newton"].x))
        if explicit_objective(sysm, objective, x0) == np.inf:
            x0 = sols["newton"].x
        res = minimize(lambda y: explicit_objective(sysm, objective, x0 + V @ y), np.zeros(V.shape[1]), method="Nelder-Mead",
                       options={"xatol": 1e-10, "fatol": 1e-13, "maxiter": 40000, "maxfev": 40000})
        assert res.fun >= ref - 1e-8 * max(1, abs(ref))  # nothing beats the solvers' optimum
        assert relative_gap(res.fun, ref) < 1e-6


def test_analytic_center_agrees_with_the_exponential_cone_formulation():
    for sysm in grasps(21, 4, 4, "mixed") + [cube_four_point()]:
        prog = build_force_program(sysm, "analytic_center")
        a, b = solve(prog, "clarabel"), solve(prog, "newton")
        assert a.status == b.status == "optimal"
        assert relative_gap(a.value, b.value) < 1e-8


def test_weighted_barrier_is_optimal_for_its_weights():
    sysm = grasps(5, 1, 4, "soft")[0]
    Wp = np.diag(np.linspace(0.5, 2.0, 8))
    Wb = np.diag(np.linspace(2.0, 0.5, 8))
    prog = build_force_program(sysm, "barrier", Wp=Wp, Wb=Wb)
    sols = [solve(prog, m) for m in METHODS]
    assert all(s.status == "optimal" for s in sols)
    assert max(relative_gap(s.value, sols[0].value) for s in sols) < 1e-8
    check_optimality(sysm, "barrier", sols[0].x, Wp=Wp, Wb=Wb)
    plain = solve(build_force_program(sysm, "barrier"), "newton")
    assert relative_gap(plain.value, sols[0].value) > 1e-3  # the weights matter


def test_methods_report_iterations_and_the_newton_methods_converge_fast():
    # the symmetric cube: the start (HTL00's phase I, or the batched squeeze) may already be the optimum
    prog = build_force_program(cube_four_point(), "analytic_center")
    sols = {m: solve(prog, m) for m in METHODS}
    ref = sols["newton"].value
    for m, s in sols.items():
        assert s.status == "optimal" and 0 <= s.iterations <= ITERATION_CAP[m], (m, s.iterations)
        assert certified(s), (m, s.extra["newton_decrement"])  # zero iterations only on a certified start
        assert relative_gap(s.value, ref) < 1e-8, (m, s.value, ref)
    assert sols["newton"].iterations <= 50 and sols["interior_point"].iterations <= 50
    # a generic grasp: every method takes steps, the Newton-type ones few
    prog = build_force_program(grasps(7, 1, 4, "point")[0], "analytic_center")
    its = {m: solve(prog, m).iterations for m in METHODS}
    assert all(i > 0 for i in its.values()), its
    assert max(its[m] for m in ("newton", "interior_point", "batched")) <= 50, its


def test_soft_linear_contacts_fail_with_a_reason():
    from graspcli.contact.models import Contact
    from graspcli.wrench.system import WrenchSystem

    cs = tuple(Contact(np.array(p), np.array(n), "soft-linear", 0.5, 0.01) for p, n in
               (([0, -0.03, 0.0], [0, 1.0, 0]), ([0, 0.03, 0.0], [0, -1.0, 0])))
    sol = solve(build_force_program(WrenchSystem(cs, np.array([0, 0, -1.0, 0, 0, 0]), np.zeros(3), 0.03), "analytic_center"))
    assert sol.status == "failed" and "soft-linear" in sol.message
