# One leg of a Willow random patrol (docs/bringup.md, "The U-turns, one leg at a time"):
# --seed 6 goal 14: a 3.14 rad U-turn at (36.6, 20.4), north of the central corridor (0.95 m of room)
# start = the previous goal's pose (patrol_plan.goals[k-2]), goal = goal k; the person starts
# 1.2 m behind the start, standing. Map frame = the emulator's odom. Units m, rad.
name: willow_leg_hall_north_door
description: Willow, U-turn at (36.6, 20.4) (seed 6 goal 14)
map: ../shared/data/maps/willow-full-0.05.yaml
map_wall_height_m: 2.0
start: {x_m: 36.62, y_m: 20.42, yaw_rad: 1.87}
goal: {x_m: 38.93, y_m: 15.68, yaw_rad: -1.78}
walls: []
boxes: []
pedestrians: []
reference_path_m:
  - [36.62, 20.42]
  - [38.93, 15.68]
