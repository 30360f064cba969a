# The paper's protocol (Figs. 3 and 4): a square, 10 reactive and 10 adaptive runs of 3000 iterations.
# These are exactly the built-in defaults (dp_config_default); every key is optional. SI units.
experiment:
  iterations: 3000          # per run
  runs: 10                  # per condition
  seed: 1                   # run r of a condition uses seed + r
  conditions: [reactive, adaptive]
  period: 0.02              # s, Ts, one control iteration (50 Hz)
workspace:
  origin: [0.235, 0.0]      # m, centre of the working area in the shoulder frame (x forward, y left)
  size: [0.15, 0.30]        # m, depth (x), width (y)
  home: [0.0, 0.0]          # m, workspace coordinates, where go_home pulls the pen
shape:                      # workspace coordinates, m
  type: square              # square | circle | polygon
  center: [0.0, 0.0]        # m
  size: 0.10                # m, square: side; circle: diameter
cerebellum:
  thresholds: [0.005, 0.010, 0.015, 0.020, 0.025]   # m, cs_i = 1 when d < thresholds[i]
  replicas: 10              # filter pairs per CS (N = 5 x 10 = 50 bases)
  tau_decay: [0.05, 1.0]    # s, log-spaced over the replicas (or a list of `replicas` values)
  tau_rise_ratio: 0.2       # tau_rise = 0.2 tau_decay (or tau_rise: a list of `replicas` values, s)
  eta: 0.002                # learning rate
  k_noi: 0.3                # nucleo-olivary inhibition gain
  delta: 0.3                # s, learning delay (D = 15 iterations)
  weight_limit: 1.0         # w_max: weights stay in [-w_max, w_max]
reactive:
  epsilon: 0.1              # go home when h > epsilon
  explore_distance: [0.3, 0.1]   # mean, std, in units of explore_scale
  explore_scale: 0.1        # m
  move_time: 0.5            # s, duration of one movement
teacher:
  delay_on: [0.30, 0.08]    # s, mean, std of the delay before a grasp
  delay_off: [0.20, 0.05]   # s, mean, std of the delay before a release
  intensity: [0.9, 0.05]    # mean, std of the grasp intensity (clipped to [0, 1])
  miss_prob: 0.0            # probability that a crossing is ignored
arm:
  links: [0.152, 0.141, 0.0625]   # m, upper arm, forearm, wrist to palm centre
  masses: [1.10, 0.90, 0.29]      # kg
  physics_rate: 500         # Hz, 10 physics steps per iteration
  kp: 20.0                  # 1/s, joint velocity servo gain
sensing:
  position_noise: 0.0005    # m, std of the table's pen reading, per axis
render:
  size: [1200, 600]         # px, width, height
