name: quality-all
object:
  shape: {box: [0.06, 0.06, 0.06]}
  mass: 0.3
  torque_length: 0.05196152422706632
defaults: {model: point, mu: 0.3}
contacts:
  - {position: [0.03, 0.0, 0.01], normal: [-1, 0, 0]}
  - {position: [-0.03, 0.0, 0.01], normal: [1, 0, 0]}
  - {position: [0.0, 0.03, -0.01], normal: [0, -1, 0]}
  - {position: [0.0, -0.03, -0.01], normal: [0, 1, 0]}
task: {gravity: [0, 0, -9.81]}
analysis:
  quality: [epsilon_l1, epsilon_linf, volume_l1, epsilon_l1_exact, min_singular, isotropy,
            ellipsoid_volume, psi, task_l1, task_linf, external_margin_l1, external_margin_linf,
            contact_area, centroid_distance, max_normal_angle, robust_epsilon_l1, p_force_closure]
  cone_edges: 8
  robust: {samples: 16, mu_sigma: 0.05, position_sigma: 0.002, normal_sigma: 0.05, quantile: 0.1, seed: 3}
forces: {objective: min_normal_sum}
