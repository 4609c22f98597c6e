# A planar cable robot: a 0.2 m x 0.1 m, 1.5 kg platform in a 2 m x 2 m square
# frame, hung by two upper cables and braced by two lower ones (3 degrees of
# freedom, 4 cables: one degree of redundancy), with gravity in the plane
# (-y). Tensions of least sum (min_sum), and a wrench-feasible
# workspace scan over the frame at this orientation.
system: cable
name: planar-four-cable
planar: true
platform: {mass: 1.5, center_of_mass: [0.0, 0.0]}
pose: {position: [0.0, 0.2], angle: 0.0}
defaults: {min_tension: 5, max_tension: 150}
cables:
  - {name: upper-left, anchor: [-1.0, 1.0], attachment: [-0.1, 0.05]}
  - {name: upper-right, anchor: [1.0, 1.0], attachment: [0.1, 0.05]}
  - {name: lower-right, anchor: [1.0, -1.0], attachment: [0.1, -0.05]}
  - {name: lower-left, anchor: [-1.0, -1.0], attachment: [-0.1, -0.05]}
task: {gravity: [0, -9.81]}
forces: {objective: min_sum}
workspace:
  grid: {x: [-0.9, 0.9, 19], y: [-0.9, 0.9, 19]}
