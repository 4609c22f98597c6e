# The anthropomorphic hand pinches a box in front of its palm: index, middle
# and ring finger press on the face towards the palm, the opposed thumb on
# the far face. Joints from inverse kinematics; the URDF's effort limits and
# the fingertips' max_force bound the forces.
name: anthropomorphic-box
object:
  shape: {box: [0.08, 0.03, 0.05]}
  mass: 0.15
hand: ../hands/anthropomorphic.yaml
object_pose: {position: [0, 0.065, 0.14]}
contacts:
  - {position: [0.03, 0.015, 0], normal: [0, -1, 0], finger: thumb}
  - {position: [0.03, -0.015, 0], normal: [0, 1, 0], finger: index}
  - {position: [0.0, -0.015, 0], normal: [0, 1, 0], finger: middle}
  - {position: [-0.03, -0.015, 0], normal: [0, 1, 0], finger: ring}
task: {gravity: [0, 0, -9.81]}
forces: {objective: min_norm}
