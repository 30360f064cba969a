experimnt:
  runs: 2
