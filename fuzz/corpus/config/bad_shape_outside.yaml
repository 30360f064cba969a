shape:
  center: [0.06, 0.0]
  size: 0.1
