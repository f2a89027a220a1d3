# One leg of a Willow random patrol (docs/bringup.md, "The U-turns, one leg at a time"):
# --seed 6 goal 8: a 3.14 rad U-turn at (34.3, 3.2) south (0.75 m of room)
# start = the previous goal's pose (patrol_plan.goals[k-2]), goal = goal k; the person starts
# 1.2 m behind the start, standing. Map frame = the emulator's odom. Units m, rad.
name: willow_leg_south_office_b
description: Willow, U-turn at (34.3, 3.2) (seed 6 goal 8)
map: ../shared/data/maps/willow-full-0.05.yaml
map_wall_height_m: 2.0
start: {x_m: 34.33, y_m: 3.18, yaw_rad: -1.33}
goal: {x_m: 15.92, y_m: 7.68, yaw_rad: 1.94}
walls: []
boxes: []
pedestrians: []
reference_path_m:
  - [34.33, 3.18]
  - [15.92, 7.68]
