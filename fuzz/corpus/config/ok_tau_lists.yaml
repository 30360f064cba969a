experiment: {period: 0.04}
cerebellum:
  replicas: 3
  tau_decay: [0.2, 0.5, 2.0]
  tau_rise: [0.05, 0.1, 0.3]
  delta: 0.0
