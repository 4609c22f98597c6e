# A non-convex L-bracket modelled in millimetres (scale 0.001): fingertips that
# would sink into the inner corner or the holes are rejected by collision.
name: bracket-antipodal
object:
  mesh: ../../meshes/bracket_mm.stl
  scale: 0.001
  mass: 0.14
defaults: {model: soft-linear, mu: 0.5, mu_torsion: 0.003}
sampling: {method: antipodal, fingers: 2, candidates: 400, keep: 10, seed: 1, finger_radius: 0.006}
task: {gravity: [0, 0, -9.81]}
analysis: {quality: [min_singular, epsilon_l1, isotropy]}
forces: {objective: min_normal_sum, max_normal_force: 30}
