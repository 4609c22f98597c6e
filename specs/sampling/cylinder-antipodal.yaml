# Three fingers on the tessellated cylinder (OBJ): an antipodal pair with smoothed
# normals plus a third finger anywhere on the surface.
name: cylinder-antipodal
object:
  mesh: ../../meshes/cylinder.obj
  mass: 0.25
defaults: {model: point, mu: 0.7}
sampling: {method: antipodal, fingers: 3, candidates: 150, keep: 10, seed: 2, finger_radius: 0.008, smooth_normals: true}
task: {gravity: [0, 0, -9.81]}
analysis: {quality: [min_singular, isotropy, epsilon_l1]}
forces: {objective: min_normal_sum}
