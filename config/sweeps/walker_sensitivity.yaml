# Issue 16 item 2: how both conditions depend on each walker parameter of the guided turn and
# on the veering, one at a time around the calibrated walker (the first value, 1.0, is each
# subject's own draw), on the held-out subjects 7-12, both conditions (the calibration chose
# its point on the baseline of subjects 1-6 only). Every value
# stays inside the published range of docs/emulator.md "Walker model":
#   direction_deadband_rad  9.6-24 deg drawn  x 0.5 / 1.25  -> 4.8-12 / 12-30 deg (thresholds 18-33 deg)
#   turn_time_constant_s    0.25-0.75 s drawn x 0.67 / 1.33 -> 0.17-0.5 / 0.33-1.0 s
#   drift_scale             Kallie et al. 2007's three veering sources x 0.5 / 2
# (the reaction time's effect on the baseline is in walker_calibration.yaml's table)
# 7 points x 6 subjects x 2 conditions = 84 trials of the study's trajectory (about 6 CPU-s each).
# docs/experiments.md "Walker calibration" shows the report's plots and a table.
name: walker_sensitivity
description: both conditions against each guided-turn walker parameter, held-out subjects 7-12
design: one_at_a_time
scenario: open_lab
short: false
subjects: [7, 8, 9, 10, 11, 12]
seeds: [0]
conditions: [adaptive, baseline]
axes:
  walker_scale.direction_deadband_rad: [1.0, 0.5, 1.25]
  walker_scale.turn_time_constant_s: [1.0, 0.67, 1.33]
  drift_scale: [1.0, 0.5, 2.0]
