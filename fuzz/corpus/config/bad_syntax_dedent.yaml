experiment:
  runs: 2
 seed: 3
