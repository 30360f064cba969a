# The person teacher fitted to Figs. 3 and 4 (issue #26, `make study-fit`; docs/comparison.md, "The fit"):
# configs/paper.yaml with the teacher of the best of 96 Latin-hypercube points (seed 26) over teacher.intensity[0], teacher.intensity[1], teacher.delay_off[0], teacher.delay_off[1], teacher.delay_on[0], teacher.delay_on[1], teacher.insist, teacher.commit.
# dacpaint configuration, every key (SI units); dp_config_load_* reads it back exactly.
experiment:
  iterations: 3000  # per run
  runs: 4  # per condition
  seed: 1  # run r of a condition uses seed + r
  conditions: [reactive, adaptive]  # reactive and/or adaptive
  period: 0.02  # s, Ts, one control iteration
workspace:
  origin: [0.235, 0]  # m, centre of the working area, shoulder frame
  size: [0.15, 0.3]  # m, depth (x), width (y)
  home: [0, 0]  # m, workspace coordinates, inside the area
shape:  # workspace coordinates, m
  type: square
  center: [0, 0]  # m
  size: 0.1  # m, side
cerebellum:
  thresholds: [0.005, 0.01, 0.015, 0.02, 0.025]  # m, cs_i = 1 when d < thresholds[i]
  replicas: 10  # filter pairs per CS
  tau_decay: [0.05, 0.06974753969812106, 0.09729438587881944, 0.13572088082974532, 0.18932395047073236, 0.2640975950252502, 0.36840314986403866, 0.5139042664010975, 0.7168711644368864, 1]  # s, one per replica
  tau_rise: [0.010000000000000002, 0.013949507939624212, 0.01945887717576389, 0.027144176165949066, 0.03786479009414648, 0.052819519005050046, 0.07368062997280773, 0.10278085328021952, 0.14337423288737727, 0.2]  # s, one per replica
  eta: 0.002  # learning rate
  k_noi: 0.3  # nucleo-olivary inhibition gain
  delta: 0.3  # s, learning delay, at most 100 periods
  weight_limit: 1  # w_max: weights stay in [-w_max, w_max]
reactive:
  epsilon: 0.1  # go home when h > epsilon
  explore_distance: [0.3, 0.1]  # mean, std, in units of explore_scale
  explore_scale: 0.1  # m
  move_time: 0.5  # s, one movement, at least one period
teacher:
  model: person  # step (model.md) | person (docs/teacher.md)
  delay_on: [0.187124, 0.0382733]  # s, mean, std of the delay before a grasp
  delay_off: [0.270837, 0.0349887]  # s, mean, std of the delay before a release
  intensity: [0.87859, 0.100545]  # mean, std of the grasp intensity
  miss_prob: 0  # probability that a crossing is ignored
  rise: 0  # s, person: time constant of the squeeze (0: a step)
  comply_speed: 0  # m/s, person: moving home this fast counts as complying (0: inside only)
  commit: true  # person: a seen crossing is grasped even if the pen came back
  insist: 4.48765  # s, person: an ignored grasp grows toward 1 with this time constant (0: never)
arm:
  links: [0.152, 0.141, 0.0625]  # m, upper arm, forearm, hand
  masses: [1.1, 0.9, 0.29]  # kg
  physics_rate: 500  # Hz, a whole number of steps per period
  kp: 20  # 1/s, joint servo gain
  smooth_retarget: true  # a new target keeps the hand's velocity (false: it starts at rest)
sensing:
  position_noise: 0.0005  # m, std of the table's pen reading
context:
  enabled: false  # the contextual layer against extinction (adaptive condition)
  absence_after: 30  # s, no feedback for this long: the teacher is taken to be gone
render:
  size: [1200, 600]  # px, width, height
