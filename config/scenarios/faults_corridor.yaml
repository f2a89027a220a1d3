# The corridor of the demo (corridor_two_turns: two 90 deg turns and boxes) with one fault of
# each kind on the way, for the safety supervisor (issue 12). Fault events (docs/emulator.md
# "Fault events"): at_s counts sim seconds from the first goal the emulator hears (the walk's
# start), after_m the base's path length; the bringup records each start and end in
# report.json ("events"). A guided walk of this corridor takes ~48 s without faults.
name: faults_corridor
description: corridor with two 90 deg turns, obstacles and one fault of each kind
start: {x_m: 0.0, y_m: 0.0, yaw_rad: 0.0}
goal: {x_m: 14.0, y_m: 6.0, yaw_rad: 0.0}
walls:
  - {x0_m: -2.5, y0_m: -1.2, x1_m: 9.2, y1_m: -1.2}
  - {x0_m: 9.2, y0_m: -1.2, x1_m: 9.2, y1_m: 4.8}
  - {x0_m: -2.5, y0_m: 1.2, x1_m: 6.8, y1_m: 1.2}
  - {x0_m: 6.8, y0_m: 1.2, x1_m: 6.8, y1_m: 7.2}
  - {x0_m: 6.8, y0_m: 7.2, x1_m: 16.0, y1_m: 7.2}
  - {x0_m: 9.2, y0_m: 4.8, x1_m: 16.0, y1_m: 4.8}
  - {x0_m: -2.5, y0_m: -1.2, x1_m: -2.5, y1_m: 1.2}
  - {x0_m: 16.0, y0_m: 4.8, x1_m: 16.0, y1_m: 7.2}
boxes:
  - {x_m: 4.0, y_m: 0.85, size_x_m: 0.6, size_y_m: 0.5, height_m: 0.9}
  - {x_m: 8.75, y_m: 2.8, size_x_m: 0.6, size_y_m: 0.6, height_m: 1.0}
  - {x_m: 12.0, y_m: 5.15, size_x_m: 0.8, size_y_m: 0.5, height_m: 0.8}
pedestrians: []
reference_path_m:
  - [0.0, 0.0]
  - [8.0, 0.0]
  - [8.0, 6.0]
  - [14.0, 6.0]
events:
  # sensors, on the first leg (by travel, so the base is moving whatever the start-up took)
  - {kind: laser_dropout, after_m: 1.5, topic: /scan_front, duration_s: 1.5}
  - {kind: odom_freeze, after_m: 3.0, duration_s: 1.0}
  - {kind: e_stop, after_m: 4.5, duration_s: 2.0}
  # the person: lets go and stands, then reaches for the handle again
  - {kind: let_go, at_s: 20.0}
  - {kind: regrasp, at_s: 24.0}
  # stops walking while holding (the pull grows), then goes on
  - {kind: stop_walking, at_s: 30.0}
  - {kind: resume_walking, at_s: 33.0}
  # a side step to the left while holding, and back
  - {kind: step_aside, at_s: 38.0, distance_m: 0.25}
  - {kind: step_aside, at_s: 41.0, distance_m: -0.25}
