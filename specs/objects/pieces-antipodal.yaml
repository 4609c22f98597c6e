# A real-style object: a URDF whose collision mesh is a convex decomposition
# (three overlapping pieces written as one OBJ, in millimetres, scaled by the
# URDF's <mesh scale="0.001 0.001 0.001">). The loader replaces the pieces by
# the surface of their union, so no contact lands on a face buried inside.
name: pieces-antipodal
object:
  urdf: ../../meshes/pieces.urdf
  mass: 0.2
defaults: {model: soft, mu: 0.6, mu_torsion: 0.004}
sampling:
  method: antipodal
  fingers: 2
  candidates: 500
  keep: 10
  seed: 0
  finger_radius: 0.006
analysis:
  quality: [min_singular, isotropy, epsilon_l1]
forces: {objective: min_normal_sum}
