experiment: 3
