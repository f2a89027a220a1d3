# Safety supervisor (issue 12; docs/safety.md). Output: /safety/alpha_limit (virtual_torques
# runs eqs. 22-24 on min(alpha_B, limit)), /safety/state, /diagnostics (one status per check).
# Policies: slow (limit = slow_alpha_limit), stop (limit = 0), off. The worst active check wins.
rate_hz: 50.0
diagnostics_period_s: 1.0  # /diagnostics this often, and at once when a check's level changes
slow_alpha_limit: 0.3      # alpha_B bound while a slow check is active (0.15 m/s at F = 80 N)
ramp_down_per_s: 50.0      # the limit falls 1.0 in one 0.02 s cycle: base_admittance bounds the
                           # deceleration itself (stop_deceleration 1.5 m/s^2): a stop from 0.4 m/s
                           # ends below 0.05 m/s in 0.23 s, from 0.5 m/s in 0.3 s
ramp_up_per_s: 0.5         # and rises over 2 s after a release: the walk resumes without a jerk
# a topic never seen, or silent longer than timeout_s: its policy; released after off_s of arrivals.
# The emulator's own streams (scans 25 Hz, odom 50 Hz, ee_wrench 100 Hz) are published in step
# with the sim clock: 0.12 s (3 scans, 6 odom messages) makes a dropout a stop within 0.12 s + the
# graph's ~0.08 s + the stop's 0.23-0.3 s (the 0.5 s budget of issue 12). The nodes' outputs (and
# /human_pose from the tracker) run on sim-time timers that lag behind the clock on a loaded
# machine: 0.5 s, and targets (10 Hz, a planning cycle can take a few hundred ms) 1.0 s, or a busy
# node would read as a dead one.
# Silence is judged against the newest message of any source, and against the clock after
# clock_timeout_s: a supervisor whose callbacks lag the clock sees every stream late at once.
clock_timeout_s: 0.5
# A message the supervisor cannot use (NaN odom, pose, wrench) counts as silence.
sources:
  - {name: scan_front, topic: /scan_front, timeout_s: 0.12, policy: stop, off_s: 0.3}
  - {name: scan_rear, topic: /scan_rear, timeout_s: 0.12, policy: stop, off_s: 0.3}
  - {name: odom, topic: /odom, timeout_s: 0.12, policy: stop, off_s: 0.3}
  - {name: human_pose, topic: /human_pose, timeout_s: 0.5, policy: stop, off_s: 0.3}
  - {name: ee_wrench, topic: /cartesian_impedance_controller/ee_wrench, timeout_s: 0.2, policy: stop, off_s: 0.3}
  - {name: targets, topic: /obstacle_avoidance/targets, timeout_s: 1.0, policy: stop, off_s: 0.3}
  # the nodes that must not go silent, by their outputs
  - {name: human_guidance, topic: /human_guidance/base_target, timeout_s: 0.5, policy: stop, off_s: 0.3}
  - {name: adaptive_pulling, topic: /adaptive_pulling/alpha_base, timeout_s: 0.5, policy: stop, off_s: 0.3}
  - {name: virtual_torques, topic: /base/virtual_torques, timeout_s: 0.5, policy: stop, off_s: 0.3}
  - {name: base_admittance, topic: /cmd_vel, timeout_s: 0.5, policy: stop, off_s: 0.3}
# /legs_tracker/status lost, searching, unknown or none yet
tracker_lost: {policy: stop, on_s: 0.0, off_s: 0.5}
# coasting (no leg pair seen, the track predicted) longer than on_s
tracker_coasting: {policy: slow, on_s: 1.0, off_s: 0.3}
# |hand force| < grip_force_n while the person's centre is > grip_distance_m from the handle
# (normally 0.35-0.50 m: D3 = 0.40 m); released when either is false for off_s (regrasp)
grip_released: {policy: stop, on_s: 0.2, off_s: 0.5}
grip_force_n: 2.0
grip_distance_m: 0.7        # walking: 0.30-0.56 m (lane, subjects 3 and 7); |f| < 2 N 5 % of the time
# the person stands while the base moves on (safety/person_motion.py; docs/safety.md): Σ_H over
# person_speed_window_s slower than person_stopped_speed_mps and than person_stopped_ratio x the
# base's speed while the base is faster than person_stopped_base_speed_mps, armed by
# person_walk_arm_s of walking faster than person_walking_speed_mps (the start of a walk, where
# the base goes first, is no stop); held until Σ_H walks faster than person_walking_speed_mps.
# Walking Σ_H is 0.3-0.6 m/s; a person who stops (stop_walking) is below 0.12 m/s 0.35-0.45 s after
# deciding to (the body's own braking plus the window), while the base is still at 0.2-0.3 m/s
person_stopped: {policy: stop, on_s: 0.04, off_s: 0.2}
person_stopped_speed_mps: 0.12
person_stopped_ratio: 0.5
person_walking_speed_mps: 0.15
person_stopped_base_speed_mps: 0.15
person_speed_window_s: 0.2
person_walk_arm_s: 1.0
# ... or until the base has stood for person_stopped_patience_s: a person who waits for the pull
# (regrasped, standing) gets it, at the ramp; one who still stands trips the check again
person_stopped_patience_s: 2.0
# the person steps aside (safety/person_motion.py SideStepCue; docs/safety.md): Σ_H's velocity
# over person_speed_window_s across the direction from Σ_H to the handle. Guided, the person walks
# toward the handle, at corners too: the tracker's Σ_H crosses it at up to 0.23 m/s in normal walks
# of corridor_two_turns (subjects 1-4, both turns); a 0.2-0.35 m side step at 0.26-0.34 s, peaking
# at 0.5-0.7 m/s. Held until the cross speed is below side_step_release_mps (the step is done).
person_side_step: {policy: stop, on_s: 0.04, off_s: 0.5}
side_step_speed_mps: 0.3
side_step_release_mps: 0.15
# |hand force| above the limit (ISO/TS 15066: 140 N quasi-static on the hand): slow down,
# released below hand_force_release_n for off_s
hand_force: {policy: slow, on_s: 0.0, off_s: 1.0}
hand_force_limit_n: 120.0
hand_force_release_n: 100.0
input_timeout_s: 0.5       # wrench, Σ_H, handle older than this are not used by the checks
base_frame: base_link
odom_frame: odom
arm_frame: arm_link0
nominal_handle_in_base_m: [-0.80, 0.0]   # ee_link in the default posture, when no fresh ee_pose
