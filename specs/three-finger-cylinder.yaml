# The three-finger hand holds an upright cylinder (r = 3 cm, 8 cm tall) by
# its side, one finger every 120°, at mid-height; inverse kinematics finds
# the finger joints.
name: three-finger-cylinder
object:
  shape: {cylinder: [0.03, 0.08]}
  mass: 0.25
hand: ../hands/three-finger.yaml
object_pose: {position: [0, 0, 0.09]}
contacts:
  - {position: [0.03, 0, 0], normal: [-1, 0, 0], finger: F1}
  - {position: [-0.015, 0.0259807621135, 0], normal: [0.5, -0.866025403784, 0], finger: F2}
  - {position: [-0.015, -0.0259807621135, 0], normal: [0.5, 0.866025403784, 0], finger: F3}
task: {gravity: [0, 0, -9.81]}
forces: {objective: min_max_normal}
