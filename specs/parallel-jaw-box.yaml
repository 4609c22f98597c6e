# A parallel-jaw gripper holds a 0.3 kg box by two opposite faces. The jaws'
# actuators only squeeze; the weight is carried by friction at the pads, so
# the hardware profile's joint forces are the two normal forces.
name: parallel-jaw-box
object:
  shape: {box: [0.05, 0.04, 0.05]}
  mass: 0.3
hand: ../hands/parallel-jaw.yaml
object_pose: {position: [0, 0, 0.12]}
contacts:
  - {position: [0, -0.02, 0], normal: [0, 1, 0], finger: left}
  - {position: [0, 0.02, 0], normal: [0, -1, 0], finger: right}
task: {gravity: [0, 0, -9.81]}
forces: {objective: min_normal_sum}
