# Moving people (issue 11), kind "a pedestrian who stops": in a 3 m corridor a pedestrian walks
# toward the robot, stops at x = 7 m, 0.3 m off the centre, for 120 s (past the robot's timeout),
# then walks on. The robot must not wait for him: after the patience time he is an obstacle.
name: people_stopping_corridor
description: 3 m corridor, a pedestrian stops in the way for 120 s
start: {x_m: 0.0, y_m: 0.0, yaw_rad: 0.0}
goal: {x_m: 13.0, y_m: 0.0, yaw_rad: 0.0}
walls:
  - {x0_m: -3.0, y0_m: -1.5, x1_m: 16.0, y1_m: -1.5}
  - {x0_m: 16.0, y0_m: -1.5, x1_m: 16.0, y1_m: 1.5}
  - {x0_m: 16.0, y0_m: 1.5, x1_m: -3.0, y1_m: 1.5}
  - {x0_m: -3.0, y0_m: 1.5, x1_m: -3.0, y1_m: -1.5}
boxes: []
pedestrians:
  - {waypoints_m: [[11.0, 0.3], [7.0, 0.3], [-2.5, 0.3]], wait_s: [0.0, 120.0, 0.0], speed_mps: 1.0, behaviour: oblivious}
reference_path_m: [[0.0, 0.0], [13.0, 0.0]]
