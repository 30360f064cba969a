experiment:
  [runs]: 2
