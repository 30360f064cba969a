experiment: a

  b
