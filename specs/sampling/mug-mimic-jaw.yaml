# The mimic-joint parallel gripper (hands/mimic-jaw.yaml, a Panda-style URDF
# whose second jaw mimics the first) on the mug: its collision boxes come
# from the URDF, its opening (0.04 m per jaw, the upper limit) from its
# limits and kinematics, and its profile commands the one actuated joint,
# finger_joint1, with the torque of both jaws folded onto it.
name: mug-mimic-jaw
object:
  mesh: ../../meshes/mug.ply
  mass: 0.35
hand: ../../hands/mimic-jaw.yaml
sampling:
  method: antipodal
  fingers: 2
  candidates: 300
  keep: 10
  seed: 7
  approaches: 8
  approach_distance: 0.05
  approach_steps: 5
task: {gravity: [0, 0, -9.81]}
analysis:
  quality: [epsilon_l1, min_singular, isotropy]
forces: {objective: min_normal_sum}
