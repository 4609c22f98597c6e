# Two soft fingers hold a 4 cm sphere at points 150 degrees apart on a great
# circle (not antipodal). The normals and the line joining the contacts lie in
# one plane, so the critical friction coefficient is max tan(theta_i), theta_i
# the angle between a normal and the joining line: tan 15 deg = 0.2679492 for
# both. min_friction reports it (certified to 1e-9); the spec's mu = 0.5 is
# above it, so the grasp is force closure.
name: min-friction-sphere-two-soft
object:
  shape: {sphere: 0.04}
  mass: 0.2
defaults: {model: soft, mu: 0.5, mu_torsion: 0.004}
contacts:
  - {position: [0.0, -0.0386370331, -0.0103527618], normal: [0.0, 0.9659258263, 0.2588190451]}
  - {position: [0.0, 0.0386370331, -0.0103527618], normal: [0.0, -0.9659258263, 0.2588190451]}
task: {gravity: [0, 0, -9.81]}
analysis: {quality: [min_friction, epsilon_l1, min_singular]}
forces: {objective: min_normal_sum}
