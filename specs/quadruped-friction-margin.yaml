# A 12 kg quadruped standing in a V-shaped trench (each side 20 degrees off
# flat, normals tilted towards the middle) and pushed forward by 25 N. Without
# a margin the minimum-norm foot forces use 82 % of the friction cone at the
# hind feet; with the friction safety factor 0.7 they are solved on cones of
# 0.7 mu, so every foot keeps at least 30 % in reserve (friction_use <= 0.7
# against the full mu = 0.6) at a slightly larger norm.
system: legged
name: quadruped-friction-margin
body: {mass: 12.0, center_of_mass: [0.0, 0.0, 0.30]}
defaults: {model: point, mu: 0.6}
feet:
  - {name: FL, position: [0.20, 0.15, 0.0], normal: [0, -0.3420201433, 0.9396926208]}
  - {name: FR, position: [0.20, -0.15, 0.0], normal: [0, 0.3420201433, 0.9396926208]}
  - {name: HL, position: [-0.20, 0.15, 0.0], normal: [0, -0.3420201433, 0.9396926208]}
  - {name: HR, position: [-0.20, -0.15, 0.0], normal: [0, 0.3420201433, 0.9396926208]}
task: {gravity: [0, 0, -9.81], wrench: [25.0, 0, 0, 0, 0, 0]}
forces: {objective: min_norm, max_normal_force: 200, friction_margin: 0.7}
