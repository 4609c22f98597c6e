# An eight-cable, fully constrained spatial robot in the crossed layout of the
# IPAnema / CoGiRo family: a 4 m x 3 m x 2.5 m frame with a winch at the top and
# the bottom of each pillar, and a 0.24 m x 0.24 m x 0.12 m, 10 kg platform.
# Each pillar's pair of cables goes to the platform corners on the far side in
# x, so the cables of neighbouring pillars cross. Tensions within [10, 400] N by
# the improved closed form (centred in their range, so the scan's tension
# margins say how much room each position leaves), and a wrench-feasible
# workspace scan at the pose's orientation (yaw 0.1 rad).
system: cable
name: eight-cable-crossed
platform: {mass: 10.0, center_of_mass: [0.0, 0.0, 0.0]}
pose: {position: [0.3, -0.2, 1.2], rpy: [0.0, 0.0, 0.1]}
defaults: {min_tension: 10, max_tension: 400}
cables:
  - {name: upper-front-left, anchor: [2, 1.5, 2.5], attachment: [-0.12, 0.12, 0.06]}
  - {name: upper-rear-left, anchor: [-2, 1.5, 2.5], attachment: [0.12, 0.12, 0.06]}
  - {name: upper-rear-right, anchor: [-2, -1.5, 2.5], attachment: [0.12, -0.12, 0.06]}
  - {name: upper-front-right, anchor: [2, -1.5, 2.5], attachment: [-0.12, -0.12, 0.06]}
  - {name: lower-front-left, anchor: [2, 1.5, 0], attachment: [-0.12, 0.12, -0.06]}
  - {name: lower-rear-left, anchor: [-2, 1.5, 0], attachment: [0.12, 0.12, -0.06]}
  - {name: lower-rear-right, anchor: [-2, -1.5, 0], attachment: [0.12, -0.12, -0.06]}
  - {name: lower-front-right, anchor: [2, -1.5, 0], attachment: [-0.12, -0.12, -0.06]}
task: {gravity: [0, 0, -9.81]}
forces: {objective: closed_form}
workspace:
  grid: {x: [-1.8, 1.8, 9], y: [-1.3, 1.3, 7], z: [0.2, 2.3, 8]}
