experiment:
  runs: !!int 2
