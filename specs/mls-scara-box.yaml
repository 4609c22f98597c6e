# MLS §5.4: two SCARA fingers grasp a box with soft contacts on opposite faces.
# Force closure, but not manipulable: no finger can rotate its fingertip about
# the contact normal, so the box cannot be turned about the line of contacts.
name: mls-scara-box
object:
  shape: {box: [0.04, 0.06, 0.04]}
  mass: 0.2
hand: ../hands/mls-scara.yaml
object_pose: {position: [0, 0, 0.1]}
contacts:
  - {position: [0, -0.03, 0], normal: [0, 1, 0], finger: left}
  - {position: [0, 0.03, 0], normal: [0, -1, 0], finger: right}
task: {gravity: [0, 0, -9.81]}
forces: {objective: min_normal_sum}
