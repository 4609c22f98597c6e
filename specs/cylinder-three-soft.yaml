# A can (r = 3 cm, h = 12 cm) held by three soft-linear fingertips 120° apart,
# with a 0.5 N·m twist about its axis on top of its weight.
name: cylinder-three-soft
object:
  shape: {cylinder: [0.03, 0.12]}
  mass: 0.4
defaults: {model: soft-linear, mu: 0.8, mu_torsion: 0.004}
contacts:
  - {position: [0.03, 0.0, 0.0], normal: [-1, 0, 0]}
  - {position: [-0.015, 0.025980762113533, 0.0], normal: [0.5, -0.866025403784439, 0]}
  - {position: [-0.015, -0.025980762113533, 0.0], normal: [0.5, 0.866025403784439, 0]}
task: {gravity: [0, 0, -9.81], wrench: [0, 0, 0, 0, 0, 0.5]}
analysis: {quality: [epsilon_l1, min_singular, isotropy, psi]}
forces: {objective: min_norm}
