# A social pedestrian crosses the robot's straight path from right to left (and back) in the
# open 16 m x 8 m hall of crossing_pedestrian, timed to meet the robot driving at 0.5 m/s
# (it reaches y = 0 at about 8 s, when the base is at x = 4); an oblivious one walks along the
# far wall. For the emulator's social-force sim and ROS tests. Units m, s, rad.
name: social_crossing
description: open hall, a social pedestrian crossing the path at x = 4 m, an oblivious one along y = 3 m
start: {x_m: 0.0, y_m: 0.0, yaw_rad: 0.0}
goal: {x_m: 10.0, y_m: 0.0, yaw_rad: 0.0}
walls:
  - {x0_m: -3.0, y0_m: -4.0, x1_m: 13.0, y1_m: -4.0}
  - {x0_m: 13.0, y0_m: -4.0, x1_m: 13.0, y1_m: 4.0}
  - {x0_m: 13.0, y0_m: 4.0, x1_m: -3.0, y1_m: 4.0}
  - {x0_m: -3.0, y0_m: 4.0, x1_m: -3.0, y1_m: -4.0}
boxes: []
pedestrians:
  - waypoints_m: [[4.0, -3.0], [4.0, 3.0]]
    behaviour: social
    speed_mps: 1.1
    loop: true
    start_delay_s: 5.3
    wait_s: [1.0, 1.0]
    body_radius_m: 0.22
  - waypoints_m: [[-1.0, 3.2], [11.0, 3.2]]
    behaviour: oblivious
    speed_mps: 0.9
    loop: true
reference_path_m:
  - [0.0, 0.0]
  - [10.0, 0.0]
