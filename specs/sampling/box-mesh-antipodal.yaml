name: box-mesh-antipodal
object:
  mesh: ../../meshes/box.stl
  mass: 0.5
defaults: {model: soft, mu: 0.5, mu_torsion: 0.005}
sampling: {method: antipodal, fingers: 2, candidates: 200, keep: 10, seed: 0, finger_radius: 0.008}
task: {gravity: [0, 0, -9.81]}
analysis: {quality: [epsilon_l1, min_singular, isotropy, volume_l1]}
forces: {objective: min_normal_sum, max_normal_force: 20}
