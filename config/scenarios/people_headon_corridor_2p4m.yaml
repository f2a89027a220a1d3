# Moving people (issue 11), kind "head-on" in the narrowest corridor of the library (2.4 m): a
# pedestrian walks toward the robot at 1.0 m/s, 0.35 m off the centre line. Units m, rad, s.
name: people_headon_corridor_2p4m
description: 2.4 m corridor, one pedestrian head-on, 0.35 m off the centre, 1.0 m/s
start: {x_m: 0.0, y_m: 0.0, yaw_rad: 0.0}
goal: {x_m: 12.0, y_m: 0.0, yaw_rad: 0.0}
walls:
  - {x0_m: -3.0, y0_m: -1.2, x1_m: 15.0, y1_m: -1.2}
  - {x0_m: 15.0, y0_m: -1.2, x1_m: 15.0, y1_m: 1.2}
  - {x0_m: 15.0, y0_m: 1.2, x1_m: -3.0, y1_m: 1.2}
  - {x0_m: -3.0, y0_m: 1.2, x1_m: -3.0, y1_m: -1.2}
boxes: []
pedestrians:
  - {waypoints_m: [[14.0, 0.35], [-2.5, 0.35]], speed_mps: 1.0, behaviour: oblivious}
reference_path_m: [[0.0, 0.0], [12.0, 0.0]]
