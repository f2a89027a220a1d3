# legs_tracker on our robot (urdf/adaptive_guide.urdf): front_laser (front-left corner) and
# rear_laser (rear-right corner), 0.28 m high, yawed 45 deg outwards; the guided person holds the
# handle ee_link, 0.80 m behind the base centre (DEFAULT_ARM_POSTURE), so their legs are expected
# 1.2 .. 1.6 m behind base_link, or beside the handle. Same code as config/legs_tracker_bag.yaml.
scan_topics: [/scan_front, /scan_rear]
base_frame: base_link
tf_timeout_s: 0.05
# passthrough in base_link (paper Sec. II-D): behind the base, +-65 deg around -x; the minimum
# range keeps the chassis (corners at 0.58 m from the centre) out
roi_min_range_m: 0.65
roi_max_range_m: 2.6
roi_min_angle_rad: 2.0
roi_max_angle_rad: 4.283
# DBSCAN
dbscan_eps_m: 0.08
dbscan_min_samples: 3
# leg-like clusters
leg_min_width_m: 0.02
leg_max_width_m: 0.35
leg_min_points: 3
leg_max_points: 80
# pi/4 x a leg's radius (~0.065 m): the centroid of its visible half is this much too near
leg_centre_offset_m: 0.05
merged_legs_min_width_m: 0.15
max_leg_separation_m: 0.6
# a pair of clusters this wide is preferred to a merged pair or a hidden leg
pair_min_width_m: 0.05
# coherent tracking (paper: 0.2 m)
coherence_threshold_m: 0.2
# the person holding the handle: 1.4 m behind the base centre (0.6 m behind the handle)
expected_person_x_m: -1.4
expected_person_y_m: 0.0
acquire_radius_m: 0.6
release_radius_m: 1.2
acquire_scans: 2
# the handle (ee_link, tf per scan): nominal 0.80 m behind the base centre
# (robot_description.HANDLE_DISTANCE_M); the expected place moves with it; a person within
# reach of it (pelvis to hand ~0.7 m) is searched for, locked again after lost, never let go
handle_frame: ee_link
handle_x_m: -0.80
handle_y_m: 0.0
handle_reach_m: 0.9
exclude_chassis_box: true     # the reach disc: outside the chassis box (+ margin), not a range circle
chassis_margin_m: 0.03
# the track is kept in odom (tf odom <- base_link at the scan's stamp): a turn does not sweep it
odom_frame: odom
# furniture: in the same 0.08 m odom cell (+- 1 cell) for 2 s while the base moved > 0.6 m
# (>= 0.3 m/s); remembered 30 s, as is the spot of a track let go as no person (gait, following)
static_window_s: 2.0
static_cell_m: 0.08
static_base_motion_m: 0.6
static_memory_s: 30.0
# gait: travelled > 0.8 m in odom over 2 s (0.4 m/s: walking, not dragged round a turn) with
# the inter-leg vector within 0.06 m over >= 20 two-leg scans: no walker
gait_window_s: 2.0
gait_min_travel_m: 0.8
gait_min_leg_motion_m: 0.06
gait_min_samples: 20
# following: the handle went > 0.5 m (more than an arm's swing) from where it is now within
# 4 s while the track stayed within 0.1 m of one odom place: not holding it (a table leg
# locked after a loss while the base creeps on below the static map's 0.3 m/s)
follow_window_s: 4.0
follow_min_handle_travel_m: 0.5
follow_max_track_motion_m: 0.1
lost_timeout_s: 1.0
coast_gate_growth_mps: 1.0
coast_velocity_decay: 0.5
# constant-velocity filter on Sigma_H
filter_accel_std_mps2: 2.0
filter_meas_std_m: 0.05
# one leg seen: the last offset's weight falls to 0 at this age (a quarter gait cycle)
one_leg_offset_age_s: 0.25
one_leg_meas_std_factor: 2.0
max_speed_mps: 3.0
