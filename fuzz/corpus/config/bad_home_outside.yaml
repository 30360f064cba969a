workspace:
  home: [0.2, 0.0]
