object: {shape: {box: [0.1, 0.1, 0.1]}, mass: 0.2}
contacts:
  - {position: [0, -0.05, 0], normal: [0, 1, 0], model: soft, mu: 0.6, mu_torsion: 0.01}
  - {position: [0, 0.05, 0], normal: [0, -1, 0], model: soft, mu: 0.6, mu_torsion: 0.01}
