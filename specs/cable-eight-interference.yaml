# The eight-cable crossed robot of eight-cable-crossed.yaml, scanned for all
# three workspace criteria of the cable-robot literature: wrench-feasible over
# a box of required wrenches (±10 N, ±1 N·m on top of gravity) with its
# capacity margin, wrench closure, and interference-free — 8 mm cables that
# must not touch each other, the platform (a 0.24 × 0.24 × 0.12 m box whose
# corners are the attachment points) or two obstacles in the frame: a crate on
# the floor (a box) and a mug-shaped casting read from a mesh (scaled ×10).
system: cable
name: cable-eight-interference
platform: {mass: 10.0, center_of_mass: [0.0, 0.0, 0.0], shape: {box: [0.24, 0.24, 0.12]}}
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
  grid: {x: [-1.5, 1.5, 7], y: [-1.0, 1.0, 5], z: [0.4, 2.0, 5]}
  criteria: [wrench_feasible, wrench_closure, interference_free]
  wrench_set: {min: [-10, -10, -10, -1, -1, -1], max: [10, 10, 10, 1, 1, 1]}
  cable_diameter: 0.008
  obstacles:
    - {name: crate, shape: {box: [0.8, 0.6, 0.5]}, pose: {position: [1.2, -0.9, 0.25]}}
    - {name: casting, mesh: ../meshes/mug.ply, scale: 3.0, pose: {position: [-1.4, 1.0, 0.0], rpy: [0, 0, 0.5]}}
