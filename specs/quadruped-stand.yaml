# A 12 kg quadruped standing on flat ground, its COM 3 cm ahead of the middle of
# the feet and a 3 N lateral push on the body. Each leg is a hip-abduction,
# hip-pitch, knee chain (0.21 m thigh and shank) at the posture of the stance;
# its jacobian maps joint rates to the body's velocity relative to the foot
# (minus the foot Jacobian), so tau = J^T f are the joint torques (README).
system: legged
name: quadruped-stand
body: {mass: 12.0, center_of_mass: [0.03, 0.0, 0.30]}
defaults: {model: point, mu: 0.6}
feet:
  - name: FL
    position: [0.20, 0.15, 0.0]
    normal: [0, 0, 1]
    jacobian: [[0.0, 0.30, 0.15], [-0.30, 0.0, 0.0], [0.0, 0.0, 0.14697]]
    joints: [FL.hip_ab, FL.hip, FL.knee]
    torque_limits: [[-15, 15], [-15, 15], [-8, 8]]
  - name: FR
    position: [0.20, -0.15, 0.0]
    normal: [0, 0, 1]
    jacobian: [[0.0, 0.30, 0.15], [-0.30, 0.0, 0.0], [0.0, 0.0, 0.14697]]
    joints: [FR.hip_ab, FR.hip, FR.knee]
    torque_limits: [[-15, 15], [-15, 15], [-8, 8]]
  - name: HL
    position: [-0.20, 0.15, 0.0]
    normal: [0, 0, 1]
    jacobian: [[0.0, 0.30, 0.15], [-0.30, 0.0, 0.0], [0.0, 0.0, -0.14697]]
    joints: [HL.hip_ab, HL.hip, HL.knee]
    torque_limits: [[-15, 15], [-15, 15], [-8, 8]]
  - name: HR
    position: [-0.20, -0.15, 0.0]
    normal: [0, 0, 1]
    jacobian: [[0.0, 0.30, 0.15], [-0.30, 0.0, 0.0], [0.0, 0.0, -0.14697]]
    joints: [HR.hip_ab, HR.hip, HR.knee]
    torque_limits: [[-15, 15], [-15, 15], [-8, 8]]
task: {gravity: [0, 0, -9.81], wrench: [0, 3.0, 0, 0, 0, 0]}
forces: {objective: min_norm, max_normal_force: 200}
