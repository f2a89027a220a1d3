# A first try and the tests' sweep (issue 16): 2 values of eta x 2 of d_stop x 2 subjects x
# 1 seed x the adaptive condition = 8 trials on the short CI trajectory (one 90 deg turn), about
# 2 CPU-s each. docs/experiments.md "Parameter sweeps" explains every key.
name: smoke
description: eta and d_stop of adaptive pulling on the short trajectory
design: grid                   # grid: every combination of the axes; random: `samples` draws
scenario: open_lab             # config/scenarios/<name>.yaml
short: true                    # config/experiment.yaml short_waypoints_m
subjects: [1, 2]
seeds: [0]                     # a trial's emulator seed is seed + subject (as the study's)
conditions: [adaptive]
fixed:                         # dotted key -> value, the same in every trial
  experiment.trial.timeout_s: 60.0
axes:                          # dotted key -> the values of the grid
  adaptive_pulling.ky_max_eta_n_per_m: [200.0, 400.0]
  adaptive_pulling.stop_distance_m: [0.35, 0.5]
