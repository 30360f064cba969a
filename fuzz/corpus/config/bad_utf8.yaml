experiment:
  runs: 2 # ÿþ
