# The paper's Fig. 5: a circle for 325 iterations, then a square at another place.
# Keys not given keep their defaults (configs/default.yaml). SI units.
experiment:
  iterations: 1000          # per run
  runs: 10                  # per condition
  conditions: [reactive, adaptive]
  switch:
    at: 325                 # iteration from which the new shape is shown
    shape:                  # the square: x in [-0.025, 0.065], y in [0.055, 0.145] m, clear of the circle
      type: square
      center: [0.02, 0.10]      # m, workspace coordinates
      size: 0.09                # m, side
    home: [0.02, 0.10]          # m, workspace coordinates: go_home leads to the new shape's centre
shape:                      # the circle: x, y in [-0.05, 0.05] m
  type: circle
  center: [0.0, 0.0]        # m, the centre of the working area
  size: 0.10                # m, diameter
