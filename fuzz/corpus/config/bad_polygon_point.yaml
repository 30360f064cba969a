shape:
  type: polygon
  vertices: [[-0.04, -0.04, 0], [0.04, -0.04], [0.0, 0.05]]
