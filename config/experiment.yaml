# Paper's experiments in simulation (Sec. III-B validation, Sec. III-C proof of concept).
# scripts/experiment reads this file; docs/experiments.md explains every key. Units in names.
validation:
  scenario: open_lab                 # config/scenarios/open_lab.yaml: obstacle-free lab room
  # predefined base trajectory X_B_targets (no obstacle avoidance, Sec. III-B): straight, a
  # 90 deg left turn, straight, a 90 deg right turn, straight -- turns as in the paper's Fig. 4
  waypoints_m: [[0.0, 0.0], [4.0, 0.0], [4.0, 3.0], [9.0, 3.0]]
  corner_radius_m: 1.0               # the corners are rounded by circular arcs of this radius
  target_spacing_m: 0.10             # one X_B_target every 10 cm along the path
  subjects: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12]
  conditions: [adaptive, baseline]   # baseline: k_y = 0, no y shift (Sec. III-A)
  order_seed: 2024                   # randomised order of the 24 trials (Sec. III-B)
  seed: 0                            # emulator seed per trial (scanner noise, walker steps)
  drift_scale: 1.0                   # x the walker's veering (heading noise, bias, initial error)
  drift_sweep: [1.0, 2.0, 4.0]       # --drift-sweep: the study again at these scales
short_waypoints_m: [[0.0, 0.0], [2.5, 0.0], [2.5, 2.0]]   # --short (CI): one 90 deg turn
trial:
  # reached: config/goal_region.yaml (validation_radius_base_m, radius_person_m), the ROS lane's judge
  timeout_s: 120.0                   # a trial that has not reached the goal by then stops
  settle_s: 0.5                      # the run starts after the walker has grasped the handle
  record_rate_hz: 50.0               # trace samples (the guidance nodes' rate)
  clearance_rate_hz: 10.0            # clearance queries (PyBullet closest points)
  person_radius_m: 0.20              # the person's body for clearance: a disc about Σ_H
  contact_m: 0.0                     # clearance at or below this is a contact (collision)
poc:
  scenario: corridor_two_turns       # two 90 deg turns, boxes, plus a crossing pedestrian
  subjects: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12]
  condition: adaptive
  seed: 0
  timeout_s: 180.0
  # a pedestrian crossing the third leg of the corridor (x = 11 m), added to the scenario
  pedestrian_waypoints_m: [[11.0, 7.0], [11.0, 5.0]]
  pedestrian_speed_mps: 0.8
  pedestrian_start_delay_s: 33.0   # crosses x = 11 m while the robots are 1-3 m before it
  pedestrian_loop: false
