cerebellum:
  delta: 2.5
