experiment:
  runs: 2
  runs: 3
