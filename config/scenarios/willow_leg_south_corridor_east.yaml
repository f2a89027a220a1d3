# One leg of a Willow random patrol (docs/bringup.md, "The U-turns, one leg at a time"):
# --seed 7 goal 11: a 3.10 rad U-turn in the south corridor's east part (0.76 m of room)
# start = the previous goal's pose (patrol_plan.goals[k-2]), goal = goal k; the person starts
# 1.2 m behind the start, standing. Map frame = the emulator's odom. Units m, rad.
name: willow_leg_south_corridor_east
description: Willow, U-turn in the south corridor, east (seed 7 goal 11)
map: ../shared/data/maps/willow-full-0.05.yaml
map_wall_height_m: 2.0
start: {x_m: 44.03, y_m: 6.32, yaw_rad: -2.81}
goal: {x_m: 50.38, y_m: 6.52, yaw_rad: -0.21}
walls: []
boxes: []
pedestrians: []
reference_path_m:
  - [44.03, 6.32]
  - [50.38, 6.52]
