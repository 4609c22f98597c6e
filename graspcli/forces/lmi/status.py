"""Status codes the compiled LMI kernels return, shared with their Python drivers."""
from __future__ import annotations

#: Converged / proven (phase I) infeasible / iteration limit / no decrease possible in floating point.
OK, INFEASIBLE, MAXITER, STALLED = 0, 1, 2, 3
