experiment:
	runs: 2
