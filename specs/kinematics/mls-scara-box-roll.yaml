# MLS §5.4's two SCARA fingers hold the box, here with point contacts, and
# tip it about the x axis. Neither fingertip can turn about x (every
# revolute joint is about z), so both roll on the box's faces while the
# prismatic joints carry the contacts up and down: rolling and spinning are
# what a point contact permits. (With the book's soft contacts this start is
# a singular configuration: rank J_h jumps from 6 to 8 as soon as the box
# tips, and the fingers would have to spin about barely tilted normals with
# their z joints; see mls-scara-box-spin.yaml for that grasp.)
system: kinematics
hand: ../../hands/mls-scara.yaml
object:
  shape: {box: [0.04, 0.06, 0.04]}
object_pose: {position: [0, 0, 0.1]}
contacts:
  - {finger: left, position: [0, -0.03, 0], model: point}
  - {finger: right, position: [0, 0.03, 0], model: point}
manipulation:
  profile:
    knots:
      - {time: 0.0, angular: [0.5, 0, 0]}
      - {time: 0.4, angular: [0.5, 0, 0]}
  step: 0.02
  joint_speed_limit: 2.0
