# A 60 kg humanoid standing on two rectangular soles (0.22 m x 0.10 m, heel to
# toe along x), its COM 2 cm ahead of the ankles and pushed sideways and
# twisted about the vertical by the task wrench. Each sole is a surface
# contact ('patch'): solved as its four corner point contacts on exact cones,
# reported per foot with the net force, the centre of pressure inside the sole,
# the yaw moment and how close each is to its limit (forces.patches).
system: legged
name: legged-biped-patch
body: {mass: 60.0, center_of_mass: [0.02, 0.0, 0.85]}
feet:
  - {name: L, position: [0.0, 0.10, 0.0], normal: [0, 0, 1], model: patch, size: [0.22, 0.10], edge: [1, 0, 0], mu: 0.7}
  - {name: R, position: [0.0, -0.10, 0.0], normal: [0, 0, 1], model: patch, size: [0.22, 0.10], edge: [1, 0, 0], mu: 0.7}
task: {gravity: [0, 0, -9.81], wrench: [0, 20.0, 0, 0, 0, 6.0]}
forces: {objective: min_norm}
