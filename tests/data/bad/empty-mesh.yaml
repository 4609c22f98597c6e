object: {mesh: empty.stl}
contacts:
  - {position: [0, -0.05, 0], normal: [0, 1, 0]}
