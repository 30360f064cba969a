workspace:
  size: 0.1
