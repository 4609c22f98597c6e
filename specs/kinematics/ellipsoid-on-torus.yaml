# An ellipsoidal fingertip rolls, slides and spins on a torus: the general
# case of Montana's equations, with curvature that changes along both
# surfaces and a contact angle that turns with the torsion of both charts.
# Sliding is what a frictionless contact allows; the rigid motion integrated
# alongside checks every step.
system: kinematics
rolling:
  finger: {ellipsoid: [0.01, 0.015, 0.02]}
  object: {torus: [0.06, 0.02]}
  start: {finger: [0.1, 0.3], object: [0.4, 0.0], psi: 0.3}
  profile:
    interpolation: linear
    knots:
      - {time: 0.0, rolling: [2.0, -1.0], sliding: [0.0, 0.0]}
      - {time: 0.5, rolling: [1.0, 1.5], sliding: [0.01, 0.0], spin: 0.5}
      - {time: 1.0, rolling: [-1.0, 2.0], sliding: [0.0, -0.01], spin: -0.5}
  step: 0.005
  integrator: rk4
