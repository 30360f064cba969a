cerebellum:
  eta: .nan
