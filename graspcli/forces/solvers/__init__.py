"""Force-method backends, one module per method, each a leaf.

One-program methods expose ``solve(program) -> ForceSolution``
(:mod:`~graspcli.forces.solvers.exact_cone` for ``clarabel``,
:mod:`~graspcli.forces.solvers.generalized_inverse`,
:mod:`~graspcli.forces.solvers.closed_form`); the compiled kernels of the
stacked methods expose ``run(R, Y, todo, status, iters, info)`` over a
reduced stack (:mod:`~graspcli.forces.solvers.newton`,
:mod:`~graspcli.forces.solvers.interior_point`,
:mod:`~graspcli.forces.solvers.dikin`,
:mod:`~graspcli.forces.solvers.gradient_flow`,
:mod:`~graspcli.forces.solvers.batched`). What each solves is in
:data:`graspcli.forces.methods.METHODS`; none of them imports the stacked driver.
"""
