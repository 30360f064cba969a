experiment:
  runs: 2.5
