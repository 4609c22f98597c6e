# Two soft fingers hold a 0.5 kg box by opposite faces, solved with a friction
# safety factor of 0.8: the contact forces are the minimum-force solution on
# cones of friction 0.8 mu, so every contact keeps 20 % of its friction in
# reserve (friction_use <= 0.8 against the full mu) instead of sitting at slip.
# margin_load_scale: how many times the load the grasp holds at that margin
# with normal forces up to max_normal_force.
name: box-friction-margin
object:
  shape: {box: [0.10, 0.06, 0.04]}
  mass: 0.5
defaults: {model: soft, mu: 0.5, mu_torsion: 0.005}
contacts:
  - {position: [0.01, -0.03, 0.0], normal: [0, 1, 0]}
  - {position: [-0.01, 0.03, 0.0], normal: [0, -1, 0]}
task: {gravity: [0, 0, -9.81], wrench: [0.5, 0, 0, 0, 0, 0.01]}
analysis: {quality: [epsilon_l1, margin_load_scale]}
forces: {objective: min_normal_sum, friction_margin: 0.8, max_normal_force: 30}
