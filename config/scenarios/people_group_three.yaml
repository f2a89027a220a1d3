# Moving people (issue 11), kind "group": three pedestrians side by side (0.6 m apart) walk
# toward the robot at 1.0 m/s in a 4 m hall, leaving room on the robot's right.
name: people_group_three
description: 4 m hall, a group of three side by side head-on, 1.0 m/s
start: {x_m: 0.0, y_m: 0.0, yaw_rad: 0.0}
goal: {x_m: 12.0, y_m: 0.0, yaw_rad: 0.0}
walls:
  - {x0_m: -3.0, y0_m: -2.0, x1_m: 15.0, y1_m: -2.0}
  - {x0_m: 15.0, y0_m: -2.0, x1_m: 15.0, y1_m: 2.0}
  - {x0_m: 15.0, y0_m: 2.0, x1_m: -3.0, y1_m: 2.0}
  - {x0_m: -3.0, y0_m: 2.0, x1_m: -3.0, y1_m: -2.0}
boxes: []
pedestrians:
  - {waypoints_m: [[14.0, 0.2], [-2.5, 0.2]], speed_mps: 1.0, behaviour: oblivious}
  - {waypoints_m: [[14.0, 0.8], [-2.5, 0.8]], speed_mps: 1.0, behaviour: oblivious}
  - {waypoints_m: [[14.0, 1.4], [-2.5, 1.4]], speed_mps: 1.0, behaviour: oblivious}
reference_path_m: [[0.0, 0.0], [12.0, 0.0]]
