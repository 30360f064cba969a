experiment:
  iterations: 2000
  runs: 3
  seed: 4294967295
  conditions: [adaptive]
  period: 0.01
workspace:
  origin: [0.24, 0.01]
  size: [0.14, 0.28]
  home: [0.01, -0.02]
shape:
  vertices: [[-0.04, -0.04], [0.04, -0.04], [0.0, 0.05]]
  type: polygon
cerebellum:
  tau_decay: [0.04, 0.8]
  thresholds: [0.004, 0.008, 0.012, 0.016, 0.03]
  tau_rise_ratio: 0.25
  replicas: 8
  eta: 0.003
  k_noi: 0.25
  delta: 0.25
  weight_limit: 2.0
reactive:
  epsilon: 0.15
  explore_distance: [0.4, 0.15]
  explore_scale: 0.08
  move_time: 0.4
teacher:
  delay_on: [0.25, 0.07]
  delay_off: [0.15, 0.04]
  intensity: [0.8, 0.1]
  miss_prob: 0.05
  stop_at: 1500
arm:
  links: [0.15, 0.14, 0.06]
  masses: [1.0, 0.8, 0.3]
  physics_rate: 1000
  kp: 25
sensing:
  position_noise: 0.001
render:
  size: [800, 400]
