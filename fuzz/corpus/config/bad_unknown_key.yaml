cerebellum:
  etta: 0.1
