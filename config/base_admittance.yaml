# Cartesian admittance controller of the base (paper Sec. II-C, eqs. 10-12). Triples (x, y, yaw).
sample_time_s: 0.01                      # t_s of eq. 12 (the node's period, 100 Hz)
virtual_mass: [40.0, 40.0, 20.0]         # M_adm [kg, kg, kg m^2]: time constant M/D = 0.25, 0.25, 0.5 s
virtual_damping: [160.0, 160.0, 40.0]    # D_adm [N s/m, N s/m, N m s/rad]: 80 N -> 0.5 m/s
max_velocity: [0.8, 0.5, 1.0]            # [m/s, m/s, rad/s]
max_acceleration: [1.0, 1.0, 2.0]        # [m/s^2, m/s^2, rad/s^2]
use_external_wrench: true                # tau_ext from /cartesian_impedance_controller/ee_wrench
external_wrench_gain: [1.0, 0.0, 0.0]    # only f_x: lateral/yaw pushes would leave the planned path
input_timeout_s: 0.3                     # /base/virtual_torques older than this: stop
wrench_timeout_s: 0.3                    # ee_wrench older than this: tau_ext = 0
stale_stop_time_s: 1.0                   # stopped at most this long after the input went stale
base_frame: base_link
wrench_point_in_base_m: [-0.80, 0.0, 0.94]  # the handle (default posture); updated from ee_pose
# safety stop (issue 12, docs/safety.md): while /safety/alpha_limit <= stop_alpha_limit, eq. 12 is
# suspended and the base brakes linearly at stop_deceleration (0.5 m/s -> 0 in 0.33 s)
stop_deceleration: [1.5, 1.5, 3.0]       # [m/s^2, m/s^2, rad/s^2]
stop_alpha_limit: 0.0
alpha_limit_timeout_s: 0.5               # /safety/alpha_limit older than this is missing
require_alpha_limit: false               # true (graph with the supervisor): missing limit = brake
# planner hold (issue 11, docs/obstacle_avoidance.md): while /obstacle_avoidance/hold is true,
# eq. 12 is suspended and the base ramps to rest at hold_deceleration, the person's push ignored
brake_on_hold: true
hold_deceleration: [1.0, 1.0, 2.0]       # [m/s^2, m/s^2, rad/s^2] (= max_acceleration: no yank)
hold_timeout_s: 0.5                      # /obstacle_avoidance/hold older than this: no hold
