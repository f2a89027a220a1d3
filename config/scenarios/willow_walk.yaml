# Willow Garage office floor (issue 13 item 2): the world is a real SLAM map, not walls and
# boxes. Its occupied cells become walls (merged boxes, 2 m high); unknown cells are empty.
# `map:` is relative to the repository root (../shared/ sits beside every checkout).
# Start, goal and the path are in the map's frame (= the emulator's odom): a 13 m walk east
# along the 2 m wide corridor at y = 17.5 m (about 1 m from each wall). Units m, rad.
name: willow_walk
description: Willow Garage floor from its SLAM map, 13 m east along the central corridor
map: ../shared/data/maps/willow-full-0.05.yaml
map_wall_height_m: 2.0
start: {x_m: 20.0, y_m: 17.5, yaw_rad: 0.0}
goal: {x_m: 33.0, y_m: 17.5, yaw_rad: 0.0}
walls: []
boxes: []
pedestrians: []
reference_path_m:
  - [20.0, 17.5]
  - [33.0, 17.5]
