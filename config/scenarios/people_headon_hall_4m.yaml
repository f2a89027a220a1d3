# Moving people (issue 11), kind "head-on": a pedestrian walks toward the robot along a 4 m wide
# hall at 0.9 m/s, 0.2 m off the robot's line (they meet near x = 4.7 m). Pedestrian times count
# from the goal (the walk's start). The sweep (scripts/people_sweep) runs it with oblivious and
# with social pedestrians. Units m, rad, s.
name: people_headon_hall_4m
description: 4 m hall, one pedestrian head-on, 0.2 m off the line, 0.9 m/s
start: {x_m: 0.0, y_m: 0.0, yaw_rad: 0.0}
goal: {x_m: 12.0, y_m: 0.0, yaw_rad: 0.0}
walls:
  - {x0_m: -3.0, y0_m: -2.0, x1_m: 15.0, y1_m: -2.0}
  - {x0_m: 15.0, y0_m: -2.0, x1_m: 15.0, y1_m: 2.0}
  - {x0_m: 15.0, y0_m: 2.0, x1_m: -3.0, y1_m: 2.0}
  - {x0_m: -3.0, y0_m: 2.0, x1_m: -3.0, y1_m: -2.0}
boxes: []
pedestrians:
  - {waypoints_m: [[14.0, 0.2], [-2.5, 0.2]], speed_mps: 0.9, behaviour: oblivious}
reference_path_m: [[0.0, 0.0], [12.0, 0.0]]
