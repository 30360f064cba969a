experiment:
  switch:
    shape: {size: 0.05, center: [0.01, -0.02], type: circle}
    at: 700
    home: [0.01, -0.02]
teacher: {stop_at: 1800}
