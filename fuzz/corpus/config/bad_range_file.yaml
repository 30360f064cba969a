# A config with one value out of range: the loader's error must name this file, line 4, column 11.
experiment:
  runs: 2
  period: 0.2             # s, above the 0.1 s limit
