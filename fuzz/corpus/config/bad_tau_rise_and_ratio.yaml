cerebellum:
  tau_rise_ratio: 0.3
  tau_rise: [0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01]
