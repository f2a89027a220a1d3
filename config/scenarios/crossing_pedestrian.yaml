# A pedestrian crosses the robot's straight path from right to left (and back) in an open
# 16 m x 8 m hall. Units m, rad.
name: crossing_pedestrian
description: open hall, one pedestrian crossing the path at x = 5 m
start: {x_m: 0.0, y_m: 0.0, yaw_rad: 0.0}
goal: {x_m: 10.0, y_m: 0.0, yaw_rad: 0.0}
walls:
  - {x0_m: -3.0, y0_m: -4.0, x1_m: 13.0, y1_m: -4.0}
  - {x0_m: 13.0, y0_m: -4.0, x1_m: 13.0, y1_m: 4.0}
  - {x0_m: 13.0, y0_m: 4.0, x1_m: -3.0, y1_m: 4.0}
  - {x0_m: -3.0, y0_m: 4.0, x1_m: -3.0, y1_m: -4.0}
boxes: []
pedestrians:
  - waypoints_m: [[5.0, -3.0], [5.0, 3.0]]
    speed_mps: 1.1
    loop: true
    start_delay_s: 2.0
    leg_radius_m: 0.055
    leg_separation_m: 0.2
reference_path_m:
  - [0.0, 0.0]
  - [10.0, 0.0]
