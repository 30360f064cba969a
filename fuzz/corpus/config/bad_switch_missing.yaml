experiment:
  switch:
    at: 10
