# A parallel-jaw gripper: two jaws, each driven by one prismatic joint that
# closes it towards the other along the palm's y axis. The rounded pads are
# modelled as fingertip spheres. Product-of-exponentials form (palm frame,
# zero joint values = jaws fully open).
name: parallel-jaw
fingers:
  - name: left
    joints:
      - {name: left_jaw, type: prismatic, axis: [0, 1, 0], limits: [0.0, 0.045], max_torque: 40}
    tip: {position: [0, -0.05, 0.12]}
    radius: 0.008
    max_force: 50
    model: soft
    mu: 0.8
    mu_torsion: 0.005
  - name: right
    joints:
      - {name: right_jaw, type: prismatic, axis: [0, -1, 0], limits: [0.0, 0.045], max_torque: 40}
    tip: {position: [0, 0.05, 0.12]}
    radius: 0.008
    max_force: 50
    model: soft
    mu: 0.8
    mu_torsion: 0.005
