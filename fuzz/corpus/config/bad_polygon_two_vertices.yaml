shape:
  type: polygon
  vertices: [[0, 0], [0.01, 0]]
