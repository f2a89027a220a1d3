# Proof of concept (paper Sec. III-C): a 2.4 m wide corridor with two sharp 90 deg turns
# (east 8 m, north 6 m, east 7 m) and boxes narrowing it. Units m, rad.
name: corridor_two_turns
description: corridor with two 90 deg turns and obstacles
start: {x_m: 0.0, y_m: 0.0, yaw_rad: 0.0}
goal: {x_m: 14.0, y_m: 6.0, yaw_rad: 0.0}
walls:
  # south wall of leg 1 and east wall of leg 2
  - {x0_m: -2.5, y0_m: -1.2, x1_m: 9.2, y1_m: -1.2}
  - {x0_m: 9.2, y0_m: -1.2, x1_m: 9.2, y1_m: 4.8}
  # north wall of leg 1 and west wall of leg 2
  - {x0_m: -2.5, y0_m: 1.2, x1_m: 6.8, y1_m: 1.2}
  - {x0_m: 6.8, y0_m: 1.2, x1_m: 6.8, y1_m: 7.2}
  # leg 3 (east from the top of leg 2)
  - {x0_m: 6.8, y0_m: 7.2, x1_m: 16.0, y1_m: 7.2}
  - {x0_m: 9.2, y0_m: 4.8, x1_m: 16.0, y1_m: 4.8}
  # closing walls at both ends
  - {x0_m: -2.5, y0_m: -1.2, x1_m: -2.5, y1_m: 1.2}
  - {x0_m: 16.0, y0_m: 4.8, x1_m: 16.0, y1_m: 7.2}
boxes:
  - {x_m: 4.0, y_m: 0.85, size_x_m: 0.6, size_y_m: 0.5, height_m: 0.9}
  - {x_m: 8.75, y_m: 2.8, size_x_m: 0.6, size_y_m: 0.6, height_m: 1.0}
  - {x_m: 12.0, y_m: 5.15, size_x_m: 0.8, size_y_m: 0.5, height_m: 0.8}
pedestrians: []
reference_path_m:
  - [0.0, 0.0]
  - [8.0, 0.0]
  - [8.0, 6.0]
  - [14.0, 6.0]
