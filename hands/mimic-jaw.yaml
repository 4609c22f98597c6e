# A Franka-Panda-style parallel gripper (hands/mimic-jaw.urdf, written by
# scripts/make_gripper_urdfs.py): two prismatic jaws, closed at their lower
# limit 0 and open at 0.04 m; finger_joint2 mimics finger_joint1, so the hand
# has one actuated joint and its profile one set-point. The collision boxes
# (hand housing and the two fingers) come from the URDF's <collision>
# elements; no `open:` is needed: the widest opening within the limits is
# the upper limit. The soft fingertip pads are spheres half proud of the
# fingers' inner faces.
name: mimic-jaw
urdf: mimic-jaw.urdf
palm_link: hand
fingers:
  - {name: left, tip_link: leftfinger, tip_offset: [0, 0.008, 0.045], radius: 0.008, max_force: 70,
     model: soft, mu: 0.8, mu_torsion: 0.005}
  - {name: right, tip_link: rightfinger, tip_offset: [0, -0.008, 0.045], radius: 0.008, max_force: 70,
     model: soft, mu: 0.8, mu_torsion: 0.005}
