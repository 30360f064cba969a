experiment:
  iterations: 100
teacher:
  stop_at: 200
