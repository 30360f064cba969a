cerebellum:
  tau_decay: [0.0001, 1.0]
