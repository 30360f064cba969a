shape:
  type: hexagon
