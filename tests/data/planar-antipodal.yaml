name: planar-antipodal
planar: true
object:
  shape: {sphere: 0.05}
  mass: 0.2
defaults: {model: point, mu: 0.5}
contacts:
  - {position: [0.05, 0.0], normal: [-1, 0]}
  - {position: [-0.05, 0.0], normal: [1, 0]}
task: {gravity: [0, -9.81]}
analysis:
  quality: [epsilon_l1, epsilon_linf, volume_l1, volume_linf, epsilon_l1_exact, min_singular, isotropy,
            ellipsoid_volume, psi, analytic_center_lb, task_l1, task_linf, external_margin_l1,
            contact_area, centroid_distance, max_normal_angle, robust_epsilon_l1, p_force_closure]
  robust: {samples: 20, position_sigma: 0.001, seed: 1}
forces: {objective: min_normal_sum}
