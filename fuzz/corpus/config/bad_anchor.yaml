experiment:
  runs: &r 2
  iterations: *r
