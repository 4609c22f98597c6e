"""Contact kinematics and coordinated manipulation (MLS §5.3–5.4, §5.7, ch. 5 §6.3; DEXMART synergies).

Pure numerics, one module per concern:

* :mod:`~graspcli.kinematics.montana` — contact coordinates η, relative
  velocities, Montana's contact equations (MLS Theorem 3);
* :mod:`~graspcli.kinematics.integrate` — velocity profiles and fixed-step
  Runge–Kutta integration with step-doubling error estimates;
* :mod:`~graspcli.kinematics.rolling` — trajectories of two surfaces in
  contact, checked against the rigid motion they imply;
* :mod:`~graspcli.kinematics.coordination` — joint rates for a desired
  object twist (MLS §5.7 Problem 6) within joint-speed bounds;
* :mod:`~graspcli.kinematics.rolling_grasp` — a hand moving a grasped object
  with rolling fingertips, G(η) and J_h recomputed along the way;
* :mod:`~graspcli.kinematics.synergies` — eigenpostures of a posture set.

Surface geometry (M, K, T) lives in :mod:`graspcli.geometry.surface`.
"""
