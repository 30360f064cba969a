experiment:
  runs: 4
  period: 1e-2
