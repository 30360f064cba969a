cerebellum:
  k_noi: .inf
