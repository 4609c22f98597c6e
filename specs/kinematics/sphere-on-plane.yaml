# MLS §5.3, eq. (5.39): a spherical fingertip (ρ = 2 cm) rolls on a plane,
# without slipping or twisting. Rolling about the chart's x axis at constant
# rate keeps the contact on the latitude u_f = 0.5 rad of the sphere; on the
# plane the contact then runs round a circle of radius ρ cot u_f = 3.66 cm
# (the sphere rolls like the cone that touches it along that latitude), and
# ψ turns at −tan(u_f)·ω_x. The report's checks: the rigid motion integrated
# from the relative velocity lands where η says the sphere must be, and the
# contact travels the same distance on both surfaces.
system: kinematics
rolling:
  finger: {sphere: 0.02}
  object: {plane: true}
  start: {finger: [0.5, 0.0], object: [0.0, 0.0], psi: 0.0}
  profile:
    interpolation: hold
    knots:
      - {time: 0.0, rolling: [2.0, 0.0]}
      - {time: 3.0}
  step: 0.01
  integrator: rk4
