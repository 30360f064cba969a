arm:
  physics_rate: 333
