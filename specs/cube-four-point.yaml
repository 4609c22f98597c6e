# Four point contacts on the side faces of a 6 cm cube, two raised and two lowered.
name: cube-four-point
object:
  shape: {box: [0.06, 0.06, 0.06]}
  mass: 0.3
defaults: {model: point, mu: 0.3}
contacts:
  - {position: [0.03, 0.0, 0.01], normal: [-1, 0, 0]}
  - {position: [-0.03, 0.0, 0.01], normal: [1, 0, 0]}
  - {position: [0.0, 0.03, -0.01], normal: [0, -1, 0]}
  - {position: [0.0, -0.03, -0.01], normal: [0, 1, 0]}
task: {gravity: [0, 0, -9.81]}
analysis: {quality: [epsilon_l1, volume_l1, min_singular, isotropy, psi], cone_edges: 8}
forces: {objective: min_max_normal, max_normal_force: 20}
