"""Coherent tracking of the guided person's legs (paper Sec. II-D) and the lock onto them.

Paper: new centroids are associated with tracked ones "based on their proximity and coherence";
a new centroid farther than the coherence threshold (0.2 m) from every tracked one is filtered
out; "the legs' centroids position are then averaged to define the current human pose frame
(Sigma_H)". The assignment is scipy's linear_sum_assignment on the distances.

Beyond the paper:
- lock: only the person nearest the expected place (behind/beside the handle) is tracked; a
  candidate is confirmed over ``acquire_scans`` coherent scans; other people and wall "ghost
  legs" elsewhere are never associated;
- one leg hidden: Sigma_H from the visible leg plus the last inter-leg offset while that is
  fresh (``one_leg_offset_age_s``), then the predicted Sigma_H moved onto the disc of half the
  leg separation around the visible leg (the centre is the legs' midpoint, so it lies within
  half their separation of either leg; a walker's offset flips every step);
- an unambiguous pair of clusters at least ``pair_min_width_m`` wide is preferred to
  one-cluster explanations (a merged pair, a hidden leg) when no leg is coherent on its own;
- a constant-velocity Kalman filter smooths Sigma_H (filter.py);
- "lost" after ``lost_timeout_s`` with nothing coherent: no pose, one log line, a status;
  never final: the region around the handle is searched and a person there is locked again;
- ego-motion (issue 12): the track (legs, filter) is kept in odom (``base_in_odom`` per scan),
  so a base turning in place does not sweep the prediction away from the person; outputs are
  in the base frame. Without odometry the odom frame is the base frame (as before);
- the expected place moves with the handle (``handle_xy`` per scan, from tf), and the disc of
  ``handle_reach_m`` around the handle is searched and never let go: after a sharp turn the
  person walks beside the handle, outside the window behind the base;
- furniture (clusters fixed in odom while the base moves) is never associated, and a track
  without gait, or one that stays put while the handle goes away, is let go, its clusters
  remembered as static (rejection.py).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np
from scipy.optimize import linear_sum_assignment

from adaptive_guide import robot_description as rd
from adaptive_guide.geometry import TWO_PI, Pose2D
from adaptive_guide.legs.clustering import LegCluster, leg_clusters
from adaptive_guide.legs.config import LegsTrackerParams
from adaptive_guide.legs.filter import ConstantVelocityFilter
from adaptive_guide.legs.passthrough import passthrough_mask, ranges_to_points
from adaptive_guide.legs.rejection import FollowCheck, GaitCheck, StaticMap

_LOG = logging.getLogger("adaptive_guide.legs")


class Status(StrEnum):
    """What the tracker publishes as its status (std_msgs/String on /legs_tracker/status)."""

    SEARCHING = "searching"  # no person locked yet, no pose
    TRACKING = "tracking"  # a coherent leg this scan, pose published
    COASTING = "coasting"  # nothing coherent for < lost_timeout_s, predicted pose published
    LOST = "lost"  # nothing coherent for >= lost_timeout_s, no pose until re-acquired


@dataclass
class TrackerOutput:
    """The result of one scan."""

    stamp_s: float
    status: Status
    person_xy: np.ndarray | None  # Sigma_H in the base frame [m]; None = publish no pose
    legs_xy: list[np.ndarray] = field(default_factory=list)  # the guided person's legs [m]
    n_legs_seen: int = 0  # 0, 1 or 2 coherent leg clusters of the guided person this scan
    # all leg-like clusters of the searched region (furniture points dropped), base frame
    clusters: list[LegCluster] = field(default_factory=list)
    n_points: int = 0  # points inside the passthrough region
    track_id: int = 0  # 1, 2, ... one per lock (a re-acquisition is a new track); 0 = none
    n_static: int = 0  # points of the searched region dropped as furniture this scan


class OnceLogger:
    """Log each kind of problem once (a bad scan repeats at 10 Hz; the log must not)."""

    def __init__(self, warn: Callable[[str], None] | None = None):
        self._warn = warn or _LOG.warning
        self._seen: set[str] = set()

    def __call__(self, key: str, msg: str) -> None:
        if key not in self._seen:
            self._seen.add(key)
            self._warn(msg)


class LegsTracker:
    """Passthrough -> DBSCAN -> leg-like clusters -> coherent association -> Sigma_H."""

    def __init__(
        self,
        params: LegsTrackerParams | None = None,
        warn: Callable[[str], None] | None = None,
        info: Callable[[str], None] | None = None,
    ):
        self.p = params or LegsTrackerParams()
        self.warn_once = OnceLogger(warn)
        self._info = info or _LOG.info
        self.expected_nominal = np.array([self.p.expected_person_x_m, self.p.expected_person_y_m])
        self.handle_nominal = np.array([self.p.handle_x_m, self.p.handle_y_m])
        self.static = StaticMap(
            self.p.static_window_s,
            self.p.static_cell_m,
            self.p.static_base_motion_m,
            self.p.static_memory_s,
        )
        self.gait = GaitCheck(
            self.p.gait_window_s,
            self.p.gait_min_travel_m,
            self.p.gait_min_leg_motion_m,
            self.p.gait_min_samples,
        )
        self.follow = FollowCheck(
            self.p.follow_window_s,
            self.p.follow_min_handle_travel_m,
            self.p.follow_max_track_motion_m,
        )
        self.kf = ConstantVelocityFilter(
            self.p.filter_accel_std_mps2, self.p.filter_meas_std_m, self.p.max_speed_mps
        )
        self.reset()

    def reset(self) -> None:
        self.status = Status.SEARCHING
        self.legs: np.ndarray | None = None  # (2, 2) the two legs' positions [m]
        self.offset = np.zeros(2)  # legs[1] - legs[0], last seen with both legs [m]
        self.offset_stamp_s = -math.inf  # when it was seen [s]
        self._stamp_s = 0.0  # the current scan's stamp [s]
        self.last_stamp_s: float | None = None
        self.last_seen_s = -math.inf
        # the newest stamp seen (any laser) when a scan that covers the person was last
        # processed [s]: blind scans lose the person only once no covering scan came for
        # lost_timeout_s of that clock (see _blind)
        self._covered_at_s = -math.inf
        self._sensor = np.zeros(2)  # the current scan's sensor origin in the base frame [m]
        self._candidate: np.ndarray | None = None
        self._candidate_count = 0
        self.track_id = 0
        self.n_tracks = 0
        # base in the track frame (odom; identity without odometry) and the handle in the base
        # frame, both of the current scan
        self.odom = Pose2D()
        self.odom_known = False
        self._odom_held = False  # odometry known before, missing now: the last pose held
        self.handle = self.handle_nominal.copy()
        self._handle_odom_prev: np.ndarray | None = None
        self._handle_vel = np.zeros(2)  # the handle's velocity in the track frame [m/s]
        self.static.reset()
        self.gait.reset()
        self.follow.reset()

    @property
    def expected(self) -> np.ndarray:
        """The expected person place in the base frame [m]: moves with the handle."""
        return self.expected_nominal + (self.handle - self.handle_nominal)

    def _to_base(self, xy: np.ndarray) -> np.ndarray:
        """A point (2,) or points (N, 2) of the track frame (odom) in the base frame [m]."""
        return (
            self.odom.inverse()
            .apply(np.asarray(xy, dtype=float).reshape(-1, 2))
            .reshape(np.shape(xy))
        )

    # ------------------------------------------------------------------ inputs
    def process_scan(
        self,
        stamp_s: float,
        ranges: np.ndarray,
        angle_min_rad: float,
        angle_increment_rad: float,
        range_min_m: float,
        range_max_m: float,
        sensor_in_base: Pose2D,
        source: str = "scan",
        base_in_odom: Pose2D | None = None,
        handle_xy: np.ndarray | None = None,
    ) -> TrackerOutput:
        """One LaserScan (its fields) whose frame is at ``sensor_in_base`` in the base frame.

        base_in_odom: the base's pose in odom at the scan's stamp (None: unknown, the last one
        is held); handle_xy: the handle (ee_link) in the base frame [m] (None: the last one)."""
        sp = ranges_to_points(ranges, angle_min_rad, angle_increment_rad, range_min_m, range_max_m)
        if not (math.isfinite(angle_min_rad) and math.isfinite(angle_increment_rad)):
            self.warn_once(f"angles:{source}", f"{source}: scan angles are not finite; skipped")
        elif sp.n_beams == 0:
            self.warn_once(f"empty:{source}", f"{source}: empty scan (no ranges)")
        elif np.isnan(np.asarray(ranges, dtype=float)).all():
            self.warn_once(f"allnan:{source}", f"{source}: every range is NaN")
        pts = sensor_in_base.apply(sp.points) if len(sp.points) else sp.points
        n = sp.n_beams
        self._set_frames(base_in_odom, handle_xy)
        covers = self._covers(sensor_in_base, angle_min_rad, angle_increment_rad, n, range_max_m)
        origin = np.array([sensor_in_base.x, sensor_in_base.y])
        return self._process(stamp_s, pts, origin, covers, source)

    def _set_frames(self, base_in_odom: Pose2D | None, handle_xy: np.ndarray | None) -> None:
        """The scan's base pose in odom and handle place; missing or non-finite ones are held
        (e.g. an odom freeze: the base is then taken as still in odom)."""
        if base_in_odom is None:
            self._odom_held = self.odom_known
        elif Pose2D(*base_in_odom).is_finite():
            new = Pose2D(*base_in_odom)
            if self._odom_held:
                self._reanchor(new)
            self.odom, self.odom_known, self._odom_held = new, True, False
        else:
            self._odom_held = self.odom_known
            self.warn_once("odom", "non-finite base pose in odom ignored (last one held)")
        if handle_xy is not None:
            h = np.asarray(handle_xy, dtype=float).reshape(2)
            if np.isfinite(h).all():
                self.handle = h
            else:
                self.warn_once("handle", "non-finite handle position ignored (last one held)")

    def _reanchor(self, new: Pose2D) -> None:
        """Odometry back after scans without it: the track, kept meanwhile under the held pose
        (as in the base frame), is moved to the new pose, so the base's motion during the gap
        is not read as a jump of the person."""
        old = self.odom

        def move(xy: np.ndarray) -> np.ndarray:
            return new.apply(old.inverse().apply(np.asarray(xy, dtype=float).reshape(-1, 2)))

        if self.legs is not None:
            self.legs = move(self.legs)
            self.kf.x[:2] = move(self.kf.x[:2])[0]
            rot = Pose2D(0.0, 0.0, new.yaw - old.yaw)  # vectors turn with the frame
            self.kf.x[2:] = rot.apply(self.kf.x[2:].reshape(1, 2))[0]
            self.offset = rot.apply(self.offset.reshape(1, 2))[0]
        if self._candidate is not None:
            self._candidate = move(self._candidate)[0]
        self._handle_odom_prev = None
        self.gait.reset()
        self.follow.reset()

    def _covers(
        self, sensor: Pose2D, angle_min: float, angle_inc: float, n: int, range_max: float
    ) -> bool:
        """Whether the scan's field of view holds the person (locked) or the expected place:
        a laser that cannot see there says nothing about the person (e.g. the front laser of
        a robot whose person walks behind), so its scans neither confirm nor lose them."""
        if n == 0 or not (math.isfinite(angle_min) and math.isfinite(angle_inc)):
            return True  # a bad scan: judged as one that saw nothing
        target = self._to_base(self.kf.position) if self.legs is not None else self.expected
        dx, dy = target[0] - sensor.x, target[1] - sensor.y
        c, s = math.cos(sensor.yaw), math.sin(sensor.yaw)
        bearing = math.atan2(-s * dx + c * dy, c * dx + s * dy)
        lo, hi = sorted((angle_min, angle_min + angle_inc * (n - 1)))
        span = hi - lo
        # the bearing measured counter-clockwise from the first beam, in [0, 2 pi): a window
        # test (not an angle wrap, which would split the window at +-pi)
        rel = (bearing - lo) % TWO_PI
        in_range = not math.isfinite(range_max) or range_max <= 0 or math.hypot(dx, dy) < range_max
        return (rel <= span or span >= TWO_PI - 1e-6) and in_range

    def process_points(
        self,
        stamp_s: float,
        points_base: np.ndarray,
        sensor_xy: np.ndarray,
        covers_target: bool = True,
        base_in_odom: Pose2D | None = None,
        handle_xy: np.ndarray | None = None,
        source: str = "scan",
    ) -> TrackerOutput:
        """Points (N, 2) [m] in the base frame seen from sensor_xy (2,) at stamp_s [s].

        covers_target: False if the sensor cannot see the person (see _covers): the scan only
        advances the prediction. base_in_odom, handle_xy: as in process_scan."""
        self._set_frames(base_in_odom, handle_xy)
        return self._process(stamp_s, points_base, sensor_xy, covers_target, source)

    def _process(
        self,
        stamp_s: float,
        points_base: np.ndarray,
        sensor_xy: np.ndarray,
        covers_target: bool,
        source: str,
    ) -> TrackerOutput:
        """process_points once the scan's frames are set."""
        pts = np.asarray(points_base, dtype=float).reshape(-1, 2)
        finite = np.isfinite(pts).all(axis=1)
        if not finite.all():
            self.warn_once("points", "non-finite points dropped")
            pts = pts[finite]
        if not math.isfinite(stamp_s):
            self.warn_once("stamp", "scan with a non-finite stamp skipped")
            return TrackerOutput(stamp_s, self.status, None)
        dt = 0.0 if self.last_stamp_s is None else stamp_s - self.last_stamp_s
        if dt < 0.0:
            self.warn_once("order", f"scan stamps go back in time ({dt:.3f} s); not predicted")
            dt = 0.0
        else:
            self.last_stamp_s = stamp_s
        self._sensor = np.asarray(sensor_xy, dtype=float)
        self._stamp_s = stamp_s
        self._update_handle_velocity(dt)
        clusters, n_points, n_static = self._candidates(stamp_s, pts, source)
        # the clusters' centroids in the track frame (odom; the base frame without odometry)
        C = self.odom.apply(np.array([c.centroid for c in clusters]).reshape(-1, 2))
        if covers_target:
            self._covered_at_s = self.last_stamp_s
        if not covers_target:
            out = self._blind(stamp_s, dt)
        elif self.legs is None:
            out = self._acquire(stamp_s, dt, C)
        else:
            out = self._track(stamp_s, dt, clusters, C)
        out.clusters = clusters
        out.n_points = n_points
        out.n_static = n_static
        out.track_id = self.track_id if out.person_xy is not None else 0
        return out

    def _candidates(
        self, stamp_s: float, pts: np.ndarray, source: str
    ) -> tuple[list[LegCluster], int, int]:
        """(leg-like clusters of the region, points searched, points dropped as furniture).

        The paper's pipeline (Sec. II-D): passthrough, DBSCAN, leg-like clusters. With
        odometry, every point within the ranges around the base (360 deg: furniture is learnt
        before it comes near the person) enters the static map (rejection.py), and the
        region's static points are dropped before DBSCAN."""
        p = self.p
        region = self._region(pts)
        n_static = 0
        if self.odom_known:
            rng = np.hypot(pts[:, 0], pts[:, 1])
            near = (rng >= p.roi_min_range_m) & (rng <= p.roi_max_range_m)
            static = np.zeros(len(pts), dtype=bool)
            static[near] = self.static.update(
                stamp_s, np.array(self.odom[:2]), self.odom.apply(pts[near]), source
            )
            n_static = int((region & static).sum())
            region &= ~static
        return self._leg_clusters(pts[region]), int(region.sum()), n_static

    def _leg_clusters(self, pts: np.ndarray) -> list[LegCluster]:
        """DBSCAN and the leg-like clusters (paper Sec. II-D) of points (N, 2) in the base frame."""
        p = self.p
        return leg_clusters(
            pts,
            self._sensor,
            p.dbscan_eps_m,
            p.dbscan_min_samples,
            p.leg_min_width_m,
            p.leg_max_width_m,
            p.leg_min_points,
            p.leg_max_points,
            p.leg_centre_offset_m,
        )

    def _region(self, pts: np.ndarray) -> np.ndarray:
        """Mask of the points (N, 2) in the base frame that are searched: the passthrough window
        (paper Sec. II-D) and the disc of handle_reach_m around the handle, outside the
        chassis (range >= roi_min_range_m)."""
        p = self.p
        keep = passthrough_mask(
            pts, p.roi_min_range_m, p.roi_max_range_m, p.roi_min_angle_rad, p.roi_max_angle_rad
        )
        if p.handle_reach_m > 0.0 and len(pts):
            near = np.hypot(*(pts - self.handle).T) <= p.handle_reach_m
            if p.exclude_chassis_box:
                hx = 0.5 * rd.BASE_LENGTH_M + p.chassis_margin_m
                hy = 0.5 * rd.BASE_WIDTH_M + p.chassis_margin_m
                outside = (np.abs(pts[:, 0]) > hx) | (np.abs(pts[:, 1]) > hy)
            else:
                outside = np.hypot(pts[:, 0], pts[:, 1]) >= p.roi_min_range_m
            keep |= near & outside
        return keep

    def _update_handle_velocity(self, dt: float) -> None:
        """The handle's velocity in the track frame: a person holding it moves with it."""
        h = self.odom.apply(self.handle.reshape(1, 2))[0]
        if self._handle_odom_prev is not None and dt > 0.0:
            self._handle_vel = (h - self._handle_odom_prev) / dt
        self._handle_odom_prev = h

    def _place(self, xy_odom: np.ndarray) -> tuple[float, bool]:
        """(distance [m] of a track-frame point to the expected place, whether it is within
        handle_reach_m of the handle): where a person holding the handle can be."""
        xy = self._to_base(xy_odom)
        reach = (
            self.p.handle_reach_m > 0.0 and np.hypot(*(xy - self.handle)) <= self.p.handle_reach_m
        )
        return float(np.hypot(*(xy - self.expected))), bool(reach)

    # ------------------------------------------------------------------ states
    def _set_status(self, status: Status, why: str = "") -> None:
        if status != self.status:
            if status == Status.LOST or self.status in (Status.LOST, Status.SEARCHING):
                self._info(f"legs tracker: {self.status.value} -> {status.value}{why}")
            self.status = status

    def _acquire(self, stamp_s: float, dt: float, C: np.ndarray) -> TrackerOutput:
        """No lock (searching, or lost: never final): the person nearest the expected place,
        or within reach of the handle; confirmed over acquire_scans scans. C (N, 2): the
        clusters' centroids in the track frame (furniture removed)."""
        p = self.p
        n = len(C)
        pairs = [
            np.vstack((C[i], C[j]))
            for i in range(n)
            for j in range(i + 1, n)
            if np.hypot(*(C[i] - C[j])) <= p.max_leg_separation_m
        ]
        # one leg-like cluster: legs together (a person standing still), or one hidden. Tried
        # when no pair is where the person can be, not only when the region holds no pair at
        # all: on Willow at (11.0, 40.2) two wall fragments 2.4 m behind the base made a pair
        # and the person standing behind the handle (one merged cluster) was not locked for
        # 28-54 s: the base waits for a lock (alpha_B = 0), the person for the base
        singles = [np.vstack((C[i], C[i])) for i in range(n)]
        kept: list[tuple[float, np.ndarray]] = []  # (distance to expected [m], legs (2, 2))
        for group in (pairs, singles):
            for legs in group:
                d, reach = self._place(legs.mean(0))
                if d <= p.acquire_radius_m or reach:
                    kept.append((d, legs))
            if kept:
                break
        if not kept:
            self._candidate, self._candidate_count = None, 0
            return TrackerOutput(stamp_s, self.status, None)
        _, legs = min(kept, key=lambda c: c[0])
        centre = legs.mean(0)
        if (
            self._candidate is not None
            and np.hypot(*(centre - self._candidate))
            <= p.coherence_threshold_m + p.max_speed_mps * dt
        ):
            self._candidate_count += 1
        else:
            self._candidate_count = 1
        self._candidate = centre
        if self._candidate_count < p.acquire_scans:
            return TrackerOutput(stamp_s, self.status, None)
        # lock (Sigma_H = mean of the legs' centroids, Sec. II-D)
        self.legs = legs.copy()
        self.offset = legs[1] - legs[0]
        self.offset_stamp_s = stamp_s
        self.kf.reset(centre, self._handle_vel if self.odom_known else None)
        self.last_seen_s = stamp_s
        self._candidate, self._candidate_count = None, 0
        self.n_tracks += 1
        self.track_id = self.n_tracks
        self.gait.reset()
        self.follow.reset()
        c_base = self._to_base(centre)
        self._set_status(Status.TRACKING, f" at ({c_base[0]:.2f}, {c_base[1]:.2f}) m")
        return self._output(stamp_s, Status.TRACKING, centre, self.legs, 2)

    def _output(
        self, stamp_s: float, status: Status, person: np.ndarray, legs: np.ndarray, seen: int
    ) -> TrackerOutput:
        """An output with a pose: the track frame's person and legs in the base frame."""
        return TrackerOutput(
            stamp_s, status, self._to_base(person), list(self._to_base(legs)), seen
        )

    def _blind(self, stamp_s: float, dt: float) -> TrackerOutput:
        """A scan that cannot see the person: predict; lost only by the timeout, and only
        when no scan that covers the person came for lost_timeout_s either. The lasers'
        streams may arrive out of step: on a loaded machine the rear laser's scans (the
        person's, slower to process) came > 1 s behind the front laser's, and each lock made
        on a rear scan was lost at the next front scan, its stamp > 1 s past the lock's (up to
        ~50 lock / lost cycles a second on Willow); the covering laser's own scans judge
        coherence in _track."""
        if self.legs is None:
            return TrackerOutput(stamp_s, self.status, None)
        self.kf.predict(dt)
        self.legs = self.legs + self.kf.velocity * dt
        timeout = self.p.lost_timeout_s
        if stamp_s - self.last_seen_s >= timeout and stamp_s - self._covered_at_s >= timeout:
            return self._lose(stamp_s, f" (not seen for {self.p.lost_timeout_s:.2f} s)")
        return self._output(stamp_s, self.status, self.kf.position, self.legs, 0)

    def _track(
        self, stamp_s: float, dt: float, clusters: list[LegCluster], C: np.ndarray
    ) -> TrackerOutput:
        """Locked: associate (paper Sec. II-D) the clusters (C: their centroids in the track
        frame, furniture removed) with the person's legs, filter, check release and gait."""
        p = self.p
        assert self.legs is not None
        W = np.array([c.width_m for c in clusters])
        self.kf.predict(dt)
        pred = self.legs + self.kf.velocity * dt  # both legs move with the person
        coasting_s = max(stamp_s - self.last_seen_s - dt, 0.0)
        legs, n_seen = self._associate(C, W, pred, self.kf.position, coasting_s)
        if legs is None:
            self.legs = pred
            if stamp_s - self.last_seen_s >= p.lost_timeout_s:
                return self._lose(stamp_s, f" (nothing coherent for {p.lost_timeout_s:.2f} s)")
            self._set_status(Status.COASTING)
            # nothing seen: a person who is not seen has more likely slowed (or the robot caught
            # up) than kept their velocity relative to the handle they hold; decay it towards
            # the handle's (zero without odometry: the base frame)
            v_ref = self._handle_vel if self.odom_known else np.zeros(2)
            self.kf.x[2:] = v_ref + (self.kf.x[2:] - v_ref) * p.coast_velocity_decay
            return self._output(stamp_s, Status.COASTING, self.kf.position, pred, 0)
        self.legs = legs
        # Sigma_H = mean of the two legs' centroids (Sec. II-D), then the CV filter
        self.kf.update(legs.mean(0), 1.0 if n_seen == 2 else p.one_leg_meas_std_factor)
        self.last_seen_s = stamp_s
        person = self.kf.position
        d, reach = self._place(person)
        if d > p.release_radius_m and not reach:
            return self._lose(stamp_s, " (left the region around the handle)")
        apart = n_seen == 2 and np.hypot(*(legs[1] - legs[0])) > 1e-9
        if self.odom_known and self.gait.no_gait(
            stamp_s, person, legs[1] - legs[0] if apart else None
        ):
            return self._lose(stamp_s, " (no gait while moving: not a walker)", C, W)
        # the measured legs' place (not Sigma_H: with one cluster seen, Sigma_H slides within
        # half a stride of it, and a post's track moved 0.2 m so) and the handle's odom place
        # this scan (_update_handle_velocity); held odometry (a freeze) stills both
        h = self._handle_odom_prev
        seen = C[self._measured(C, legs)]
        if (
            self.odom_known
            and h is not None
            and len(seen)
            and self.follow.no_follow(stamp_s, seen.mean(axis=0), h)
        ):
            return self._lose(
                stamp_s, " (stays put while the handle moves away: not holding it)", C, W
            )
        self._set_status(Status.TRACKING)
        return self._output(stamp_s, Status.TRACKING, person, legs, n_seen)

    def _one_leg_centre(
        self, visible: np.ndarray, other: np.ndarray, centre: np.ndarray
    ) -> np.ndarray:
        """Sigma_H [m] when only the leg ``visible`` is seen; ``other``: where the last inter-leg
        offset puts the hidden leg; ``centre``: the predicted Sigma_H.

        Sigma_H is the legs' midpoint, so it lies within half their separation of either leg.
        A fresh offset still tells where the hidden leg is; a walking person's offset (along the
        heading) passes through zero a quarter of a gait cycle after its extreme (~0.25 s of a
        ~1 s stride), so after ``one_leg_offset_age_s`` it tells nothing. Then, where on that
        disc is what one leg cannot tell (the other may be behind it, beside it, or in front,
        swinging): the point of the disc of radius |offset| / 2 around the visible leg nearest
        the prediction is the smallest correction the visible leg demands (the estimate
        projected onto its constraint set). In between, the two are blended linearly with the
        offset's age. A standing person with a hidden leg keeps the last offset either way (the
        prediction is then on the circle)."""
        radius = 0.5 * float(np.hypot(*self.offset))
        v = centre - visible
        dist = float(np.hypot(*v))
        nearest = centre.copy() if dist <= radius or dist < 1e-12 else visible + v * (radius / dist)
        tau = self.p.one_leg_offset_age_s
        age = self._stamp_s - self.offset_stamp_s
        w = min(max(1.0 - age / tau, 0.0), 1.0) if tau > 0.0 else 0.0
        return w * 0.5 * (visible + other) + (1.0 - w) * nearest

    def _associate(
        self,
        C: np.ndarray,
        W: np.ndarray,
        pred: np.ndarray,
        centre: np.ndarray,
        coasting_s: float,
    ) -> tuple[np.ndarray | None, int]:
        """The guided person's legs (2, 2) this scan and how many were seen (0, 1, 2).

        pred: the predicted legs (2, 2); centre: the predicted Sigma_H (2,) [m]; coasting_s:
        time unseen before this scan [s] (the person-level gate grows with it).
        """
        p = self.p
        n = len(C)
        if n == 0:
            return None, 0
        # 1. the paper: each leg to the nearest new centroid, one-to-one, within the coherence
        #    threshold (linear_sum_assignment on the distances)
        cost = np.hypot(C[:, None, 0] - pred[None, :, 0], C[:, None, 1] - pred[None, :, 1])
        rows, cols = linear_sum_assignment(cost)
        matched = {
            int(c): int(r)
            for r, c in zip(rows, cols, strict=True)
            if cost[r, c] <= p.coherence_threshold_m
        }
        if len(matched) == 2:
            legs = np.vstack((C[matched[0]], C[matched[1]]))
            if np.hypot(*(legs[1] - legs[0])) <= p.max_leg_separation_m:
                self.offset, self.offset_stamp_s = legs[1] - legs[0], self._stamp_s
                return legs, 2
        # 2. a swinging leg moves up to twice as fast as the body and may leave its gate:
        #    person-level hypotheses (a pair of clusters, or one cluster: both legs merged or one
        #    hidden) whose Sigma_H is within the gate of the predicted Sigma_H, ranked below;
        #    with one coherent leg only the hypotheses that contain it
        gate = p.coherence_threshold_m
        if not matched:
            gate += p.coast_gate_growth_mps * coasting_s
        must = set(matched.values())
        # ranked by (rank, distance of the hypothesis' Sigma_H to the predicted one): rank 0 = two
        # clusters both at least pair_min_width_m wide (two solid legs: their midpoint is the best
        # Sigma_H there is), rank 1 = the rest (a thin fragment in a pair, a merged pair, a hidden
        # leg). By distance alone a one-cluster hypothesis, which can sit anywhere within half a
        # stride of its leg, wins against the pair the person really shows, and the prediction
        # then drifts with it (on the real bag: a second, 18-point leg cluster 0.25 m away left
        # unused for 7 scans). Only an unambiguous pair is preferred: each of its clusters has no
        # solid cluster within max_leg_separation_m but the other (a passer-by's legs next to
        # ours: by distance, as before)
        solid = W >= p.pair_min_width_m
        close = np.hypot(C[:, None, 0] - C[None, :, 0], C[:, None, 1] - C[None, :, 1])
        near = ((close <= p.max_leg_separation_m) & solid[None, :]).sum(1) - solid
        best: tuple[tuple[int, float], np.ndarray, int] | None = None
        for i in range(n):
            for j in range(i, n):
                if must and not ({i, j} & must):
                    continue
                h = self._hypothesis(i, j, C, W, cost, centre, solid, near)
                if h is None:
                    continue
                rank, d, legs, seen = h
                if d <= gate and (best is None or (rank, d) < best[0]):
                    best = ((rank, d), legs, seen)
        if best is None:
            return None, 0
        _, legs, seen = best
        if seen == 2 and np.hypot(*(legs[1] - legs[0])) > 1e-9:
            self.offset, self.offset_stamp_s = legs[1] - legs[0], self._stamp_s
        return legs, seen

    def _hypothesis(
        self,
        i: int,
        j: int,
        C: np.ndarray,
        W: np.ndarray,
        cost: np.ndarray,
        centre: np.ndarray,
        solid: np.ndarray,
        near: np.ndarray,
    ) -> tuple[int, float, np.ndarray, int] | None:
        """The person-level hypothesis of clusters i and j (i == j: one cluster) for
        :meth:`_associate`: (rank, distance of its Sigma_H to the predicted ``centre`` [m], the
        legs (2, 2), legs seen), or None when the pair is too far apart to be one person."""
        p = self.p
        if j > i:
            if np.hypot(*(C[i] - C[j])) > p.max_leg_separation_m:
                return None
            # slot order: slot 0 takes the cluster nearer its prediction
            a, b = (j, i) if cost[i, 0] + cost[j, 1] > cost[j, 0] + cost[i, 1] else (i, j)
            legs = np.vstack((C[a], C[b]))
            rank = 0 if solid[i] and solid[j] and near[i] + near[j] == 2 else 1
            return rank, float(np.hypot(*(legs.mean(0) - centre))), legs, 2
        if W[i] >= p.merged_legs_min_width_m:
            legs = np.vstack((C[i], C[i]))  # both legs in one cluster
            return 1, float(np.hypot(*(legs.mean(0) - centre))), legs, 2
        # gated (and ranked) as the paper's leg-level coherence: the visible leg with the last
        # inter-leg offset, i.e. the leg near the predicted place of its slot; Sigma_H is then
        # estimated from the visible leg alone (_one_leg_centre)
        slot = 0 if cost[i, 0] <= cost[i, 1] else 1
        other = C[i] + (self.offset if slot == 0 else -self.offset)
        d = float(np.hypot(*(0.5 * (C[i] + other) - centre)))
        z = self._one_leg_centre(C[i], other, centre)
        legs = np.empty((2, 2))
        legs[slot], legs[1 - slot] = C[i], 2.0 * z - C[i]  # their midpoint is z
        return 1, d, legs, 1

    @staticmethod
    def _measured(C: np.ndarray, legs: np.ndarray) -> np.ndarray:
        """Mask of the clusters (centroids C (N, 2)) that are the track's legs (2, 2) this
        scan: the associated ones (a hidden leg is an estimate, not a cluster)."""
        if not len(C):
            return np.zeros(0, dtype=bool)
        d = np.hypot(C[:, None, 0] - legs[None, :, 0], C[:, None, 1] - legs[None, :, 1])
        return d.min(axis=1) <= 1e-9

    def _lose(
        self,
        stamp_s: float,
        why: str,
        C: np.ndarray | None = None,
        W: np.ndarray | None = None,
    ) -> TrackerOutput:
        """Let the track go. C, W: this scan's cluster centroids (track frame) and widths [m]
        when a rejection rule let it go (no person): the clusters it holds are remembered as
        static (StaticMap.remember), so the search does not take them again at once (on
        Willow, seed 11, a table leg let go for lack of gait was locked again 0.07 s later)."""
        if C is not None and W is not None and self.legs is not None and len(C):
            held = self._measured(C, self.legs)
            for c, w in zip(C[held], W[held], strict=True):
                self.static.remember(stamp_s, c, 0.5 * float(w) + self.p.leg_centre_offset_m)
        self.legs = None
        self.track_id = 0
        self._candidate, self._candidate_count = None, 0
        self._set_status(Status.LOST, why)
        return TrackerOutput(stamp_s, Status.LOST, None)
