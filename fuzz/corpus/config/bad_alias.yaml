experiment:
  runs: *r
