cerebellum:
  replicas: 1
  tau_decay: [0.3]
