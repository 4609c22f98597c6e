# The same two contacts as point contacts with friction: not force closure
# (nothing resists a torque about the line through them), yet the weight is
# held by friction: force feasibility is not force closure.
name: antipodal-point
object:
  shape: {box: [0.1, 0.1, 0.1]}
  mass: 0.2
contacts:
  - {position: [0, -0.05, 0], normal: [0, 1, 0], model: point, mu: 0.6}
  - {position: [0, 0.05, 0], normal: [0, -1, 0], model: point, mu: 0.6}
task: {gravity: [0, 0, -9.81]}
forces: {objective: min_normal_sum}
