# Virtual torques shaping (paper Sec. II-H, eqs. 18-24).
desired_force_x_n: 80.0            # F_des (Sec. III-A)
desired_force_y_n: 80.0            # F_des
desired_torque_z_nm_per_rad: 40.0  # F^des_z, per rad of the target's bearing w_theta
arrival_radius_m: 0.05             # |w| below this: zero torque (also a zero-length w)
slowdown_radius_m: 0.5             # |w| below this (only near the goal, D1 = 1 m): scale |w|/0.5
rate_hz: 50.0
target_timeout_s: 0.5              # stale base target, alpha_B or odom: zero torque
alpha_timeout_s: 0.5
odom_timeout_s: 0.5
alpha_limit_timeout_s: 0.5         # /safety/alpha_limit older than this is missing
require_alpha_limit: false         # true (graph with the safety supervisor): missing limit = stop
odom_frame: odom
base_frame: base_link
