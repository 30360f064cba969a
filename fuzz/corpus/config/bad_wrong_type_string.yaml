experiment:
  runs: "2"
