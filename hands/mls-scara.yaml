# The two SCARA fingers of MLS §5.4 (Table 5.4 example): each finger has three
# revolute joints about the palm's z axis and a prismatic joint along z, so
# its fingertip can translate but not rotate about an axis in the xy-plane.
# Product-of-exponentials form: axes and points in the palm frame at zero
# joint values; the fingertip frame's origin is the fingertip sphere's centre.
name: mls-scara
fingers:
  - name: left
    joints:
      - {name: left_1, type: revolute, axis: [0, 0, 1], point: [0, -0.12, 0], limits: [-2.6, 2.6], max_torque: 2.0}
      - {name: left_2, type: revolute, axis: [0, 0, 1], point: [0, -0.07, 0], limits: [-2.6, 2.6], max_torque: 1.5}
      - {name: left_3, type: revolute, axis: [0, 0, 1], point: [0, -0.03, 0], limits: [-2.6, 2.6], max_torque: 1.0}
      - {name: left_z, type: prismatic, axis: [0, 0, 1], limits: [0.0, 0.2], max_torque: 30}
    tip: {position: [0, 0.0, 0]}
    radius: 0.005
    max_force: 20
    model: soft
    mu: 0.6
    mu_torsion: 0.01
  - name: right
    joints:
      - {name: right_1, type: revolute, axis: [0, 0, 1], point: [0, 0.12, 0], limits: [-2.6, 2.6], max_torque: 2.0}
      - {name: right_2, type: revolute, axis: [0, 0, 1], point: [0, 0.07, 0], limits: [-2.6, 2.6], max_torque: 1.5}
      - {name: right_3, type: revolute, axis: [0, 0, 1], point: [0, 0.03, 0], limits: [-2.6, 2.6], max_torque: 1.0}
      - {name: right_z, type: prismatic, axis: [0, 0, 1], limits: [0.0, 0.2], max_torque: 30}
    tip: {position: [0, 0.0, 0]}
    radius: 0.005
    max_force: 20
    model: soft
    mu: 0.6
    mu_torsion: 0.01
