# Named places of the Willow Garage office floor (../shared/data/maps/willow-full-0.05.yaml),
# found by adaptive_guide.navigation.places.load_places(map_yaml) as <map stem>.places.yaml
# (beside the map first, then config/maps/). Map frame: x_m, y_m [m], yaw_rad [rad] = the
# heading the guided system faces on arrival (the person stands D2 + D3 = 1.2 m behind).
# Each is checked at load: known free space, outside the planner's inscribed radius, every part
# of the guided system >= 0.10 m from occupied and unknown cells, reachable from the first.
corridor_east_north_end: {x_m: 47.25, y_m: 44.0, yaw_rad: 1.5708}    # the long N-S corridor, north end
corridor_east_south_end: {x_m: 48.5, y_m: 10.5, yaw_rad: -1.5708}    # the same corridor, south end
corridor_south_middle: {x_m: 28.0, y_m: 17.5, yaw_rad: 3.1416}       # E-W corridor along y = 18
corridor_north_west_end: {x_m: 11.0, y_m: 39.75, yaw_rad: 0.0}       # E-W corridor along y = 40, west end
open_area_south_west: {x_m: 6.0, y_m: 11.5, yaw_rad: 0.0}            # the open (kitchen-like) area, south-west
hall_east: {x_m: 43.75, y_m: 17.25, yaw_rad: -0.7854}                # the open hall east of the courtyard
lab_west: {x_m: 14.5, y_m: 27.5, yaw_rad: -0.7854}                   # the lab room west of the courtyard
meeting_room: {x_m: 30.0, y_m: 35.25, yaw_rad: -1.5708}              # the room north of the courtyard
office_north_west: {x_m: 17.0, y_m: 43.0, yaw_rad: 2.3562}           # an office on the north side
office_south_west: {x_m: 19.0, y_m: 2.75, yaw_rad: -1.5708}          # an office on the south side
