# Cartesian impedance controller (runs in the emulator's 1 kHz loop). Paper Sec. II-A, II-B, III-A.
filter_gain: 0.01                       # per 1 ms cycle toward targets (1.0 = at once)
nullspace_stiffness_nm_per_rad: 5.0     # posture task in the null space of J (eq. 2, tau_st)
damping_ratio: 1.0                      # zeta, d_i = 2 zeta sqrt(k_i)
max_torque_rate_nm_per_s: 1000.0        # a Franka accepts 1 Nm per 1 ms cycle
translational_stiffness_n_per_m: [1000.0, 0.0, 500.0]   # k_x, k_y, k_z (Sec. III-A)
rotational_stiffness_nm_per_rad: [10.0, 10.0, 10.0]   # as franka_ros; see max below
min_translational_stiffness_n_per_m: 0.0
max_translational_stiffness_n_per_m: 3000.0
min_rotational_stiffness_nm_per_rad: 0.0
max_rotational_stiffness_nm_per_rad: 25.0     # wrist stability at 1 kHz: d dt / I_min < 2 (docs)
min_axis_step_m: 1.0e-7                 # keep U below this equilibrium motion per cycle
max_desired_speed_mps: 2.0              # bound of the equilibrium velocity X_dot_d (eq. 3)
max_equilibrium_speed_mps: 1.0          # the filtered equilibrium moves at most this fast [m/s]
max_force_n: 120.0                      # |F_c| translational bound [N]; ISO/TS 15066: 140 N on the hand
