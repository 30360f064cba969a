cerebellum:
  replicas: 32
