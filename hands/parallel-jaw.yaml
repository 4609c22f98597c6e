# A parallel-jaw gripper: two jaws, each driven by one prismatic joint that
# closes it towards the other along the palm's y axis. The rounded pads are
# modelled as fingertip spheres. Product-of-exponentials form (palm frame,
# zero joint values = jaws fully open: the pre-grasp opening, 0.1 m between
# the pad centres).
#
# Collision bodies (palm frame, zero joint values): the housing, a block below
# the jaws' slide, and one plate per jaw, moving with its jaw (link 1, after
# its joint). A plate's inner face is the plane of its pad's centre, so the
# pad stands half proud of it and a plate never touches a face the pad
# touches. The hand approaches an object along the palm's +z.
name: parallel-jaw
palm:
  bodies:
    - {name: housing, box: [0.05, 0.15, 0.03], position: [0, 0, 0.015]}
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
    bodies:
      - {name: left_plate, box: [0.02, 0.01, 0.095], position: [0, -0.055, 0.0775], link: 1}
  - name: right
    joints:
      - {name: right_jaw, type: prismatic, axis: [0, -1, 0], limits: [0.0, 0.045], max_torque: 40}
    tip: {position: [0, 0.05, 0.12]}
    radius: 0.008
    max_force: 50
    model: soft
    mu: 0.8
    mu_torsion: 0.005
    bodies:
      - {name: right_plate, box: [0.02, 0.01, 0.095], position: [0, 0.055, 0.0775], link: 1}
