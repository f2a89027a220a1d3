# Moving people (issue 11), kind "overtaking": a pedestrian comes from behind at 1.3 m/s in a
# 3 m corridor, 0.75 m left of the robot's line, and passes the guided person and the robot.
name: people_overtaking
description: 3 m corridor, a pedestrian overtakes from behind at 1.3 m/s
start: {x_m: 0.0, y_m: 0.0, yaw_rad: 0.0}
goal: {x_m: 12.0, y_m: 0.0, yaw_rad: 0.0}
walls:
  - {x0_m: -7.0, y0_m: -1.5, x1_m: 17.0, y1_m: -1.5}
  - {x0_m: 17.0, y0_m: -1.5, x1_m: 17.0, y1_m: 1.5}
  - {x0_m: 17.0, y0_m: 1.5, x1_m: -7.0, y1_m: 1.5}
  - {x0_m: -7.0, y0_m: 1.5, x1_m: -7.0, y1_m: -1.5}
boxes: []
pedestrians:
  - {waypoints_m: [[-6.5, 0.75], [16.5, 0.75]], speed_mps: 1.3, behaviour: oblivious}
reference_path_m: [[0.0, 0.0], [12.0, 0.0]]
