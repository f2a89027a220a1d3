# Moving people (issue 11), kind "doorway": a wall across the room at x = 6 m with a 1.2 m
# doorway; a pedestrian comes through it toward the robot (at the door ~10 s after the start),
# then turns to the robot's left. Base and pedestrian cannot both be in the doorway.
name: people_doorway
description: room split by a wall with a 1.2 m doorway, a pedestrian comes through it
start: {x_m: 0.0, y_m: 0.0, yaw_rad: 0.0}
goal: {x_m: 11.0, y_m: 0.0, yaw_rad: 0.0}
walls:
  - {x0_m: -3.0, y0_m: -3.0, x1_m: 14.0, y1_m: -3.0}
  - {x0_m: 14.0, y0_m: -3.0, x1_m: 14.0, y1_m: 3.0}
  - {x0_m: 14.0, y0_m: 3.0, x1_m: -3.0, y1_m: 3.0}
  - {x0_m: -3.0, y0_m: 3.0, x1_m: -3.0, y1_m: -3.0}
  - {x0_m: 6.0, y0_m: -3.0, x1_m: 6.0, y1_m: -0.6}
  - {x0_m: 6.0, y0_m: 0.6, x1_m: 6.0, y1_m: 3.0}
boxes: []
pedestrians:
  - {waypoints_m: [[9.5, 1.8], [6.8, 0.0], [5.2, 0.0], [3.5, 1.6], [0.0, 2.4]], speed_mps: 1.0, start_delay_s: 6.0, behaviour: oblivious}
reference_path_m: [[0.0, 0.0], [11.0, 0.0]]
