cerebellum:
  tau_decay: [1.0, 0.05]
