# A fingertip sphere (r = 1 cm) rolls and spins on a ball (R = 5 cm) (MLS
# ch. 5, exercise 16): first about one tangent axis, then about the other
# while it starts to spin about the normal. The relative curvature is
# (1/r + 1/R)·I, so the contact moves r·R/(r + R) per radian of rolling on
# both surfaces alike.
system: kinematics
rolling:
  finger: {sphere: 0.01}
  object: {sphere: 0.05}
  start: {finger: [0.0, 0.0], object: [0.2, 0.0], psi: 0.0}
  profile:
    interpolation: linear
    knots:
      - {time: 0.0, rolling: [3.0, 0.0]}
      - {time: 1.0, rolling: [3.0, 0.0]}
      - {time: 2.0, rolling: [0.0, 3.0], spin: 1.0}
  step: 0.01
