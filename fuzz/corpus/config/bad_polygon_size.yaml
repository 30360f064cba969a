shape:
  type: polygon
  size: 0.1
  vertices: [[-0.04, -0.04], [0.04, -0.04], [0.0, 0.05]]
