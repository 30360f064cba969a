cerebellum:
  thresholds: [0.005, 0.010, 0.015, 0.020]
