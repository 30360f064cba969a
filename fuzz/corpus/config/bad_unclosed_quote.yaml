experiment:
  conditions: ["reactive]
