# One leg of a Willow random patrol (docs/bringup.md, "The U-turns, one leg at a time"):
# --seed 2 goal 14: a 3.10 rad U-turn at the north corridor's west end (10.1, 39.6) (1.00 m of room)
# start = the previous goal's pose (patrol_plan.goals[k-2]), goal = goal k; the person starts
# 1.2 m behind the start, standing. Map frame = the emulator's odom. Units m, rad.
name: willow_leg_north_west_end_b
description: Willow, U-turn at the north corridor's west end (seed 2 goal 14)
map: ../shared/data/maps/willow-full-0.05.yaml
map_wall_height_m: 2.0
start: {x_m: 10.12, y_m: 39.58, yaw_rad: -3.06}
goal: {x_m: 27.98, y_m: 31.28, yaw_rad: -1.37}
walls: []
boxes: []
pedestrians: []
reference_path_m:
  - [10.12, 39.58]
  - [27.98, 31.28]
