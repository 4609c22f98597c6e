"""The LMI model: blocks, Hermitian soft blocks, objective values and kernel derivatives."""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.contact.cones import cone_depth, lmi_block
from graspcli.contact.models import Contact
from graspcli.forces import build_force_program
from graspcli.forces.lmi.model import build_lmi_model, lmi_matrix, lmi_objective
from graspcli.wrench.system import WrenchSystem

from gfo_problems import grasps


def soft_system() -> WrenchSystem:
    cs = (Contact(np.array([0, -0.03, 0.0]), np.array([0, 1.0, 0]), "soft", 0.5, 0.005),
          Contact(np.array([0, 0.03, 0.0]), np.array([0, -1.0, 0]), "point", 0.4),
          Contact(np.array([0.03, 0, 0.0]), np.array([-1.0, 0, 0]), "frictionless"))
    return WrenchSystem(cs, np.array([0, 0, -2.0, 0, 0, 0]), np.zeros(3), 0.03)


def test_blocks_are_the_contacts_lmi_blocks_and_the_embedding_doubles_the_spectrum():
    rng = np.random.default_rng(1)
    sysm = soft_system()
    prog = build_force_program(sysm, "analytic_center")
    mdl = build_lmi_model(prog)
    for _ in range(50):
        x = rng.normal(size=sysm.m)
        P = lmi_matrix(mdl, x)
        ev = np.linalg.eigvalsh(P)
        own = np.concatenate([np.linalg.eigvalsh(lmi_block(c, xi)) for c, xi in zip(sysm.contacts, sysm.blocks(x))])
        # the 4x4 real form of each Hermitian block repeats its two eigenvalues
        doubled = np.sort(np.concatenate([np.repeat(np.linalg.eigvalsh(lmi_block(c, xi)), 2 if c.dim > 1 else 1)
                                          for c, xi in zip(sysm.contacts, sysm.blocks(x))]))
        assert np.allclose(np.sort(ev), doubled, atol=1e-12)
        depth = min(cone_depth(c, xi) for c, xi in zip(sysm.contacts, sysm.blocks(x)))
        assert (np.min(own) >= 0) == (depth >= 0)
        assert np.isclose(mdl.min_eigenvalue(x), np.min(own), atol=1e-12)


def test_objective_is_trace_minus_log_det_of_the_hermitian_blocks():
    sysm = soft_system()
    prog = build_force_program(sysm, "analytic_center")
    mdl = build_lmi_model(prog)
    x = np.array([0.1, -0.05, 2.0, 0.001, 0.05, 0.1, 1.5, 0.7])
    expected = 0.0
    for c, xi in zip(sysm.contacts, sysm.blocks(x)):
        Pi = lmi_block(c, xi)
        expected += float(np.trace(Pi).real) - float(np.log(np.linalg.det(Pi).real))
    assert lmi_objective(mdl, x, "log") == pytest.approx(expected, rel=1e-13)
    # the real embedding doubles trace and log det: halving recovers the same value
    P = lmi_matrix(mdl, x)
    rows = [1 if c.dim == 1 else 4 for c in sysm.contacts]
    halves = np.repeat([0.5 if r == 4 else 1.0 for r in rows], rows)
    assert float(np.sum(halves * np.diag(P))) - sum(
        0.5 * np.linalg.slogdet(P[o:o + r, o:o + r])[1] if r == 4 else np.log(P[o, o])
        for o, r in zip(np.cumsum([0] + rows[:-1]), rows)) == pytest.approx(expected, rel=1e-13)


def test_barrier_weights_act_as_traces():
    sysm = soft_system()
    Wp = np.diag([1.0, 2.0, 3.0, 4.0, 5.0])
    Wb = np.diag([2.0, 1.0, 0.5, 3.0, 1.5])
    prog = build_force_program(sysm, "barrier", Wp=Wp, Wb=Wb)
    x = np.array([0.1, -0.05, 2.0, 0.001, 0.05, 0.1, 1.5, 0.7])
    blocks = [lmi_block(c, xi) for c, xi in zip(sysm.contacts, sysm.blocks(x))]
    P = np.zeros((5, 5), dtype=complex)
    P[:2, :2], P[2:4, 2:4], P[4:, 4:] = blocks
    expected = np.trace(Wp @ P + Wb @ np.linalg.inv(P)).real
    assert prog.value(x) == pytest.approx(expected, rel=1e-12)


def test_weights_are_checked():
    sysm = soft_system()
    with pytest.raises(ValueError, match="positive definite"):
        build_force_program(sysm, "barrier", Wp=[1, 1, -1, 1, 1])
    with pytest.raises(ValueError, match="diagonal blocks"):
        W = np.eye(5)
        W[0, 4] = W[4, 0] = 0.1
        build_force_program(sysm, "barrier", Wb=W)
    with pytest.raises(ValueError, match="expected a scalar"):
        build_force_program(sysm, "analytic_center", C=np.ones(3))


@pytest.mark.parametrize("objective", ["analytic_center", "barrier"])
def test_kernel_derivatives_match_finite_differences(objective):
    from graspcli.forces.lmi import barrier, linalg
    from graspcli.forces.lmi.reduction import phase_one, reduce_batch
    from graspcli.forces.limits import joint_torque_limits
    from graspcli.forces.solvers.newton import objective_weights

    sysm = grasps(3, 1, 4, "mixed")[0]
    A, b, labels = joint_torque_limits(sysm, {0: np.eye(3)[:, :2]}, {0: [[-5, 5], [-5, 5]]})
    prog = build_force_program(sysm, objective, fn_max=50.0, ineq_A=A, ineq_b=b, ineq_labels=labels, ineq_band=[4.0, np.inf, 6.0, 8.0])
    R = reduce_batch([prog])[0]
    Y, st, _ = phase_one(R)
    assert st[0] == 0
    beta, gamma = objective_weights(objective)
    D = linalg.problem(R.D, 0)
    n = R.n
    y = Y[0] + 1e-3 * np.random.default_rng(0).normal(size=n)
    g, H = np.empty(n), np.empty((n, n))
    f, _ = barrier.evaluate(y, D, R.c[0], 0.0, 1.0, beta, gamma, 2, g, H)
    x = R.x0[0] + R.V[0] @ y
    assert f + R.const[0] == pytest.approx(prog.value(x), rel=1e-11)
    h = 1e-6
    g2, H2 = np.empty(n), np.empty((n, n))
    for i in range(n):
        e = np.zeros(n)
        e[i] = h
        fp, _ = barrier.evaluate(y + e, D, R.c[0], 0.0, 1.0, beta, gamma, 1, g2, H2)
        gp = g2.copy()
        fm, _ = barrier.evaluate(y - e, D, R.c[0], 0.0, 1.0, beta, gamma, 1, g2, H2)
        assert (fp - fm) / (2 * h) == pytest.approx(g[i], rel=1e-5, abs=1e-6 * max(1, abs(g[i])))
        assert np.allclose((gp - g2) / (2 * h), H[:, i], rtol=1e-4, atol=1e-5 * np.max(np.abs(H)))
