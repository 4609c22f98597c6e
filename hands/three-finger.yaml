# A three-finger hand of the Barrett/HKUST family: three identical fingers on
# a circle of radius 0.05 m around the palm's z axis, 120° apart. Each finger
# has a spread joint (about z, turning the finger's plane), a proximal and a
# distal flexion joint (curling the finger towards the palm's axis).
# Proximal link 0.07 m, distal link to the fingertip sphere's centre 0.05 m.
# Product-of-exponentials form: palm frame, zero joint values = fingers
# straight up.
#
# Collision bodies (palm frame, zero joint values): the palm, a slab below the
# finger bases, and per finger a capsule along each link: the proximal one
# moves with the spread and proximal joints (link 2), the distal one with all
# three (link 3) and stops short of the fingertip sphere.
name: three-finger
palm:
  bodies:
    - {name: palm, box: [0.14, 0.14, 0.02], position: [0, 0, -0.01]}
fingers:
  - name: F1
    joints:
      - {name: F1_spread, type: revolute, axis: [0, 0, 1], point: [0.05, 0, 0], limits: [-0.6, 0.6], max_torque: 0.8}
      - {name: F1_proximal, type: revolute, axis: [0, -1, 0], point: [0.05, 0, 0], limits: [-1.0, 2.4], max_torque: 1.2}
      - {name: F1_distal, type: revolute, axis: [0, -1, 0], point: [0.05, 0, 0.07], limits: [0.0, 2.4], max_torque: 0.6}
    tip: {position: [0.05, 0, 0.12]}
    radius: 0.012
    max_force: 15
    model: soft
    mu: 0.7
    mu_torsion: 0.005
    bodies:
      - {name: F1_proximal_link, capsule: [0.01, 0.07], position: [0.05, 0, 0.035], link: 2}
      - {name: F1_distal_link, capsule: [0.009, 0.035], position: [0.05, 0, 0.0875], link: 3}
  - name: F2
    joints:
      - {name: F2_spread, type: revolute, axis: [0, 0, 1], point: [-0.025, 0.0433012701892, 0], limits: [-0.6, 0.6], max_torque: 0.8}
      - {name: F2_proximal, type: revolute, axis: [0.866025403784, 0.5, 0], point: [-0.025, 0.0433012701892, 0], limits: [-1.0, 2.4], max_torque: 1.2}
      - {name: F2_distal, type: revolute, axis: [0.866025403784, 0.5, 0], point: [-0.025, 0.0433012701892, 0.07], limits: [0.0, 2.4], max_torque: 0.6}
    tip: {position: [-0.025, 0.0433012701892, 0.12]}
    radius: 0.012
    max_force: 15
    model: soft
    mu: 0.7
    mu_torsion: 0.005
    bodies:
      - {name: F2_proximal_link, capsule: [0.01, 0.07], position: [-0.025, 0.0433012701892, 0.035], link: 2}
      - {name: F2_distal_link, capsule: [0.009, 0.035], position: [-0.025, 0.0433012701892, 0.0875], link: 3}
  - name: F3
    joints:
      - {name: F3_spread, type: revolute, axis: [0, 0, 1], point: [-0.025, -0.0433012701892, 0], limits: [-0.6, 0.6], max_torque: 0.8}
      - {name: F3_proximal, type: revolute, axis: [-0.866025403784, 0.5, 0], point: [-0.025, -0.0433012701892, 0], limits: [-1.0, 2.4], max_torque: 1.2}
      - {name: F3_distal, type: revolute, axis: [-0.866025403784, 0.5, 0], point: [-0.025, -0.0433012701892, 0.07], limits: [0.0, 2.4], max_torque: 0.6}
    tip: {position: [-0.025, -0.0433012701892, 0.12]}
    radius: 0.012
    max_force: 15
    model: soft
    mu: 0.7
    mu_torsion: 0.005
    bodies:
      - {name: F3_proximal_link, capsule: [0.01, 0.07], position: [-0.025, -0.0433012701892, 0.035], link: 2}
      - {name: F3_distal_link, capsule: [0.009, 0.035], position: [-0.025, -0.0433012701892, 0.0875], link: 3}
