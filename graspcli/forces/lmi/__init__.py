"""The LMI P(x) of force programs and its compiled kernels.

- :mod:`~graspcli.forces.lmi.model`: P(x) as Lorentz blocks and scalar rows.
- :mod:`~graspcli.forces.lmi.reduction`: stacks of programs in reduced
  coordinates x = x₀ + V y, and their start points (HTL00's phase I, the
  closed-form squeeze).
- compiled kernels (numba, cached on disk; imported only where they run):
  :mod:`~graspcli.forces.lmi.linalg` (Cholesky, the reduced blocks),
  :mod:`~graspcli.forces.lmi.barrier` (f, derivatives, line search),
  :mod:`~graspcli.forces.lmi.newton` (Newton, path following),
  :mod:`~graspcli.forces.lmi.lane_barrier` (f, derivatives, Cholesky in SIMD lanes),
  :mod:`~graspcli.forces.lmi.lane_newton` (HHM02's Newton in SIMD lanes),
  :mod:`~graspcli.forces.lmi.lane_qr` (Householder QR in SIMD lanes);
  :mod:`~graspcli.forces.lmi.status` their status codes.
"""
