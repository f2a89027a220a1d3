# One leg of a Willow random patrol (docs/bringup.md, "The U-turns, one leg at a time"):
# --seed 2 goal 7: a 3.14 rad U-turn in the south office's 1.5 m passage (0.76 m of room)
# start = the previous goal's pose (patrol_plan.goals[k-2]), goal = goal k; the person starts
# 1.2 m behind the start, standing. Map frame = the emulator's odom. Units m, rad.
name: willow_leg_south_office
description: Willow, U-turn in the south office passage (seed 2 goal 7)
map: ../shared/data/maps/willow-full-0.05.yaml
map_wall_height_m: 2.0
start: {x_m: 14.12, y_m: 5.98, yaw_rad: -3.14}
goal: {x_m: 27.33, y_m: 17.92, yaw_rad: 0.33}
walls: []
boxes: []
pedestrians: []
reference_path_m:
  - [14.12, 5.98]
  - [27.33, 17.92]
