# The eight-cable crossed robot of eight-cable-crossed.yaml: its orientation
# workspace. At each of 45 positions the platform is turned through 27
# orientations (roll and pitch ±0.1 rad, yaw 0.1 ± 0.1 rad); a pose is
# wrench-feasible when the cables can hold the platform against gravity plus
# any of six required wrenches (±20 N along x, y and z, a list: its convex
# hull), with the capacity margin saying by how much. The total orientation
# workspace, NAME.orientation_workspace.csv, holds the positions feasible at
# every one of the 27 orientations.
system: cable
name: cable-eight-orientation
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
forces: {objective: min_norm}
workspace:
  grid: {x: [-1.0, 1.0, 5], y: [-0.6, 0.6, 3], z: [0.6, 1.8, 3]}
  criteria: [wrench_feasible]
  wrench_set:
    wrenches:
      - [20, 0, 0, 0, 0, 0]
      - [-20, 0, 0, 0, 0, 0]
      - [0, 20, 0, 0, 0, 0]
      - [0, -20, 0, 0, 0, 0]
      - [0, 0, 20, 0, 0, 0]
      - [0, 0, -20, 0, 0, 0]
  orientations: {roll: [-0.1, 0.1, 3], pitch: [-0.1, 0.1, 3], yaw: [0.0, 0.2, 3]}
