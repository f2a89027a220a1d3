# map_publisher: map_server-format map -> latched /map (nav_msgs/OccupancyGrid).
map_file: corridor_two_turns   # a YAML path, or a name under config/maps/ (generated from the
                               # emulator's scenario geometry: corridor_two_turns,
                               # crossing_pedestrian, open_lab)
frame_id: map
