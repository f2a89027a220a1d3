# Emulator (nodes/emulator): robot hardware + blindfolded walker in PyBullet. docs/emulator.md.
scenario: config/scenarios/open_lab.yaml   # or a name under config/scenarios/
subject_id: 1                  # walker 1..12 (odd male, even female); 0 = no walker
seed: 0                        # same seed -> same trajectory
real_time_factor: 1.0          # 1.0 = throttled to wall time; 0 = as fast as possible
walker_holds_handle: true
publish_robot_tf: true         # tf of the lasers, arm_link0, ee_link; false where robot_state_publisher runs
base:                          # SUMMIT-XL STEEL class omnidirectional base
  max_linear_speed_mps: 1.0    # data sheet 1.5 m/s (3 m/s^2 class); limited for guidance
  max_angular_speed_radps: 1.5 # data sheet class ~ 1.5-3 rad/s
  max_linear_accel_mps2: 1.0
  max_linear_decel_mps2: 2.0   # braking (commanded speed below the actual); data sheet class 3
  max_angular_accel_radps2: 2.0
  timeout_decel_mps2: 1.5      # soft stop after a command timeout
  timeout_angular_decel_radps2: 3.0
  cmd_timeout_s: 0.2           # silence on /cmd_vel after which the driver stops the base
lidar:                         # SICK S300 / microScan3 class safety scanners, both lasers
  fov_deg: 270.0
  resolution_deg: 0.5
  range_min_m: 0.05
  range_max_m: 30.0            # S300 distance data up to 30 m
  rate_hz: 25.0                # 40 ms scan time (S300); 12.5 Hz for slower models
  noise_sigma_m: 0.015         # 1-3 cm class range noise
  dropout_prob: 0.005          # per beam, no return
  map_near_pass_m: 8.0         # worlds with a map: rays to 8 m first, the misses on (speed)
arm:
  controller_config: config/cartesian_impedance_controller.yaml
  gravity_compensation: true   # as a Franka adds it below the user's torques
  joint_damping_nms_per_rad: 0.1
  motion_axes_frame: odom      # a_x of eq. 6 measured in odom (the base moves arm_link0)
rates:
  physics_rate_hz: 1000.0      # controller and physics (Franka 1 kHz)
  clock_rate_hz: 100.0        # 2x the guidance nodes' 50 Hz
  odom_rate_hz: 50.0           # /odom (tf odom->base_link goes with ee_rate_hz)
  joint_states_rate_hz: 50.0   # franka_state_controller publishes at 30 Hz by default
  ee_rate_hz: 100.0            # ee_pose and ee_wrench
  ground_truth_rate_hz: 50.0
events:                        # how a scenario's fault events play out (docs/emulator.md)
  clock_starts_at_goal: true   # at_s counts from the first /move_base_simple/goal (node only)
  regrasp_reach_m: 0.3         # the hand takes the handle again within this of its rest point
  regrasp_search_m: 1.5        # a handle farther but within this the person walks toward ...
  regrasp_speed_mps: 0.3       # ... at this speed
  step_aside_speed_mps: 0.4    # top speed of a step_aside
  stance_brace_per_weight: 0.15  # a standing person resists a pull up to 0.15 m g (walker.py)
