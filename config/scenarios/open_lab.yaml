# Open lab (validation study, paper Sec. III-B): a 14 m x 8 m room without obstacles and a
# predefined base trajectory (straight, a gentle left curve, straight). Units m, rad.
name: open_lab
description: validation study room, predefined trajectory, no obstacles
start: {x_m: 0.0, y_m: 0.0, yaw_rad: 0.0}
goal: {x_m: 10.0, y_m: 2.0, yaw_rad: 0.0}
walls:
  - {x0_m: -3.0, y0_m: -3.0, x1_m: 11.0, y1_m: -3.0}
  - {x0_m: 11.0, y0_m: -3.0, x1_m: 11.0, y1_m: 5.0}
  - {x0_m: 11.0, y0_m: 5.0, x1_m: -3.0, y1_m: 5.0}
  - {x0_m: -3.0, y0_m: 5.0, x1_m: -3.0, y1_m: -3.0}
boxes: []
pedestrians: []
reference_path_m:
  - [0.0, 0.0]
  - [3.0, 0.0]
  - [4.5, 0.3]
  - [6.0, 1.2]
  - [7.5, 2.0]
  - [10.0, 2.0]
