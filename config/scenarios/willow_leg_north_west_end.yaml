# One leg of a Willow random patrol (docs/bringup.md, "The U-turns, one leg at a time"):
# --seed 5 goal 17: a 3.09 rad U-turn at the north corridor's west end (0.67 m of room)
# start = the previous goal's pose (patrol_plan.goals[k-2]), goal = goal k; the person starts
# 1.2 m behind the start, standing. Map frame = the emulator's odom. Units m, rad.
name: willow_leg_north_west_end
description: Willow, U-turn at the north corridor's west end (seed 5 goal 17)
map: ../shared/data/maps/willow-full-0.05.yaml
map_wall_height_m: 2.0
start: {x_m: 10.28, y_m: 39.22, yaw_rad: -2.77}
goal: {x_m: 17.42, y_m: 39.83, yaw_rad: 0.04}
walls: []
boxes: []
pedestrians: []
reference_path_m:
  - [10.28, 39.22]
  - [17.42, 39.83]
