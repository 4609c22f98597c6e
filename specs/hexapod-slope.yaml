# A 2.5 kg hexapod standing on a 15 degree slope (rising along +x): the ground is
# the plane z = tan(15 deg) x, every foot normal is the slope's [-sin 15, 0, cos 15],
# the body's COM is 0.12 m above the slope and 1 cm uphill of the middle foot pair.
# Gravity stays vertical, so friction must hold the downhill pull of
# m g sin 15 = 6.35 N (mu = 0.5 > tan 15 = 0.27).
system: legged
name: hexapod-slope
body: {mass: 2.5, center_of_mass: [-0.021399, 0.0, 0.118499]}
defaults: {model: point, mu: 0.5}
feet:
  - {name: L1, position: [0.241481, 0.16, 0.064705], normal: [-0.258819, 0, 0.965926]}
  - {name: L2, position: [0.0, 0.20, 0.0], normal: [-0.258819, 0, 0.965926]}
  - {name: L3, position: [-0.241481, 0.16, -0.064705], normal: [-0.258819, 0, 0.965926]}
  - {name: R1, position: [0.241481, -0.16, 0.064705], normal: [-0.258819, 0, 0.965926]}
  - {name: R2, position: [0.0, -0.20, 0.0], normal: [-0.258819, 0, 0.965926]}
  - {name: R3, position: [-0.241481, -0.16, -0.064705], normal: [-0.258819, 0, 0.965926]}
task: {gravity: [0, 0, -9.81]}
forces: {objective: min_norm, max_normal_force: 50}
