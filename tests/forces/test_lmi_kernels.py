"""HTL00 initial points (Problem 5) and infeasibility certificates."""
from __future__ import annotations

import numpy as np

from graspcli.closure.certificates import verify_farkas_wrench
from graspcli.contact.models import Contact
from graspcli.forces import build_force_program, solve
from graspcli.forces.lmi.reduction import lambda_min, phase_one, reduce_batch
from graspcli.forces.lmi.model import build_lmi_model
from graspcli.wrench.system import WrenchSystem

from gfo_problems import grasps


def test_the_htl00_point_is_strictly_interior_when_the_particular_solution_is_not():
    seen_outside = 0
    for systems in (grasps(41, 30, 4, "mixed"), grasps(42, 30, 3, "point")):
        programs = [build_force_program(s, "analytic_center") for s in systems]
        for R in reduce_batch(programs):
            Y, status, iters = phase_one(R)
            lam0 = lambda_min(R)
            seen_outside += int(np.sum(lam0 <= 0))
            for b in range(R.size):
                assert status[b] == 0
                x = R.x0[b] + R.V[b] @ Y[b]
                assert build_lmi_model(R.programs[b]).min_eigenvalue(x) > 0
                assert np.linalg.norm(R.programs[b].system.grasp_map @ x + R.programs[b].system.external_wrench) < 1e-9
                if lam0[b] > 0:
                    assert iters[b] == 0  # G⁺F already interior: no phase I
    assert seen_outside > 10  # the test exercises phase I


def test_no_interior_point_is_infeasible_with_a_certificate():
    # one finger under the object cannot hold it against a sideways load beyond friction
    c = Contact(np.array([0, 0, -0.02]), np.array([0, 0, 1.0]), "point", 0.3)
    sysm = WrenchSystem((c,), np.array([1.0, 0, -1.0, 0, 0, 0]), np.zeros(3), 0.02)
    for objective in ("analytic_center", "barrier"):
        for method in ("newton", "interior_point", "dikin", "gradient_flow", "batched"):
            sol = solve(build_force_program(sysm, objective), method)
            assert sol.status == "infeasible", (method, sol.message)
            chk = verify_farkas_wrench(sysm, sol.certificate)
            assert chk.ok and sol.certificate @ sysm.external_wrench > 0
