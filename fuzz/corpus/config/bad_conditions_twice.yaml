experiment:
  conditions: [reactive, reactive]
