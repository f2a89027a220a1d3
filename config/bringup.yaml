# scripts/bringup (docs/bringup.md): the headless roscore bringup of the whole graph.
# Every key can be overridden on the command line (scripts/bringup --help). Units in names.
scenario: corridor_two_turns   # a name under config/scenarios/ or a path to a scenario YAML
subject_id: 1                  # emulated walker 1..12
seed: 0                        # emulator seed (same seed, same walker noise)
condition: adaptive            # adaptive | baseline (adaptive_pulling ~mode, paper Sec. III-A)
planner: obstacle_avoidance    # obstacle_avoidance | reference (the scenario's reference_path_m
                               # as a predefined trajectory) | a CSV/YAML targets file
human_pose_source: legs_tracker  # legs_tracker | ground_truth (relay /ground_truth/human_pose)
safety_supervisor: false       # true: nodes/safety_supervisor bounds alpha_B (issue 12; docs/safety.md)
real_time_factor: 1.0          # emulator: 1.0 = wall time, 0 = as fast as possible
timeout_s: 180.0               # sim time after the goal is sent: outcome "timeout"
wall_timeout_s: 900.0          # wall-clock guard (a stalled /clock cannot hang the bringup)
startup_timeout_s: 60.0        # wall time for roscore and every node to come up
record_bag: true               # rosbag record of bag_topics into runs/<id>/run.bag
bag_topics:
  - /odom
  - /cmd_vel
  - /ground_truth/human_pose
  - /human_pose
  - /legs
  - /legs_tracker/status
  - /move_base_simple/goal
  - /obstacle_avoidance/targets
  - /obstacle_avoidance/global_plan
  - /obstacle_avoidance/status
  - /human_guidance/base_target
  - /human_guidance/human_desired_pose
  - /cartesian_impedance_controller/equilibrium_pose
  - /cartesian_impedance_controller/stiffness
  - /cartesian_impedance_controller/ee_pose
  - /cartesian_impedance_controller/ee_wrench
  - /adaptive_pulling/pulling_vector
  - /adaptive_pulling/alpha_base
  - /adaptive_pulling/y_adaptive
  - /base/virtual_torques
  - /tf_static
# the goal region (outcome "reached": base and person inside it) is config/goal_region.yaml,
# the one file of both lanes (adaptive_guide.evaluation.judge)
sample_rate_hz: 20.0           # RunTrace samples per sim second
# clearance from the scenario geometry (base rectangle, arm segment, person disk)
person_radius_m: 0.22          # half the shoulder width of the walker
arm_radius_m: 0.05             # the arm as a capsule from arm_link0 to ee_link (plan view)
scenario_map: true             # no config/maps/<scenario>.yaml: publish the scenario's own walls and boxes
contact_m: 0.0                 # clearance at or below this counts as a contact
# a node that dies: the base is watched this long (sim time), then the run is aborted
death_watch_s: 3.0
stopped_speed_mps: 0.02        # |v| of the base below this counts as stopped
resource_period_s: 5.0         # wall period of CPU / resident memory samples per node
stop_timeout_s: 5.0            # SIGINT -> SIGKILL grace per process group at shutdown
# --patrol random (docs/bringup.md "Random patrols"): goals picked on the planner's map from the
# scenario's start, seeded with --seed (adaptive_guide.navigation.places.pick_goals)
patrol_goals: 10               # --goals N
ros_ip: ""                     # --ros-ip ADDR: "" = every socket of the graph on 127.0.0.1
random_patrol:
  goal_base_time_s: 60.0       # a goal not reached within this + its plan / goal_min_speed_mps
  goal_min_speed_mps: 0.15     # (sim) is a timeout; the patrol goes on with the next goal
  picker:
    min_goal_distance_m: 5.0   # straight line from the previous goal (or the start)
    max_path_length_m: 25.0    # the planned path from the previous goal at most this
    max_tries_per_goal: 400    # random free cells tried per goal before giving up
    arrival_chord_m: 1.2       # arrival heading = chord of the plan's last 1.2 m (D2 + D3)
    max_turn_rad: 1.75         # preferred: the plan leaves within 100 deg of the arrival heading
                               # (a 180 deg turn on the spot lost the person); else the least turn
    min_path_clearance_m: 0.6  # every plan cell >= 0.6 m from occupied cells: no door or passage
                               # narrower than 1.2 m on the way (Willow: scrapes, aborts there)
    turn_room_m: 1.5           # a goal with less room to occupied/unknown cells than this (no turn
    exit_tries: 10             # on the spot) needs a next goal within max_turn_rad found in 10 tries
                               # (Willow seeds 0-8: 32 -> 6 U-turns without room; 9-16: 32 -> 10)
    room:
      min_clearance_m: 0.10    # base, arm and person (1.2 m behind) this far from obstacles
