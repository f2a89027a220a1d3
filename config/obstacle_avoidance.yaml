# obstacle_avoidance (paper Sec. II-E): move_base-like costmap + global planner + TEB local
# planner; its X_B_targets feed the human guidance (Algorithm 1). SI units in key names.
# adaptive_guide.navigation.planner.NavigationParams; docs/obstacle_avoidance.md.
odom_frame: odom
base_frame: base_link
targets_frame: odom              # X_B_targets frame (the human guidance works in odom)
use_map: true                    # a /map, when one arrives, is the static layer and global frame
map_wait_s: 10.0                 # no /map by then: a lasers-only costmap window in odom
map_equals_odom_fallback: true   # no tf map -> odom (no localisation): map = odom (emulator)
tf_timeout_s: 0.05               # per tf lookup (at the scan's stamp, then the latest)
tf_cache_s: 10.0                 # the node's tf buffer length
scan_topics: [/scan_front, /scan_rear]
controller_frequency_hz: 10.0    # local planner (TEB) and status rate
planner_frequency_hz: 1.0        # global replanning rate (0: only on a new goal / blocked path)
planner_patience_s: 3.0          # no valid path for this long: ABORTED, but first, once per
clear_marks_recovery: true       # goal, the laser marks cleared and another patience (move_base)
costmap_publish_frequency_hz: 1.0
xy_goal_tolerance_m: 0.2
yaw_goal_tolerance_rad: 3.141592653589793   # pi: the goal's yaw is not required
path_spacing_m: 0.05             # global path resampling / footprint check spacing
heading_lookahead_m: 0.3         # path heading = chord over +-0.3 m
heading_blend_m: 1.0             # ... turned from the robot's own yaw over the first 1 m
blocked_check_distance_m: 4.0    # footprint-check this much of the path ahead every cycle
max_repairs: 4                   # replans around colliding footprint poses
repair_radius_m: 0.1
escape_zone_m: 0.3               # within this of the robot a colliding pose counts only if
escape_tolerance_m: 0.02         # deeper in than the robot is now (+ this): it can leave a wall
escape_max_m: 1.0                # ... and, if it is in collision itself, on its way out this far
footprint_clearing: true         # cells under the bare base are no obstacle while it is on them
person_filter_radius_m: 0.7      # laser points this close to the handle or the person (on the
                                 # base's past path at D2, D2 + D3) = the guided person
human_filter_radius_m: 0.5       # laser points this close to /human_pose (Σ_H) = the person
human_pose_timeout_s: 0.5
scan_timeout_s: 0.5
people_patience_s: 3.0           # a person standing still this long: a static obstacle
people_path_cost: 150            # moving people's predicted corridors in the global plan (0: off):
people_path_horizon_s: 8.0       # the discs a person sweeps over 8 s, widened by the base's
people_path_margin_m: 0.2        # inscribed radius + 0.2 m, cost >= 150 (never lethal), for
people_path_range_m: 12.0        # people within 12 m: the global path steps aside early enough
                                 # for the person 1.2 m behind to follow (4 s: too late, s05)
people_path_lateral_m: 2.0       # only people walking toward the robot on a line within 2 m of
                                 # it (head-on, overtaking); crossers are the band's business
yield_clearance_m: 0.1           # hold ("hold: yielding to person <id>") when the band's people
yield_resume_margin_m: 0.1       # clearance < 0.1 m within yield_horizon_s; go on above 0.2 m
yield_horizon_s: 4.0
yield_after_s: 0.3               # ... violated this long (the band gets a few cycles to sidestep)
footprint:                       # the guided system (footprint.py): base + arm + person
  base_length_m: 0.978           # robot_description
  base_width_m: 0.615
  padding_m: 0.03
  arm_mount_x_m: -0.2            # arm_link0 in base_link (URDF; test_shared_constants.py)
  arm_radius_m: 0.06
  handle_distance_m: 0.8         # D2 (config/human_guidance.yaml ee_distance_d2_m)
  person_distance_m: 0.4         # D3 (human_distance_d3_m)
  person_radius_m: 0.25
costmap:
  resolution_m: 0.05             # map-less window only (a /map keeps its own)
  size_x_m: 20.0                 # the map-less window at the start, centred on the robot
  size_y_m: 20.0
  window_margin_m: 8.0           # without a map the window grows (or rolls) to keep the robot
  window_grow_step_m: 5.0        # and the goal 8 m inside it; a side moves 8 + 5 m out
  window_max_cells: 4000000      # memory bound (100 m x 100 m at 5 cm, ~160 MB with the A*);
                                 # a goal whose window would need more is rejected
  lethal_threshold: 65
  track_unknown_space: true
  obstacle_range_m: 6.0
  raytrace_range_m: 8.0
  obstacle_persistence_s: 5.0    # marks not seen again for this long expire
  inflation_radius_m: 1.0
  cost_scaling_factor: 3.0
global_planner:
  neutral_cost: 1.0
  cost_factor: 3.0
  allow_unknown: true
  unknown_cost: 2.0
local_planner:                   # teb.py (TEB parameter names)
  horizon_m: 3.0
  dt_ref_s: 0.3
  dt_hysteresis_s: 0.1
  min_samples: 3
  max_samples: 40
  max_vel_x_mps: 0.5             # a guided walk
  max_vel_x_backwards_mps: 0.1
  max_vel_y_mps: 0.3
  max_vel_theta_rps: 0.8
  acc_lim_x_mps2: 0.5
  acc_lim_y_mps2: 0.5
  acc_lim_theta_rps2: 1.0
  min_obstacle_dist_m: 0.25      # base circles to static obstacles (the guidance cuts the
                                 # band's corners: it chases a target D1 = 1 m ahead)
  dynamic_obstacle_dist_m: 0.3   # base circles / person to moving obstacles
  dynamic_obstacle_range_m: 5.0
  max_dynamic_obstacles: 4
  include_dynamic_obstacles: true
  penalty_epsilon: 0.05
  weight_max_vel: 10.0
  weight_acc_lim: 1.0
  weight_optimaltime: 1.0
  weight_lateral: 5.0
  weight_shortest_path: 0.1
  weight_viapoint: 2.0           # attraction to the (centred) global path
  weight_obstacle: 1000.0
  weight_dynamic_obstacle: 1000.0
  no_outer_iterations: 2
  no_inner_iterations: 4
  n_base_circles: 3
  solver: lm
people:                          # people.py: legs -> people -> constant-velocity Kalman filters
  dbscan_eps_m: 0.12             # DBSCAN of the candidate points (legs/clustering.py)
  dbscan_min_samples: 2
  leg_min_points: 2              # 0.5 deg beams: a leg 6 m away gives 2 points
  leg_max_points: 80
  leg_max_width_m: 0.45          # wider clusters are structure (stay costmap obstacles)
  merged_legs_min_width_m: 0.15  # a cluster this wide holds both legs
  leg_centre_offset_m: 0.04      # the laser sees a leg's near half
  person_radius_m: 0.6           # two legs this close are one person (legs tracker's 0.6)
  body_radius_m: 0.25            # the predicted person's disc
  gate_m: 0.5                    # leg to a person's predicted position
  confirm_hits: 8                # scans before a person is listed (25 Hz a laser: ~0.3 s)
  max_age_s: 0.6                 # dropped this long after the last measurement
  accel_std_mps2: 0.5            # Kalman filter: white-acceleration process noise
  meas_std_m: 0.05
  one_leg_meas_std_factor: 2.0
  max_speed_mps: 2.5
  static_speed_mps: 0.15         # slower for people_patience_s (or never moved): static (marked)
  moving_speed_mps: 0.3          # faster: moving again (not marked, predicted)
  n_sigma: 1.0                   # predicted disc: body_radius_m + n_sigma sigma(t)
  prediction_horizon_s: 1.0      # sigma(t) linear: the chord of the filter's propagation
  sigma_max_m: 0.15              # sigma(t) capped (0.3: the sim pedestrian passed the held base at 0.14 m)
guard:                           # ttc_guard.py: time-to-collision guard (the last line)
  enabled: true
  ttc_threshold_s: 1.5           # stop below this time to collision [s]
  release_margin_s: 0.5          # release only when TTC > threshold + margin ...
  release_time_s: 1.0            # ... for this long [s]
  horizon_s: 4.0                 # collisions later than this are ignored [s]
  clearance_margin_m: 0.05       # added to every pair of radii [m]
  base_circles: 3                # discs covering the base rectangle
  brake_decel_mps2: 1.0          # the stop prediction: braking at base_admittance's max accel.
  pass_margin_m: 0.1             # the pass prediction: bodies (no uncertainty) + this margin;
                                 # a stop that leaves a part in a person's path is not taken
                                 # when going on passes them
  passive_ttc_s: 3.0             # stop at once when a crosser would walk into the stopped system
  passive_min_angle_rad: 1.0     # within 3 s and going on collides too (crossing: >= 57 deg)
