object: {shape: {box: [0.1, 0.1, 0.1]}}
contacts:
  - {position: [0, -0.05, 0], normla: [0, 1, 0]}
  - {position: [0, 0.05, 0], normal: [0, -1, 0]}
