# One leg of a Willow random patrol (docs/bringup.md, "The U-turns, one leg at a time"):
# --seed 4 goal 5: a 3.10 rad U-turn at (45.6, 7.6) with 1.41 m of room
# start = the previous goal's pose (patrol_plan.goals[k-2]), goal = goal k; the person starts
# 1.2 m behind the start, standing. Map frame = the emulator's odom. Units m, rad.
name: willow_leg_hall_east_b
description: Willow, U-turn at (45.6, 7.6) (seed 4 goal 5)
map: ../shared/data/maps/willow-full-0.05.yaml
map_wall_height_m: 2.0
start: {x_m: 45.62, y_m: 7.58, yaw_rad: 3.1}
goal: {x_m: 50.88, y_m: 9.88, yaw_rad: 1.61}
walls: []
boxes: []
pedestrians: []
reference_path_m:
  - [45.62, 7.58]
  - [50.88, 9.88]
