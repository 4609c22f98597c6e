# MLS §5.5 example: three fingers on an ellipsoid with c = 3a = 3b = 3, chart
# (a cos u cos v, b cos u sin v, c sin u), from alpha1 = (0, 0), alpha2 = (0, pi/4),
# alpha3 = (pi/8, -pi/4) (not force closure) to a force-closure grasp by minimising psi.
name: ellipsoid-synthesis
object:
  shape: {ellipsoid: [1, 1, 3]}
defaults: {model: point, mu: 0.5}
synthesis:
  start: [[0, 0], [0, 0.7853981633974483], [0.39269908169872414, -0.7853981633974483]]
  max_iterations: 500
  tolerance: 1.0e-12
analysis:
  quality: [psi, epsilon_l1, min_singular, isotropy]
forces: {objective: min_normal_sum}
