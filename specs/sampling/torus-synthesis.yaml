# Grasp synthesis on a mesh: three point contacts on the shipped torus, moved
# along the surface (projected gradient with estimated curvature) to minimise psi.
name: torus-synthesis
object:
  mesh: ../../meshes/torus.off
  mass: 0.1
defaults: {model: point, mu: 0.5}
synthesis:
  start: [[0.052, 0.0, 0.0], [0.045, 0.02, 0.0], [0.03, 0.03, 0.01]]
  max_iterations: 300
  tolerance: 1.0e-5            # a faceted surface: psi this small leaves a net normal wrench of 0.3 %
analysis:
  quality: [psi, epsilon_l1, min_singular]
task: {gravity: [0, 0, -9.81]}
forces: {objective: min_normal_sum}
