cerebellum:
  eta: 1e400
