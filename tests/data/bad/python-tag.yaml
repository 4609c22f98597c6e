name: !!python/object/apply:os.system ["touch graspcli-python-tag-was-executed"]
object: {shape: {box: [0.1, 0.1, 0.1]}}
contacts:
  - {position: [0, -0.05, 0], normal: [0, 1, 0]}
