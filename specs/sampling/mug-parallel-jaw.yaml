# The parallel-jaw gripper on the mug (10k faces): antipodal pairs for its two
# soft pads (radius, model and friction from the hand file), each approached
# from up to 8 angles about the line between the pads; the housing, the jaw
# plates and the open pads are checked against the mug at the grasp pose and
# backed off 5 cm. Rim, handle and body grasps survive; pairs too wide for
# the jaws, or whose every approach hits the mug, are rejected and counted.
name: mug-parallel-jaw
object:
  mesh: ../../meshes/mug.ply
  mass: 0.35
hand: ../../hands/parallel-jaw.yaml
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
