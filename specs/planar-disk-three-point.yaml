# Planar: a disk (r = 4 cm) held by three point contacts 120° apart, in a
# vertical plane (gravity along -y).
name: planar-disk-three-point
planar: true
object:
  shape: {sphere: 0.04}
  mass: 0.1
defaults: {model: point, mu: 0.4}
contacts:
  - {position: [0.0, -0.04], normal: [0, 1]}
  - {position: [0.034641016151378, 0.02], normal: [-0.866025403784439, -0.5]}
  - {position: [-0.034641016151378, 0.02], normal: [0.866025403784439, -0.5]}
analysis: {quality: [epsilon_l1, min_singular, isotropy, psi]}
forces: {objective: min_normal_sum}
