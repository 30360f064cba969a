experiment:
  runs:
