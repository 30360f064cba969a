cerebellum:
  eta: 2e-3
  thresholds: [5e-3, 1.0e-2, .015, 0.02, 2.5E-2]
