experiment:
  runs: 010
