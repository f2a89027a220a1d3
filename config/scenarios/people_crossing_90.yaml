# Moving people (issue 11), kind "crossing": a pedestrian crosses the robot's line at 90 deg at
# 1.2 m/s, once, reaching the line at x = 5.5 m (at ~11 s) when the robot is about 1.5 m short of it.
name: people_crossing_90
description: open hall, one pedestrian crossing at 90 deg, 1.2 m/s
start: {x_m: 0.0, y_m: 0.0, yaw_rad: 0.0}
goal: {x_m: 11.0, y_m: 0.0, yaw_rad: 0.0}
walls:
  - {x0_m: -3.0, y0_m: -4.0, x1_m: 14.0, y1_m: -4.0}
  - {x0_m: 14.0, y0_m: -4.0, x1_m: 14.0, y1_m: 4.0}
  - {x0_m: 14.0, y0_m: 4.0, x1_m: -3.0, y1_m: 4.0}
  - {x0_m: -3.0, y0_m: 4.0, x1_m: -3.0, y1_m: -4.0}
boxes: []
pedestrians:
  - {waypoints_m: [[5.5, -3.5], [5.5, 3.5]], speed_mps: 1.2, start_delay_s: 8.0, behaviour: oblivious}
reference_path_m: [[0.0, 0.0], [11.0, 0.0]]
