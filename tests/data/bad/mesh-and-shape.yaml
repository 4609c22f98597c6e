object: {shape: {box: [0.1, 0.1, 0.1]}, mesh: ../../../meshes/box-100x60x40mm.stl}
contacts:
  - {position: [0, -0.05, 0], normal: [0, 1, 0]}
