{experiment: {runs: 2, seed: 7, conditions: [adaptive]}, cerebellum: {eta: 0.5, k_noi: 1, delta: 0, weight_limit: 7.99}}
