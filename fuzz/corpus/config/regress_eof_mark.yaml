cerebellum:
  replicas: 4
  tau_decay: [0.1, 0.2, 0.3]
erebell