experiment:
  conditions: []
