# The PR2-style gripper (hands/revolute-gripper.yaml: two revolute fingers
# with parallel pads, one actuated joint and three mimic joints) on the
# 100 x 60 x 40 mm box mesh. Its pads rise along the approach as the fingers
# close, so each pair is reached with the palm moved along the approach axis
# (the grasp's approach.palm_offset); pairs wider than its opening, or whose
# every approach meets the box, are rejected and counted.
name: box-revolute-gripper
object:
  mesh: ../../meshes/box.stl
  mass: 0.3
hand: ../../hands/revolute-gripper.yaml
sampling:
  method: antipodal
  fingers: 2
  candidates: 200
  keep: 10
  seed: 3
  approaches: 8
  approach_distance: 0.04
  approach_steps: 4
task: {gravity: [0, 0, -9.81]}
analysis:
  quality: [epsilon_l1, min_singular, isotropy]
forces: {objective: min_normal_sum}
