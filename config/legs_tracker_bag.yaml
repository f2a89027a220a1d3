# legs_tracker on the real bag (../shared/data/legs/, Leigh et al. ICRA 2015): one laser
# (/scan_base2, frame base_laser_link) looking AHEAD at the followed person; the base frame is
# the laser frame itself (identity transform). Same code as config/legs_tracker.yaml.
scan_topics: [/scan_base2]
base_frame: base_laser_link
tf_timeout_s: 0.05
# passthrough in the base frame (paper Sec. II-D)
roi_min_range_m: 0.3
roi_max_range_m: 4.0
roi_min_angle_rad: -0.9
roi_max_angle_rad: 1.2
# DBSCAN
dbscan_eps_m: 0.08
dbscan_min_samples: 3
# leg-like clusters
leg_min_width_m: 0.02
leg_max_width_m: 0.35
leg_min_points: 3
leg_max_points: 80
leg_centre_offset_m: 0.05
merged_legs_min_width_m: 0.15
max_leg_separation_m: 0.6
# a pair of clusters this wide is preferred to a merged pair or a hidden leg
pair_min_width_m: 0.05
# coherent tracking (paper: 0.2 m)
coherence_threshold_m: 0.2
# the followed person walks ahead of the robot, 1.1 .. 2.7 m away
expected_person_x_m: 1.5
expected_person_y_m: 0.0
acquire_radius_m: 1.0
release_radius_m: 3.0
acquire_scans: 2
lost_timeout_s: 1.0
# constant-velocity filter on Sigma_H
filter_accel_std_mps2: 2.0
filter_meas_std_m: 0.05
# one leg seen: the last offset's weight falls to 0 at this age (a quarter gait cycle)
one_leg_offset_age_s: 0.25
one_leg_meas_std_factor: 2.0
max_speed_mps: 3.0
coast_gate_growth_mps: 1.0
coast_velocity_decay: 0.5
# issue 12: the bag has no odometry and nobody holds a handle (the person walks ahead): no
# handle disc, the track stays in the laser frame, the furniture and gait rules (which need
# odometry) are off; their values below are those of our robot, unused here
handle_frame: ""
handle_x_m: 1.1
handle_y_m: 0.0
handle_reach_m: 0.0
exclude_chassis_box: false     # the reach disc: outside the chassis box (+ margin), not a range circle
chassis_margin_m: 0.03
odom_frame: ""
static_window_s: 2.0
static_cell_m: 0.08
static_base_motion_m: 0.6
static_memory_s: 30.0
gait_window_s: 2.0
gait_min_travel_m: 0.8
gait_min_leg_motion_m: 0.06
gait_min_samples: 20
follow_window_s: 4.0
follow_min_handle_travel_m: 0.5
follow_max_track_motion_m: 0.1
