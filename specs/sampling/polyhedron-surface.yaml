# Four point fingers with friction placed uniformly by area on a convex polyhedron (GLB),
# ranked by epsilon_l1.
name: polyhedron-surface
object:
  mesh: ../../meshes/polyhedron.glb
  mass: 0.2
defaults: {model: point, mu: 0.6}
sampling: {method: surface, fingers: 4, candidates: 150, keep: 10, seed: 0, finger_radius: 0.006}
task: {gravity: [0, 0, -9.81]}
analysis: {quality: [epsilon_l1, min_singular, volume_l1]}
forces: {objective: min_max_normal}
