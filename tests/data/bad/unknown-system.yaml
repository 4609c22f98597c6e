system: grsp
object: {shape: {box: [0.1, 0.1, 0.1]}}
