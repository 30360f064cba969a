cerebellum:
  eta: 0.6
