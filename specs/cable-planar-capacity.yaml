# The planar four-cable robot of planar-four-cable.yaml, scanned for the
# workspaces of the cable-robot literature: every position of the grid at
# five platform angles (±0.1 rad), wrench-feasible over a box of required wrenches
# (±4 N in the plane, ±0.2 N·m about z, on top of gravity) with its
# capacity margin (the colour of the workspace picture), and wrench closure
# (the cables can resist any wrench with positive tensions). The total
# orientation workspace (positions feasible at every scanned angle) is
# NAME.orientation_workspace.csv.
system: cable
name: cable-planar-capacity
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
  criteria: [wrench_feasible, wrench_closure]
  wrench_set: {min: [-4, -4, -0.2], max: [4, 4, 0.2]}
  orientations: {angle: [-0.1, 0.1, 5]}
