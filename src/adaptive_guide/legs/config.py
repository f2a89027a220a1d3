"""Parameters of the legs tracker (config/legs_tracker.yaml, config/legs_tracker_bag.yaml).

Paper Sec. II-D (subsec:legs-tracker): passthrough region, DBSCAN, coherence threshold (0.2 m).
The names ``scan_topics``, ``base_frame`` and ``roi_*`` are fixed by INTERFACES.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from adaptive_guide.params import param


@dataclass(frozen=True)
class LegsTrackerParams:
    """All lengths in m, angles in rad, times in s; positions in the base frame."""

    # --- node (INTERFACES.md) ---
    scan_topics: list[str] = param(["/scan_front", "/scan_rear"])
    base_frame: str = "base_link"
    # how long the node waits for a laser frame's transform before it skips the scan [s]
    tf_timeout_s: float = param(0.05, lo=0.0, hi=5.0)
    # --- passthrough (paper Sec. II-D "passthrough filter based on angle and distance") ---
    # range from the base frame's origin and bearing atan2(y, x) in the base frame; the angle
    # window runs counter-clockwise from min to max and may cross +-pi (e.g. 2.0 .. 4.283 behind)
    # (defaults: our robot, config/legs_tracker.yaml: behind the base, +-65 deg around -x)
    roi_min_range_m: float = param(0.65, lo=0.0)
    roi_max_range_m: float = param(2.6, lo=0.0, lo_open=True)
    roi_min_angle_rad: float = param(2.0, lo=-2 * math.pi, hi=2 * math.pi)
    roi_max_angle_rad: float = param(4.283, lo=-2 * math.pi, hi=2 * math.pi)
    # --- DBSCAN (paper Sec. II-D) ---
    dbscan_eps_m: float = param(0.08, lo=0.0, lo_open=True, hi=1.0)
    dbscan_min_samples: int = param(3, lo=1, hi=100)
    # --- leg-like clusters: extent (largest point-to-point distance) and point count ---
    leg_min_width_m: float = param(0.02, lo=0.0, hi=1.0)
    leg_max_width_m: float = param(0.35, lo=0.0, lo_open=True, hi=2.0)
    leg_min_points: int = param(3, lo=1, hi=1000)
    leg_max_points: int = param(80, lo=1, hi=10000)
    # the laser sees the near half of a leg: the cluster's centroid is moved this far away from
    # the sensor to approach the leg's axis (pi/4 x the leg's radius: 0.05 m for 0.065 m)
    leg_centre_offset_m: float = param(0.05, lo=0.0, hi=0.2)
    # a single cluster at least this wide holds both legs (standing, or legs passing)
    merged_legs_min_width_m: float = param(0.15, lo=0.0, hi=2.0)
    # two leg clusters at most this far apart can be one person's legs
    max_leg_separation_m: float = param(0.6, lo=0.0, lo_open=True, hi=2.0)
    # when no leg is coherent on its own, a pair of clusters both at least this wide (a leg seen
    # over at least ~40 % of its ~0.12 m diameter) is preferred to one-cluster explanations (a
    # merged pair, a hidden leg); thinner fragments (3-point clutter) compete by distance only
    pair_min_width_m: float = param(0.05, lo=0.0, hi=1.0)
    # --- coherent tracking (paper Sec. II-D: 0.2 m) ---
    coherence_threshold_m: float = param(0.2, lo=0.0, lo_open=True, hi=2.0)
    # --- lock onto the guided person: nearest this place, within this radius ---
    expected_person_x_m: float = param(-1.4)
    expected_person_y_m: float = param(0.0)
    acquire_radius_m: float = param(0.6, lo=0.0, lo_open=True, hi=10.0)
    # a locked person farther than this from the expected place is let go (lost)
    release_radius_m: float = param(1.2, lo=0.0, lo_open=True, hi=20.0)
    # a candidate must be seen coherently in this many consecutive scans before it is locked
    acquire_scans: int = param(2, lo=1, hi=100)
    # --- the handle (ee_link) and re-acquisition around it (issue 12) ---
    # the handle's nominal place in the base frame (robot_description.HANDLE_DISTANCE_M behind
    # the base centre); the node reads its actual place from tf (handle_frame, "" = nominal):
    # the expected person place moves with the handle (expected - nominal handle = offset)
    handle_frame: str = "ee_link"
    handle_x_m: float = param(-0.80)
    handle_y_m: float = param(0.0)
    # a person within this distance of the handle can be holding it: that disc (outside the
    # chassis, range >= roi_min_range_m) is searched as well as the passthrough window, a
    # leg pair in it is locked after acquire_scans scans, and a locked person in it is never
    # let go; 0 = no handle disc (the real bag: the person walks ahead, nobody holds a handle)
    handle_reach_m: float = param(0.9, lo=0.0, hi=5.0)
    # inside that disc, points are searched outside the chassis rectangle (robot_description's
    # base box grown by chassis_margin_m) rather than beyond roi_min_range_m: a person pressed
    # against the base's rear (0.55-0.65 m from its centre, after a turn) stays visible
    exclude_chassis_box: bool = param(False)
    chassis_margin_m: float = param(0.03, lo=0.0, hi=0.5)
    # --- ego-motion: the track is kept in odom_frame (tf odom <- base at the scan's stamp), so
    #     a turning base does not sweep the prediction; "" = no odometry (the base frame) ---
    odom_frame: str = "odom"
    # --- furniture: what stays in one odom cell (static_cell_m, +- one cell) in 80 % of a
    #     laser's scans over static_window_s while the base moved more than
    #     static_base_motion_m is never the person; those cells are remembered for
    #     static_memory_s (the base may stop); needs odometry (rejection.StaticMap) ---
    static_window_s: float = param(1.5, lo=0.1, hi=30.0)
    static_cell_m: float = param(0.08, lo=0.01, hi=1.0)
    static_base_motion_m: float = param(0.3, lo=0.0, lo_open=True, hi=10.0)
    static_memory_s: float = param(30.0, lo=0.0, hi=3600.0)
    # --- gait: a locked track that travelled more than gait_min_travel_m in odom over
    #     gait_window_s (it should be walking) while its inter-leg vector moved less than
    #     gait_min_leg_motion_m (over at least gait_min_samples two-leg scans) is let go ---
    gait_window_s: float = param(2.0, lo=0.1, hi=30.0)
    gait_min_travel_m: float = param(0.8, lo=0.0, lo_open=True, hi=10.0)
    gait_min_leg_motion_m: float = param(0.06, lo=0.0, hi=1.0)
    gait_min_samples: int = param(20, lo=1, hi=10000)
    # --- following: a locked track that stayed within follow_max_track_motion_m of one odom
    #     place while, within follow_window_s, the handle was more than
    #     follow_min_handle_travel_m from its place now is not holding it (furniture locked
    #     while the base creeps on, too slowly for the static map) and is let go; needs
    #     odometry (rejection.FollowCheck) ---
    follow_window_s: float = param(4.0, lo=0.1, hi=30.0)
    follow_min_handle_travel_m: float = param(0.5, lo=0.0, lo_open=True, hi=10.0)
    follow_max_track_motion_m: float = param(0.1, lo=0.0, hi=5.0)
    # --- lost state: nothing coherent for this long -> "lost", no pose ---
    lost_timeout_s: float = param(1.0, lo=0.0, lo_open=True, hi=60.0)
    # while coasting, the person-level gate grows by this speed times the time unseen [m/s],
    # and the relative velocity is multiplied by this factor per scan unseen
    coast_gate_growth_mps: float = param(1.0, lo=0.0, hi=20.0)
    coast_velocity_decay: float = param(0.5, lo=0.0, hi=1.0)
    # --- constant-velocity Kalman filter on Sigma_H ---
    filter_accel_std_mps2: float = param(2.0, lo=0.0, lo_open=True, hi=100.0)
    filter_meas_std_m: float = param(0.05, lo=0.0, lo_open=True, hi=1.0)
    # with one leg seen, the last inter-leg offset places the hidden leg while it is fresh, its
    # weight falling linearly to 0 at this age [s] (a quarter of a ~1 s gait cycle: a walker's
    # offset then passes through zero); after that Sigma_H is the prediction moved onto the
    # disc of half the leg separation around the visible leg; 0 = that disc only
    one_leg_offset_age_s: float = param(0.25, lo=0.0, hi=10.0)
    # when only one leg is seen, the measurement is trusted this many times less
    one_leg_meas_std_factor: float = param(2.0, lo=1.0, hi=100.0)
    max_speed_mps: float = param(3.0, lo=0.0, lo_open=True, hi=20.0)

    def __post_init__(self) -> None:
        if self.roi_max_range_m <= self.roi_min_range_m:
            raise ValueError("roi_max_range_m must be above roi_min_range_m")
        if not 0.0 < self.roi_max_angle_rad - self.roi_min_angle_rad <= 2 * math.pi + 1e-9:
            raise ValueError("roi_max_angle_rad - roi_min_angle_rad must be in (0, 2 pi]")
        if self.leg_max_width_m < self.leg_min_width_m:
            raise ValueError("leg_max_width_m < leg_min_width_m")
        if self.leg_max_points < self.leg_min_points:
            raise ValueError("leg_max_points < leg_min_points")
        if self.release_radius_m < self.acquire_radius_m:
            raise ValueError("release_radius_m must not be below acquire_radius_m")
        if not self.scan_topics:
            raise ValueError("scan_topics must name at least one LaserScan topic")
