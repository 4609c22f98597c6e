# A PR2-style gripper (hands/revolute-gripper.urdf, written by
# scripts/make_gripper_urdfs.py): two fingers, each a proximal link on a
# revolute joint and a pad link on a second one that keeps the pad parallel.
# l_finger_joint is the one actuated joint; the other three mimic it. The
# fingers swing, so the pads' height along the approach changes as they
# close: sampling places the palm along the approach axis so that both pads
# reach their contacts. Collision boxes come from the URDF.
name: revolute-gripper
urdf: revolute-gripper.urdf
palm_link: palm
fingers:
  - {name: left, tip_link: l_finger_tip_link, tip_offset: [0, -0.012, 0.02], radius: 0.008, max_force: 40,
     max_torque: {l_finger_joint: 4.0}, model: soft, mu: 0.8, mu_torsion: 0.005}
  - {name: right, tip_link: r_finger_tip_link, tip_offset: [0, 0.012, 0.02], radius: 0.008, max_force: 40,
     model: soft, mu: 0.8, mu_torsion: 0.005}
