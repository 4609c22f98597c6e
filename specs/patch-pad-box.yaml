# Two flat finger pads (2 cm x 1 cm, long edge vertical) hold a 0.4 kg box by
# two opposite faces against gravity and a twisting task moment about the
# grasp axis. A pad is a surface contact ('patch'): its exact wrench cone is
# what point contacts with friction at its four corners can apply, so it
# resists the twist that two point fingers cannot.
name: patch-pad-box
object:
  shape: {box: [0.06, 0.05, 0.08]}
  mass: 0.4
defaults: {model: patch, mu: 0.6}
contacts:
  - {name: left, position: [0, -0.025, 0], normal: [0, 1, 0], size: [0.02, 0.01], edge: [0, 0, 1]}
  - {name: right, position: [0, 0.025, 0], normal: [0, -1, 0], size: [0.02, 0.01], edge: [0, 0, 1]}
task: {gravity: [0, 0, -9.81], wrench: [0, 0, 0, 0, 0.05, 0]}
analysis: {quality: [min_friction, epsilon_l1, min_singular]}
forces: {objective: min_normal_sum}
