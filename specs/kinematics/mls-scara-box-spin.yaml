# MLS §5.4: the same grasp is not manipulable. Turning the box about the
# line of the contacts (y) needs both fingertips to spin about their
# normals, which soft contacts forbid and SCARA fingers cannot do: the
# coordinated motion is infeasible (G^T V leaves R(J_h)), and the report's
# grasp_properties names the same twist as unfollowable. One knot: the
# motion at one instant.
system: kinematics
hand: ../../hands/mls-scara.yaml
object:
  shape: {box: [0.04, 0.06, 0.04]}
object_pose: {position: [0, 0, 0.1]}
contacts:
  - {finger: left, position: [0, -0.03, 0]}
  - {finger: right, position: [0, 0.03, 0]}
manipulation:
  profile:
    knots:
      - {time: 0.0, angular: [0, 1, 0]}
  step: 0.02
