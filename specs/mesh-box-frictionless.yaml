# A 100 x 60 x 40 mm box read from an STL file in millimetres, pressed by six
# frictionless fingers, one per face: never force closure (7 are needed), and
# the report's separating wrench shows the twist nothing resists.
name: mesh-box-frictionless
object:
  mesh: ../meshes/box-100x60x40mm.stl
  scale: 0.001
  mass: 0.25
defaults: {model: frictionless}
contacts:
  - {position: [0.05, 0.01, 0.0], normal: [-1, 0, 0]}
  - {position: [-0.05, -0.01, 0.0], normal: [1, 0, 0]}
  - {position: [0.0, 0.03, 0.01], normal: [0, -1, 0]}
  - {position: [0.0, -0.03, -0.01], normal: [0, 1, 0]}
  - {position: [0.02, 0.0, 0.02], normal: [0, 0, -1]}
  - {position: [-0.02, 0.0, -0.02], normal: [0, 0, 1]}
task: {gravity: [0, 0, -9.81]}
analysis: {quality: [epsilon_l1, min_singular, psi]}
forces: {objective: min_normal_sum}
