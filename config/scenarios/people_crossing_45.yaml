# Moving people (issue 11), kind "crossing": two pedestrians cross the robot's line at 45 deg,
# one from ahead-right at 1.5 m/s, one later from behind-left at 0.8 m/s.
name: people_crossing_45
description: open hall, pedestrians crossing at 45 deg, 1.5 and 0.8 m/s
start: {x_m: 0.0, y_m: 0.0, yaw_rad: 0.0}
goal: {x_m: 12.0, y_m: 0.0, yaw_rad: 0.0}
walls:
  - {x0_m: -3.0, y0_m: -4.0, x1_m: 15.0, y1_m: -4.0}
  - {x0_m: 15.0, y0_m: -4.0, x1_m: 15.0, y1_m: 4.0}
  - {x0_m: 15.0, y0_m: 4.0, x1_m: -3.0, y1_m: 4.0}
  - {x0_m: -3.0, y0_m: 4.0, x1_m: -3.0, y1_m: -4.0}
boxes: []
pedestrians:
  - {waypoints_m: [[8.0, -3.5], [1.0, 3.5]], speed_mps: 1.5, start_delay_s: 4.7, behaviour: oblivious}
  - {waypoints_m: [[4.5, 3.5], [11.5, -3.5]], speed_mps: 0.8, start_delay_s: 10.0, behaviour: oblivious}
reference_path_m: [[0.0, 0.0], [12.0, 0.0]]
