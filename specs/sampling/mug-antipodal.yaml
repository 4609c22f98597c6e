# Two soft fingers on a mug (10k faces): antipodal sampling, fingertips 8 mm,
# the 20 best force-closure grasps by epsilon_l1.
name: mug-antipodal
object:
  mesh: ../../meshes/mug.ply
  mass: 0.35
defaults: {model: soft, mu: 0.6, mu_torsion: 0.004}
sampling:
  method: antipodal
  fingers: 2
  candidates: 300
  keep: 20
  seed: 7
  finger_radius: 0.008
task: {gravity: [0, 0, -9.81]}
analysis:
  quality: [epsilon_l1, min_singular, isotropy, volume_l1]
  cone_edges: 8
forces: {objective: min_normal_sum, max_normal_force: 40}
