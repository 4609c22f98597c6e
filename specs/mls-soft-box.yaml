# MLS §5.2: a box held by two soft fingers on opposite faces (spatial antipodal grasp).
name: mls-soft-box
object:
  shape: {box: [0.1, 0.1, 0.1]}
  mass: 0.2
  torque_length: 0.05
defaults: {model: soft, mu: 0.6, mu_torsion: 0.01}
contacts:
  - {name: left, position: [0, -0.05, 0], normal: [0, 1, 0]}
  - {name: right, position: [0, 0.05, 0], normal: [0, -1, 0]}
task: {gravity: [0, 0, -9.81]}
analysis: {quality: [epsilon_l1, min_singular, isotropy, volume_l1, psi], cone_edges: 8}
forces: {objective: min_normal_sum}
