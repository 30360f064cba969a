experiment:
  iterations: 100
  switch:
    at: 200
    shape: {type: circle, size: 0.05}
