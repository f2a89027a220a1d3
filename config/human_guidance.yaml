# Human guidance planner (paper Sec. II-G, Algorithm 1). Distances in m; poses in odom.
lookahead_d1_m: 1.0          # D1: X_B_target = first target >= D1 from X_B (lines 1-6)
ee_distance_d2_m: 0.80       # D2: base_link -> ee_link in the default posture (0.804 m, lines 7-13)
human_distance_d3_m: 0.40    # D3: hand -> centre of the person's legs (lines 16-22)
hand_height_m: 0.94          # z of X_EE_des: ee_link height in the default posture (line 10)
laser_height_m: 0.28         # z of X_H_des: the 2D lasers (line 19)
history_length_m: 3.0        # arc length kept per history (> D2, D3; memory stays bounded)
history_spacing_m: 0.02      # new history sample every 2 cm of motion
max_y_shift_m: 0.40          # bound of the lateral shift y_A_adaptive (lines 14-15)
handle_quaternion_in_base_xyzw: [0.3825, 0.9240, 0.0, 0.0]  # ee_link in base_link, default posture
rate_hz: 50.0
odom_timeout_s: 0.5          # no /odom for this long: publish nothing (downstream stops)
y_adaptive_timeout_s: 0.5    # no /adaptive_pulling/y_adaptive: shift 0
odom_frame: odom
targets_file: ""             # predefined trajectory (CSV/YAML, odom); "" = /obstacle_avoidance/targets
targets_spacing_m: 0.10         # predefined trajectory resampled to targets <= 0.10 m apart
start_on_goal: true          # with targets_file: hold until the first /move_base_simple/goal
