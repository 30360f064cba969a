experiment:
  conditions: &a [reactive]
  runs: *a
  iterations: [*a, *a, *a, *a, *a, *a, *a, *a]
