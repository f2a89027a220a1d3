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
# coherent tracking (paper: 0.2 m)
coherence_threshold_m: 0.2
# the person holding the handle: 1.4 m behind the base centre (0.6 m behind the handle)
expected_person_x_m: -1.4
expected_person_y_m: 0.0
acquire_radius_m: 0.6
release_radius_m: 1.2
acquire_scans: 2
lost_timeout_s: 1.0
coast_gate_growth_mps: 1.0
coast_velocity_decay: 0.5
# constant-velocity filter on Sigma_H
filter_accel_std_mps2: 2.0
filter_meas_std_m: 0.05
one_leg_meas_std_factor: 2.0
max_speed_mps: 3.0
