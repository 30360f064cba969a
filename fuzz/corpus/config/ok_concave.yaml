# A concave shape: a U opening forward (+x), 10 cm deep and 16 cm wide with a 6 cm x 6 cm notch,
# so that the pen can be outside while surrounded by the shape on three sides. SI units; the
# other keys keep their defaults (configs/default.yaml).
experiment:
  iterations: 3000          # per run
  runs: 10                  # per condition
  conditions: [reactive, adaptive]
workspace:
  home: [-0.03, 0.0]        # m, workspace coordinates: in the base of the U (the area's centre lies in the notch)
shape:                      # workspace coordinates, m; area 0.0124 m^2
  type: polygon
  vertices:                 # counter-clockwise
    - [-0.05, -0.08]
    - [0.05, -0.08]
    - [0.05, -0.03]         # right arm, inner edge
    - [-0.01, -0.03]        # bottom of the notch
    - [-0.01, 0.03]
    - [0.05, 0.03]          # left arm, inner edge
    - [0.05, 0.08]
    - [-0.05, 0.08]
