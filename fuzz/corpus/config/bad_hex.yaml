experiment:
  seed: 0x10
