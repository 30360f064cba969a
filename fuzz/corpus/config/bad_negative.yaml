experiment:
  runs: -1
