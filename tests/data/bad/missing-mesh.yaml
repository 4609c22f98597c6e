object: {mesh: no-such-mesh.stl, scale: 0.001}
contacts:
  - {position: [0, -0.05, 0], normal: [0, 1, 0]}
