experiment:
  conditions: [passive]
