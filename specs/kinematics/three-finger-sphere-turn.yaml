# The three-finger hand turns a ball (r = 3.5 cm) it holds with point
# contacts, first about the palm's vertical axis, then about a horizontal
# one while lifting it. The fingertips cannot turn with the ball (three
# joints place a fingertip, they do not orient it), so they roll on it: the
# contacts wander over both surfaces, and G(η) and J_h are rebuilt at every
# step, with force closure and manipulability. Joint rates stay within
# 3 rad/s.
system: kinematics
hand: ../../hands/three-finger.yaml
object:
  shape: {sphere: 0.035}
object_pose: {position: [0, 0, 0.1]}
contacts:
  - {finger: F1, position: [0.035, 0, 0], model: point}
  - {finger: F2, position: [-0.0175, 0.0303108891325, 0], model: point}
  - {finger: F3, position: [-0.0175, -0.0303108891325, 0], model: point}
manipulation:
  twist_frame: palm
  profile:
    interpolation: hold
    knots:
      - {time: 0.0, angular: [0, 0, 0.5]}
      - {time: 0.4, linear: [0, 0, 0.02], angular: [0.4, 0, 0]}
      - {time: 0.8}
  step: 0.02
  joint_speed_limit: 3.0
