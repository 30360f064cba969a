experiment: {runs: 2
