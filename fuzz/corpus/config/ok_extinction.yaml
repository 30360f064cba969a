# Extinction: the adaptive controller learns for 1500 iterations, then the teacher stops grasping;
# without US the CR decays (k_noi), as model.md §4 expects. Other keys: the defaults. SI units.
experiment:
  iterations: 3000          # per run
  runs: 10
  conditions: [adaptive]
teacher:
  stop_at: 1500             # iteration from which the teacher gives no feedback
