"""The move_base-like navigation core (paper Sec. II-E): goal in, X_B_targets out.

State machine (actionlib_msgs/GoalStatus codes): no goal -> ACTIVE on a valid goal; ACTIVE ->
SUCCEEDED within the goal tolerance, -> ABORTED (with the reason as text) when the goal is
unusable (bad numbers, unknown frame, off the map, inside an obstacle) or no path is found for
``planner_patience_s`` (a blocked corridor) twice: after the first, once per goal, the laser
marks are cleared (move_base's clear-costmap recovery). A new goal pre-empts the current one.

Each control cycle (:meth:`NavigationPlanner.step`):
1. the scans received since the last cycle clear (ray tracing) and mark the obstacle layer;
   points on the guided person behind the handle and on the robot itself are not obstacles,
   points of tracked moving obstacles are not marked (the local planner predicts them);
2. the global path is (re)planned when there is none, at ``planner_frequency_hz`` and at once
   when the footprint check finds it blocked ahead; every path is verified with the whole
   guided system's footprint (base, arm, trailing person: footprint.py) and repaired by
   replanning around colliding poses;
3. the timed elastic band optimises the next ``horizon_m`` of the path (warm-started) and its
   poses are X_B_targets, which the human guidance (Algorithm 1, lines 1-6) walks through.
"""

from __future__ import annotations

import logging
import math
import threading
from dataclasses import dataclass, field

import numpy as np

from adaptive_guide.geometry import Pose2D, wrap_angle
from adaptive_guide.navigation.costmap import (
    INSCRIBED,
    LETHAL,
    MAX_NON_OBSTACLE,
    Costmap,
    CostmapParams,
)
from adaptive_guide.navigation.footprint import (
    FootprintParams,
    GuidedFootprint,
    blend_headings,
    counted_collisions,
    path_headings,
    resample_path,
)
from adaptive_guide.navigation.global_planner import GlobalPlannerParams, GridPlanner, NoPathError
from adaptive_guide.navigation.map_io import OccupancyMap
from adaptive_guide.navigation.people import PeopleParams, PeopleTracker, PredictedPerson
from adaptive_guide.navigation.teb import Band, DynamicObstacle, TebParams, TebPlanner
from adaptive_guide.navigation.ttc_guard import GuardDecision, GuardParams, TtcGuard
from adaptive_guide.params import param

log = logging.getLogger("adaptive_guide.navigation")

# actionlib_msgs/GoalStatus codes the planner reports (it has no cancel: a new goal pre-empts)
ACTIVE, SUCCEEDED, ABORTED = 1, 3, 4

#: the base's past path kept for the trailing points (>= D2 + D3 with margin) [m]
HISTORY_LENGTH_M = 3.0
#: laser points straight behind the base count as the person from this far in front of the
#: base's rear edge [m] (the person steps where the handle was)
BEHIND_MARGIN_M = 0.1
#: moving-obstacle candidates are laser points farther than this from static map obstacles
#: [cells] (points on walls are not tracked)
STATIC_NEIGHBOURHOOD_CELLS = 2
#: a static person closer than the footprint's inscribed radius + their body + this to the
#: blocked path is in the way: wait for them instead of aborting [m]
PERSON_BLOCK_MARGIN_M = 0.3
#: a hold latched on a moving person's cells (_local_plan) is judged anew after this long, so
#: a person who keeps walking about near the band cannot hold the robot for good [s]
CELLS_HOLD_MAX_S = 4.0


@dataclass(frozen=True)
class NavigationParams:
    """config/obstacle_avoidance.yaml (all SI units)."""

    odom_frame: str = "odom"  # global frame without a map (a window around the start)
    base_frame: str = "base_link"
    targets_frame: str = "odom"  # X_B_targets for the human guidance (it works in odom)
    use_map: bool = True  # use /map when one arrives (its frame is then the global frame)
    map_wait_s: float = param(10.0, lo=0.0, hi=600.0)  # no /map by then: lasers-only window
    # no tf map -> odom (no localisation running): treat map as odom (the emulator's case)
    map_equals_odom_fallback: bool = True
    tf_timeout_s: float = param(0.05, lo=0.0, hi=5.0)  # per tf lookup (scan stamps, then latest)
    tf_cache_s: float = param(10.0, lo=0.5, hi=600.0)  # the node's tf buffer length
    scan_topics: list[str] = param(["/scan_front", "/scan_rear"])
    controller_frequency_hz: float = param(10.0, lo=0.5, hi=100.0)
    planner_frequency_hz: float = param(1.0, lo=0.0, hi=50.0)  # 0: only on goal / blocked
    planner_patience_s: float = param(3.0, lo=0.0, hi=120.0)  # replan this long, then abort
    # ... but first, once per goal, clear the laser marks and replan for another patience
    # (move_base's clear-costmap recovery): marks that no ray clears any more (behind the
    # person, in the base's blind spots) can close a way for good; the next scans mark again
    # what is really there. (Made for Willow seed 11 goal 15, aborted in a clear corridor;
    # the cause there proved to be the repair at the goal's pose, fixed in _plan_global.)
    clear_marks_recovery: bool = True
    costmap_publish_frequency_hz: float = param(1.0, lo=0.0, hi=50.0)
    xy_goal_tolerance_m: float = param(0.20, lo=0.01, hi=5.0)
    yaw_goal_tolerance_rad: float = param(math.pi, lo=0.0, hi=math.pi)  # pi: ignore yaw
    path_spacing_m: float = param(0.05, lo=0.01, hi=1.0)  # footprint check spacing
    heading_lookahead_m: float = param(0.30, lo=0.0, hi=5.0)  # path tangent smoothing
    # the path's yaw turns from the robot's own yaw to the tangent over this arc [m]: the band
    # starts at the robot's pose and turns while it drives, so a tangent taken at once (an
    # in-place turn) swung the base's corners into a wall it stood beside, every replan failed
    # and the walk stood still (Willow, seed 11)
    heading_blend_m: float = param(1.0, lo=0.0, hi=10.0)
    # within this of the robot a path or band pose in collision counts only if deeper in than
    # the robot is now, by more than the tolerance (footprint.counted_collisions): a base beside
    # a wall must pass near it to leave; repairs there make cells costly, not blocked [m]
    escape_zone_m: float = param(0.3, lo=0.0, hi=2.0)
    escape_tolerance_m: float = param(0.02, lo=0.0, hi=0.5)
    # ... and, when the robot itself is in collision, on its way out up to this far [m]
    escape_max_m: float = param(1.0, lo=0.0, hi=5.0)
    # the cells under the bare base are no obstacle while it stands on them (costmap_2d's
    # footprint_clearing_enabled, here for the map too: Costmap.set_footprint_cleared)
    footprint_clearing: bool = True
    blocked_check_distance_m: float = param(4.0, lo=0.0, hi=100.0)
    max_repairs: int = param(4, lo=0, hi=50)
    repair_radius_m: float = param(0.10, lo=0.0, hi=2.0)
    # laser points within this radius of the handle or the person (on the base's past path at
    # D2, D2 + D3) are the guided person, not obstacles
    person_filter_radius_m: float = param(0.7, lo=0.0, hi=5.0)
    # the tracked person (/human_pose, legs_tracker): laser points this close are not obstacles
    human_filter_radius_m: float = param(0.5, lo=0.0, hi=5.0)
    human_pose_timeout_s: float = param(0.5, lo=0.0, hi=10.0)
    scan_timeout_s: float = param(0.5, lo=0.0, hi=10.0)  # older scans are ignored
    # a person standing still this long becomes a static obstacle (marked, planned around) [s]
    people_patience_s: float = param(3.0, lo=0.0, hi=600.0)
    # moving people's predicted corridors in the global plan (a "passing" layer, as
    # social_navigation_layers): for each person within people_path_range_m, the discs they
    # sweep over people_path_horizon_s, widened by the base's inscribed radius and
    # people_path_margin_m, get at least people_path_cost (never lethal: a path may still cross
    # them where there is no other way), so the global path steps aside early (0: off); only
    # the people who walk toward the robot on a line passing near it (head-on, overtaking)
    people_path_cost: int = param(150, lo=0, hi=252)
    people_path_horizon_s: float = param(8.0, lo=0.0, hi=30.0)
    people_path_margin_m: float = param(0.2, lo=0.0, hi=5.0)
    people_path_range_m: float = param(12.0, lo=0.0, hi=100.0)
    # ... only for people walking toward the robot on a line within this of it [m]
    people_path_lateral_m: float = param(2.0, lo=0.0, hi=100.0)
    # yield (hold) when the band's people clearance (base, arm, person to the inflated
    # predicted discs) is below this within yield_horizon_s; go on above it + the margin
    yield_clearance_m: float = param(0.1, lo=-1.0, hi=2.0)
    yield_resume_margin_m: float = param(0.1, lo=0.0, hi=2.0)
    yield_horizon_s: float = param(4.0, lo=0.0, hi=60.0)
    # ... when the band has violated it this long (the band gets a few cycles to sidestep) [s]
    yield_after_s: float = param(0.3, lo=0.0, hi=10.0)
    footprint: FootprintParams = field(default_factory=FootprintParams)
    costmap: CostmapParams = field(default_factory=CostmapParams)
    global_planner: GlobalPlannerParams = field(default_factory=GlobalPlannerParams)
    local_planner: TebParams = field(default_factory=TebParams)
    people: PeopleParams = field(default_factory=PeopleParams)
    guard: GuardParams = field(default_factory=GuardParams)


@dataclass
class Scan:
    """One laser scan already placed in the global frame."""

    stamp_s: float
    sensor_xy: np.ndarray
    end_xy: np.ndarray
    is_hit: np.ndarray
    source: str | None = None  # the laser's frame (None: a source of its own)


@dataclass(frozen=True)
class ScanStats:
    """The last cycle's scans (for the node's log: a cycle lagging under load takes many)."""

    count: int = 0
    span_s: float = 0.0  # newest minus oldest stamp [s]
    late: int = 0  # older than a scan the people tracker had already used (out of sequence)


@dataclass
class StepResult:
    status: int | None  # None: no goal yet
    text: str
    targets: np.ndarray  # (K, 3) X_B_targets in the global frame (empty: hold position)
    target_times_s: np.ndarray
    global_plan: np.ndarray | None  # (M, 3) when newly planned, else None
    band: Band | None = None
    # a hold (_hold, _hold_here): the base must stand, not be pushed on by the guided person
    # (the node publishes it on /obstacle_avoidance/hold while ACTIVE; base_admittance brakes)
    hold: bool = False


def scan_points(
    sensor_pose: tuple[float, float, float],
    ranges: np.ndarray,
    angle_min: float,
    angle_increment: float,
    range_min: float,
    range_max: float,
    far_m: float,
) -> tuple[np.ndarray, np.ndarray]:
    """A LaserScan in the global frame: (end points (N, 2), is_hit (N,)). No-return rays
    (inf or >= range_max) end at ``far_m`` and only clear; NaN and < range_min rays are dropped."""
    r = np.asarray(ranges, dtype=float)
    ang = angle_min + angle_increment * np.arange(len(r)) + sensor_pose[2]
    hit = np.isfinite(r) & (r >= range_min) & (r < range_max)
    free = np.isposinf(r) | (np.isfinite(r) & (r >= range_max))
    keep = hit | free
    rr = np.where(hit, r, max(far_m, 0.0))[keep]
    a = ang[keep]
    ends = np.column_stack([sensor_pose[0] + rr * np.cos(a), sensor_pose[1] + rr * np.sin(a)])
    return ends, hit[keep]


class NavigationPlanner:
    """ROS-free core behind nodes/obstacle_avoidance (see the module doc)."""

    def __init__(self, params: NavigationParams | None = None):
        self.p = params or NavigationParams()
        self.fp = GuidedFootprint(self.p.footprint)
        self.grid = GridPlanner(self.p.global_planner)
        cx, cr = self.fp.base_circles(self.p.local_planner.n_base_circles)
        fpp = self.p.footprint
        self.teb = TebPlanner(
            self.p.local_planner,
            cx,
            cr,
            self.fp.person_radius_m,
            fpp.handle_distance_m + fpp.person_distance_m,
            self.fp.arm_radius_m,
            fpp.handle_distance_m,
        )
        self.tracker = PeopleTracker(self.p.people, self.p.people_patience_s)
        fp = self.fp
        self.guard = TtcGuard(
            self.p.guard, fp.half_length_m, fp.half_width_m, fp.arm_radius_m, fp.person_radius_m
        )
        self.guard_decision = GuardDecision(False, math.inf, None, None, "")
        self.yielding_to: int | None = None  # the person the planner yields to (holding)
        self._last_path: np.ndarray | None = None  # the last valid path before it was blocked
        self._violated_since: float | None = None  # the band violates the people clearance
        self._on_obstacles = False  # the base stood on obstacle cells in the last cycle
        self._recovered = False  # the clear-marks recovery was done for this goal
        # a moving person whose cells the band met, and since when [s]: held for while near
        # the band (_local_plan)
        self._cells_person: tuple[int, float] | None = None
        self.costmap: Costmap | None = None
        self.scans: list[Scan] = []
        # add_scan (the node's scan callbacks) takes only this lock, never the node core's:
        # a callback that waited for a long cycle let rospy drop the scans queued behind it
        self._scans_lock = threading.Lock()
        self.scan_stats = ScanStats()
        self.goal: np.ndarray | None = None
        self.goal_id = 0
        self.status: int | None = None
        self.text = ""
        self.path: np.ndarray | None = None  # (M, 3) global path
        self.last_plan_s = -math.inf
        self.last_valid_plan_s = -math.inf
        self.goal_since_s = 0.0
        self.history: list[np.ndarray] = []
        self.human: tuple[float, np.ndarray] | None = None  # (stamp, xy in the global frame)
        self._now = 0.0

    # ------------------------------------------------------------------ inputs
    def set_map(self, m: OccupancyMap) -> None:
        """(Re)build the costmap on a new static map (obstacle marks are dropped)."""
        self.costmap = Costmap.from_map(self.p.costmap, self.fp.inscribed_radius_m, m)
        self.path = None

    @property
    def global_frame(self) -> str | None:
        return None if self.costmap is None else self.costmap.frame_id

    def ensure_window(self, x: float, y: float, frame: str) -> None:
        """Without a map: a costmap window centred on (x, y) in ``frame`` (created once; the
        node core then grows or rolls it with Costmap.hold)."""
        if self.costmap is None:
            self.costmap = Costmap.window(self.p.costmap, self.fp.inscribed_radius_m, x, y, frame)

    def add_scan(
        self,
        stamp_s: float,
        sensor_pose,
        ranges,
        angle_min,
        angle_increment,
        range_min,
        range_max,
        source: str | None = None,
    ) -> None:
        """A scan [m, rad] from the laser ``source`` (its frame; None: a laser of its own) at
        ``sensor_pose`` (global frame) at ``stamp_s`` [s], kept for the next cycle. Thread-safe
        without the caller's lock (see _scans_lock)."""
        far = self.p.costmap.raytrace_range_m + self.p.path_spacing_m
        ends, hit = scan_points(
            sensor_pose, ranges, angle_min, angle_increment, range_min, range_max, far
        )
        scan = Scan(stamp_s, np.asarray(sensor_pose[:2], float), ends, hit, source)
        with self._scans_lock:
            self.scans.append(scan)

    def set_goal(
        self, now_s: float, x: float, y: float, yaw: float, frame_error: str | None = None
    ) -> tuple[int, str]:
        """A new goal (pre-empts the old one). Returns (status, text)."""
        self.goal_id += 1
        self.goal = None
        self.path = None
        self.teb.reset()
        self.goal_since_s = now_s
        self.last_valid_plan_s = now_s
        self.guard.reset()
        self.yielding_to = None
        self._violated_since = None
        self._cells_person = None
        self._last_path = None
        self._recovered = False
        if frame_error:
            return self._abort(f"goal rejected: {frame_error}")
        if not all(math.isfinite(v) for v in (x, y, yaw)):
            return self._abort("goal rejected: non-finite pose")
        if self.costmap is None:
            return self._abort("goal rejected: no map/costmap yet")
        cm = self.costmap
        cell = cm.world_to_cell(np.array([[x, y]]))
        if not cm.in_bounds(cell)[0]:
            return self._abort(f"goal rejected: ({x:.2f}, {y:.2f}) is off the map")
        c = int(cm.cost[cell[0, 1], cell[0, 0]])
        if c == LETHAL:
            return self._abort(f"goal rejected: ({x:.2f}, {y:.2f}) is inside an obstacle")
        if c == INSCRIBED:
            return self._abort(
                f"goal rejected: ({x:.2f}, {y:.2f}) is closer to an obstacle than the "
                f"footprint's inscribed radius {self.fp.inscribed_radius_m:.2f} m"
            )
        self.goal = np.array([x, y, wrap_angle(yaw, trig=True)])
        self.status, self.text = ACTIVE, f"goal {self.goal_id} active"
        log.info("goal %d accepted: (%.2f, %.2f, %.2f)", self.goal_id, x, y, yaw)
        return self.status, self.text

    def abort(self, reason: str) -> tuple[int, str]:
        """End the current goal as ABORTED with ``reason`` (e.g. the node core's lasers-only
        window can no longer hold the robot and the goal). Returns (status, text)."""
        return self._abort(reason)

    def _abort(self, reason: str) -> tuple[int, str]:
        self.status, self.text = ABORTED, reason
        self.goal = None
        self.path = None
        self._cells_person = None
        self.teb.reset()
        log.warning("goal %d aborted: %s", self.goal_id, reason)
        return self.status, self.text

    # ------------------------------------------------------------------ perception
    def set_human_position(self, stamp_s: float, x: float, y: float) -> None:
        """The guided person's tracked position (Σ_H, in the global frame) [m]."""
        if math.isfinite(x) and math.isfinite(y):
            self.human = (stamp_s, np.array([x, y]))

    def _update_history(self, robot: np.ndarray) -> None:
        """The base's past positions (every path_spacing_m, the last 3 m): where the handle and
        the person are (Algorithm 1 puts X_EE_des and X_H_des on this history)."""
        if not self.history or np.hypot(*(robot[:2] - self.history[-1])) >= self.p.path_spacing_m:
            self.history.append(robot[:2].copy())
            keep = int(HISTORY_LENGTH_M / self.p.path_spacing_m) + 1
            del self.history[:-keep]

    def trailing_points(self, robot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(handle, person) positions [m] behind the base, on its own past path (a straight
        line behind the base where the history is too short)."""
        ext, hi, qi = self._trailing(robot)
        return ext[hi], ext[qi]

    def _trailing(self, robot: np.ndarray) -> tuple[np.ndarray, int, int]:
        """The base's past path (with a straight tail behind it) and the indices of the
        handle (D2) and person (D2 + D3) points on it (footprint.trailing_indices)."""
        hist = [h for h in self.history if np.hypot(*(h - robot[:2])) > 1e-9]
        xy = np.vstack([*hist, robot[:2]])
        if len(xy) >= 2:
            d = xy[1] - xy[0]
            yaw0 = math.atan2(d[1], d[0])
        else:
            yaw0 = float(robot[2])
        ext, hi, qi = self.fp.trailing_indices(xy, yaw0, self.p.path_spacing_m)
        return ext, int(hi[-1]), int(qi[-1])

    def _trailing_motion(self, robot: np.ndarray, robot_vel: np.ndarray) -> tuple:
        """(handle xy, handle velocity, person xy, person velocity) for the TTC guard [m, m/s].

        The handle and the person follow the base on its own past path (Algorithm 1, lines
        7-22), so while walking they move at the base's speed along that path's tangent at
        their place. This is steadier than differencing the trailing points between cycles
        (they jump by path_spacing_m whenever the history gains a point). The person is at a
        fresh Σ_H (/human_pose) when there is one, else on the path."""
        ext, hi, qi = self._trailing(robot)
        speed = float(np.hypot(robot_vel[0], robot_vel[1]))

        def vel(i: int) -> tuple[float, float]:
            d = ext[min(i + 1, len(ext) - 1)] - ext[max(min(i, len(ext) - 2), 0)]
            n = float(np.hypot(*d))
            return (0.0, 0.0) if n < 1e-9 else (speed * d[0] / n, speed * d[1] / n)

        person = ext[qi]
        if self.human is not None and self._now - self.human[0] <= self.p.human_pose_timeout_s:
            person = self.human[1]
        return tuple(ext[hi]), vel(hi), tuple(person), vel(qi)

    def _person_mask(self, pts: np.ndarray, robot: np.ndarray) -> np.ndarray:
        """Points on the robot body, the handle or the guided person (on the base's past path at
        D2 and D2 + D3 behind it, or straight behind the base)."""
        c, s = math.cos(robot[2]), math.sin(robot[2])
        d = pts - robot[:2]
        bx = c * d[:, 0] + s * d[:, 1]
        by = -s * d[:, 0] + c * d[:, 1]
        fp = self.fp
        body = (np.abs(bx) <= fp.half_length_m) & (np.abs(by) <= fp.half_width_m)
        handle, person = self.trailing_points(robot)
        r = self.p.person_filter_radius_m
        near = (np.hypot(*(pts - person).T) <= r) | (np.hypot(*(pts - handle).T) <= r)
        # straight behind the base as well (the person steps where the handle was)
        hx = -self.p.footprint.handle_distance_m - 0.5 * self.p.footprint.person_distance_m
        behind = (bx < -fp.half_length_m + BEHIND_MARGIN_M) & (np.hypot(bx - hx, by) <= r)
        mask = body | near | behind
        if self.human is not None and self._now - self.human[0] <= self.p.human_pose_timeout_s:
            mask |= np.hypot(*(pts - self.human[1]).T) <= self.p.human_filter_radius_m
        return mask

    def _process_scans(self, now_s: float, robot: np.ndarray) -> None:
        """The scans received since the last cycle, oldest first, one at a time: each feeds
        the people tracker with its own stamp and laser position; the newest of each laser
        then clears and marks the costmap (the points of confirmed moving people unmarked).

        Merging a cycle's scans under one stamp smeared a walking leg over the scans' time
        span (a node lagging under load merges more of them), and the people vanished from the
        tracker. The costmap takes each laser's newest scan only (costmap_2d's observation
        buffer with its default observation_keep_time 0): its ray tracing costs ~5-15 ms a
        scan, so a lagging cycle that traced all of them (up to 25) lagged more."""
        cm = self.costmap
        with self._scans_lock:
            pending, self.scans = self.scans, []
        scans = sorted(
            (s for s in pending if now_s - s.stamp_s <= self.p.scan_timeout_s),
            key=lambda s: s.stamp_s,
        )
        if cm is None:
            return
        cm.expire(now_s)
        self.scan_stats = ScanStats(
            len(scans),
            scans[-1].stamp_s - scans[0].stamp_s if scans else 0.0,
            sum(s.stamp_s < self.tracker.last_stamp_s for s in scans),
        )
        if not scans:
            return
        # candidates for moving obstacles: not on the static map (2 cells around it)
        near_static_grid = _dilate(cm.static == LETHAL, STATIC_NEIGHBOURHOOD_CELLS)
        newest = {s.source: i for i, s in enumerate(scans) if s.source is not None}
        for i, s in enumerate(scans):
            pts = s.end_xy[s.is_hit]
            own = self._person_mask(pts, robot) if len(pts) else np.zeros(0, bool)
            near_static = np.zeros(len(pts), dtype=bool)
            if len(pts):
                cells = cm.world_to_cell(pts)
                inb = cm.in_bounds(cells)
                near_static[inb] = near_static_grid[cells[inb, 1], cells[inb, 0]]
            cand = ~own & ~near_static
            # people: the points of confirmed moving people are not marked (the band predicts
            # them); standing still for people_patience_s they are marked again (people.py)
            moving = np.zeros(len(pts), dtype=bool)
            moving[cand] = self.tracker.update(pts[cand], s.stamp_s, s.sensor_xy)
            if s.source is not None and newest[s.source] != i:
                continue
            mark = np.zeros(len(s.end_xy), dtype=bool)
            mark[s.is_hit] = ~own & ~moving
            cm.update_scan(s.sensor_xy, s.end_xy, s.is_hit, s.stamp_s, mark)

    def people(self, now_s: float) -> list[PredictedPerson]:
        """The tracked people predicted to ``now_s`` [s], in the global frame (contract 1):
        never the guided person (her points are not candidates, see _person_mask, and no
        person within human_filter_radius_m of a fresh Σ_H is listed); static ones flagged."""
        out = self.tracker.people(now_s)
        if self.human is not None and now_s - self.human[0] <= self.p.human_pose_timeout_s:
            hx, hy = self.human[1]
            r = self.p.human_filter_radius_m
            out = [q for q in out if math.hypot(q.x - hx, q.y - hy) > r]
        return out

    # ------------------------------------------------------------------ planning
    def _plan_global(self, robot: np.ndarray) -> np.ndarray:
        """A verified global path (M, 3) from the robot to the goal, or :class:`NoPathError`."""
        cm = self.costmap
        cost = cm.cost.copy()
        self._mark_people_paths(cost, robot)
        res = cm.resolution_m
        start = tuple(int(v) for v in cm.world_to_cell(robot[None, :2])[0])
        goal = tuple(int(v) for v in cm.world_to_cell(self.goal[None, :2])[0])
        if not cm.in_bounds(np.array([start]))[0]:
            raise NoPathError("the robot is off the costmap")
        # first a plan that keeps the base off the guided person (the next grid, if any): a
        # goal behind the robot (a U-turn) otherwise gets a path straight through the person
        # standing behind it, and the base drove through them (the emulator has no contact
        # between the two): now it goes round them where there is room, and plans as before
        # where there is none (a passage too narrow to pass them)
        costs = [c for c in (self._with_guided_person(cost, robot), cost) if c is not None]
        # the robot may stand closer to a wall than its inscribed radius: free its own disc
        # (the highest traversable cost keeps the planner off such cells elsewhere)
        rr = int(math.ceil(self.fp.inscribed_radius_m / res))
        r0, r1 = max(0, start[1] - rr), min(cm.height, start[1] + rr + 1)
        c0, c1 = max(0, start[0] - rr), min(cm.width, start[0] + rr + 1)
        for c in costs:
            sub = c[r0:r1, c0:c1]
            sub[sub == INSCRIBED] = MAX_NON_OBSTACLE
        tree = cm.obstacle_tree
        # (off the grid: the first plan raises before any repair)
        goal_in = bool(cm.in_bounds(np.array([goal]))[0])
        goal_costs = [int(c[goal[1], goal[0]]) if goal_in else 0 for c in costs]
        for _attempt in range(self.p.max_repairs + 1):
            for k, c in enumerate(costs):
                try:
                    gp = self.grid.plan(c, start, goal, res)
                    break
                except NoPathError:
                    if k == len(costs) - 1:
                        raise
            xy = cm.cell_to_world(gp.cells)
            xy[0] = robot[:2]
            xy[-1] = self.goal[:2]
            xy = resample_path(xy, self.p.path_spacing_m)
            yaw = blend_headings(
                xy,
                path_headings(xy, self.p.heading_lookahead_m, self.p.path_spacing_m),
                float(robot[2]),
                self.p.heading_blend_m,
            )
            if len(yaw):
                yaw[-1] = self.goal[2] if self.p.yaw_goal_tolerance_rad < math.pi else yaw[-1]
            poses = np.column_stack([xy, yaw])
            clear = self.fp.clearance(
                poses, tree, self.p.path_spacing_m, trailing_yaw0=robot[2], check_tail=False
            )
            # the first pose is the robot where it is; near it only a pose deeper in than the
            # robot counts (counted_collisions)
            bad = self._counted(xy, clear)
            if bad.size == 0:
                return poses
            self._repair(costs, cm.world_to_cell(xy[bad]), start, goal, bool(clear[0] < 0.0))
            # nor the goal cell: the path must end there (a repair around poses near the goal
            # blocked it: "goal is inside an obstacle" for a goal that was not)
            for c, g0 in zip(costs, goal_costs, strict=True):
                c[goal[1], goal[0]] = g0
        raise NoPathError("no path keeps the whole guided system (base, arm, person) clear")

    def _repair(
        self, costs: list[np.ndarray], rep: np.ndarray, start: tuple, goal: tuple, stuck: bool
    ) -> None:
        """Raise the cost of the cells within repair_radius_m of the colliding poses' cells
        ``rep`` (K, 2) in every plan grid of ``costs``: blocked (INSCRIBED), but only costly
        (MAX_NON_OBSTACLE) within the escape zone of the start (``stuck``: the robot is in
        collision itself, then up to escape_max_m) and of the goal."""
        cm, p = self.costmap, self.p
        res = cm.resolution_m
        rc = int(math.ceil(p.repair_radius_m / res))
        zone_m = p.repair_radius_m + (
            max(p.escape_zone_m, p.escape_max_m) if stuck else p.escape_zone_m
        )
        goal_zone_m = p.escape_zone_m + p.repair_radius_m
        for dc in range(-rc, rc + 1):
            for dr in range(-rc, rc + 1):
                cc = np.clip(rep[:, 0] + dc, 0, cm.width - 1)
                rw = np.clip(rep[:, 1] + dr, 0, cm.height - 1)
                # blocked cells in the escape zone sealed the start (every plan, and every later
                # goal, "unreachable"); round the goal they sealed it when the pose at the goal
                # touched a wall
                near = (np.hypot(cc - start[0], rw - start[1]) * res <= zone_m) | (
                    np.hypot(cc - goal[0], rw - goal[1]) * res <= goal_zone_m
                )
                level = np.where(near, MAX_NON_OBSTACLE, INSCRIBED).astype(np.uint8)
                for c in costs:
                    c[rw, cc] = np.maximum(c[rw, cc], level)

    def _counted(self, xy: np.ndarray, clear: np.ndarray) -> np.ndarray:
        """The poses (from 1 on) of a path or band from the robot whose collision counts
        (footprint.counted_collisions with the escape parameters)."""
        p = self.p
        return counted_collisions(xy, clear, p.escape_zone_m, p.escape_tolerance_m, p.escape_max_m)

    def _with_guided_person(self, cost: np.ndarray, robot: np.ndarray) -> np.ndarray | None:
        """A copy of ``cost`` (the global plan's) with the fresh guided person's disc not
        traversable for the base: cells within the person's radius + the base's inscribed
        radius of Σ_H at INSCRIBED (at least). None without a fresh Σ_H or when the person
        stands within that distance of the robot (pressed against the base: the robot's own
        disc is freed anyway, and a plan must leave from where it is)."""
        if self.human is None or self._now - self.human[0] > self.p.human_pose_timeout_s:
            return None
        cm = self.costmap
        hx, hy = self.human[1]
        reach = self.fp.person_radius_m + self.fp.inscribed_radius_m  # [m]
        if math.hypot(hx - robot[0], hy - robot[1]) <= reach:
            return None
        (c0, r0), (c1, r1) = cm.world_to_cell(np.array([[hx - reach, hy - reach],
                                                        [hx + reach, hy + reach]]))  # fmt: skip
        c0, r0 = max(c0, 0), max(r0, 0)
        c1, r1 = min(c1, cm.width - 1), min(r1, cm.height - 1)
        if c1 < c0 or r1 < r0:
            return None  # off the grid
        rows, cols = np.mgrid[r0 : r1 + 1, c0 : c1 + 1]
        xy = cm.cell_to_world(np.column_stack([cols.ravel(), rows.ravel()]))
        inside = np.hypot(xy[:, 0] - hx, xy[:, 1] - hy) <= reach
        out = cost.copy()
        sub = out[r0 : r1 + 1, c0 : c1 + 1].reshape(-1)
        sub[inside] = np.maximum(sub[inside], INSCRIBED)
        out[r0 : r1 + 1, c0 : c1 + 1] = sub.reshape(rows.shape)
        return out

    def _mark_people_paths(self, cost: np.ndarray, robot: np.ndarray) -> None:
        """Raise ``cost`` (the global plan's copy of the costmap) to people_path_cost along each
        moving person's predicted corridor (params: the "passing" layer). Static people are in
        the costmap already; the costmap itself is not changed."""
        p = self.p
        if p.people_path_cost <= 0 or p.people_path_horizon_s <= 0.0:
            return
        cm = self.costmap
        res = cm.resolution_m
        widen = self.fp.inscribed_radius_m + p.people_path_margin_m
        level = np.uint8(min(p.people_path_cost, MAX_NON_OBSTACLE))
        step_s = max(0.5 * res / 1.5, 0.1)  # discs closer than their radius at walking speeds
        for q in self.people(self._now):
            if q.static or math.hypot(q.x - robot[0], q.y - robot[1]) > p.people_path_range_m:
                continue
            if not self._passes_near(q, robot):
                continue
            ahead = self._now - q.stamp_s
            for t in np.arange(0.0, p.people_path_horizon_s + 1e-9, step_s):
                x, y, r = q.at(ahead + t)
                if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(r)):
                    break
                rad = r + widen
                (c0, r0), (c1, r1) = cm.world_to_cell(
                    np.array([[x - rad, y - rad], [x + rad, y + rad]])
                )
                c0, r0 = max(int(c0), 0), max(int(r0), 0)
                c1, r1 = min(int(c1) + 1, cm.width), min(int(r1) + 1, cm.height)
                if c0 >= c1 or r0 >= r1:
                    continue
                cc, rr = np.meshgrid(np.arange(c0, c1), np.arange(r0, r1))
                centres = cm.cell_to_world(np.column_stack([cc.ravel(), rr.ravel()]))
                inside = (np.hypot(centres[:, 0] - x, centres[:, 1] - y) <= rad).reshape(cc.shape)
                sub = cost[r0:r1, c0:c1]
                raise_ = inside & (sub < level)
                sub[raise_] = level

    def _passes_near(self, q, robot: np.ndarray) -> bool:
        """Does person ``q`` walk toward the robot, on a line that passes within
        people_path_lateral_m of it (head-on, overtaking)? Only their corridors move the global
        path: a crossing line cannot be planned around (the band times the crossing), and
        marking it only bends the path (a hold then ends inside the crosser's way)."""
        speed = math.hypot(q.vx, q.vy)
        if speed < 1e-6:
            return False
        ux, uy = q.vx / speed, q.vy / speed
        rx, ry = robot[0] - q.x, robot[1] - q.y
        along = rx * ux + ry * uy  # > 0: the robot is ahead of the person
        return along > 0.0 and abs(rx * uy - ry * ux) <= self.p.people_path_lateral_m

    def _path_blocked(self, robot: np.ndarray) -> bool:
        if self.path is None:
            return True
        i0 = self._nearest(robot)
        seg = self.path[i0:]
        s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(seg[:, :2], axis=0), axis=1))])
        seg = seg[s <= self.p.blocked_check_distance_m]
        if len(seg) < 2:
            return False
        clear = self.fp.clearance(
            seg,
            self.costmap.obstacle_tree,
            self.p.path_spacing_m,
            trailing_yaw0=robot[2],
            check_tail=False,
        )
        xy = np.vstack([robot[None, :2], seg[1:, :2]])
        return bool(self._counted(xy, clear).size)

    def _nearest(self, robot: np.ndarray) -> int:
        d = np.linalg.norm(self.path[:, :2] - robot[:2], axis=1)
        return int(np.argmin(d))

    def step(self, now_s: float, robot: np.ndarray, robot_vel: np.ndarray) -> StepResult:
        """One control cycle: robot pose (x, y, yaw) and world velocity (vx, vy, wz) in the
        global frame."""
        robot = np.asarray(robot, dtype=float)
        robot_vel = np.asarray(robot_vel, dtype=float)
        self._now = now_s
        if np.all(np.isfinite(robot)):
            self._update_history(robot)
        if self.costmap is not None:
            self._process_scans(now_s, robot)
            if self.p.footprint_clearing and np.all(np.isfinite(robot)):
                self._clear_footprint(robot)
        self._update_guard(now_s, robot, robot_vel)
        if self.goal is None or self.status != ACTIVE:
            return self._hold()
        if not np.all(np.isfinite(robot)):
            return self._hold("robot pose not finite: holding")
        if self._goal_reached(robot):
            return self._hold()
        new_plan, failed = self._update_global_plan(now_s, robot)
        if failed:
            return self._hold()
        self.text = f"goal {self.goal_id} active"
        return self._local_plan(now_s, robot, robot_vel, new_plan)

    def _clear_footprint(self, robot: np.ndarray) -> None:
        """The cells under the bare base rectangle (no padding) are no obstacle while the base
        stands on them (Costmap.set_footprint_cleared): Willow seed 11 goal 15, the base
        driven over a chair's legs of the map in a turn, every band in collision, a 118 s
        stall."""
        cm = self.costmap
        hl, hw = 0.5 * self.fp.p.base_length_m, 0.5 * self.fp.p.base_width_m
        res = cm.resolution_m
        c0 = cm.world_to_cell(robot[None, :2])[0]
        k = int(math.ceil(math.hypot(hl, hw) / res)) + 1
        dc, dr = np.meshgrid(np.arange(-k, k + 1), np.arange(-k, k + 1))
        cells = np.column_stack([c0[0] + dc.ravel(), c0[1] + dr.ravel()])
        d = cm.cell_to_world(cells) - robot[:2]
        c, s = math.cos(robot[2]), math.sin(robot[2])
        inside = (np.abs(c * d[:, 0] + s * d[:, 1]) <= hl) & (
            np.abs(-s * d[:, 0] + c * d[:, 1]) <= hw
        )
        under = cm.set_footprint_cleared(cells[inside])
        if under and not self._on_obstacles:
            log.warning(
                "the base stands on %d obstacle cells at (%.2f, %.2f): cleared under it", under,
                robot[0], robot[1],
            )  # fmt: skip
        self._on_obstacles = under > 0

    def _update_guard(self, now_s: float, robot: np.ndarray, robot_vel: np.ndarray) -> None:
        """The TTC guard (ttc_guard.py, contract 5) on the current motion, every cycle (it is
        a state machine with hysteresis); non-finite inputs make it stop, never raise."""
        if np.all(np.isfinite(robot)):
            handle, handle_v, person, person_v = self._trailing_motion(robot, robot_vel)
        else:
            handle = handle_v = person = person_v = (math.nan, math.nan)
        vel = tuple(float(v) for v in robot_vel[:3]) if robot_vel.size >= 3 else (math.nan,) * 3
        self.guard_decision = self.guard.update(
            now_s,
            self.people(now_s),
            Pose2D(*(float(v) for v in robot[:3])),
            vel,
            handle,
            handle_v,
            person,
            person_v,
        )

    def _hold(self, text: str | None = None) -> StepResult:
        """No targets (hold position) with the current status; ``text`` for this cycle only."""
        return StepResult(
            self.status,
            self.text if text is None else text,
            np.zeros((0, 3)),
            np.zeros(0),
            None,
            hold=True,
        )

    def _goal_reached(self, robot: np.ndarray) -> bool:
        """Within the goal tolerance (move_base's xy/yaw goal tolerance): SUCCEEDED."""
        dxy = float(np.linalg.norm(robot[:2] - self.goal[:2]))
        dyaw = abs(float(wrap_angle(robot[2] - self.goal[2], trig=True)))
        if dxy <= self.p.xy_goal_tolerance_m and dyaw <= self.p.yaw_goal_tolerance_rad:
            self.status, self.text = SUCCEEDED, f"goal {self.goal_id} reached ({dxy:.2f} m)"
            log.info(self.text)
            self.goal = None
            self.path = None
            self._cells_person = None
            self.teb.reset()
            return True
        return False

    def _update_global_plan(
        self, now_s: float, robot: np.ndarray
    ) -> tuple[np.ndarray | None, bool]:
        """Replan when there is no path, at planner_frequency_hz, or at once when the path is
        blocked ahead. Returns (the new plan or None, failed: hold this cycle - replanning, or
        ABORTED after planner_patience_s without a valid path)."""
        due = (
            self.p.planner_frequency_hz > 0.0
            and now_s - self.last_plan_s >= 1.0 / self.p.planner_frequency_hz
        )
        blocked = self._path_blocked(robot)
        if not (self.path is None or due or blocked):
            return None, False
        try:
            self.path = self._plan_global(robot)
        except NoPathError as e:
            self.last_plan_s = now_s
            if blocked:
                if self.path is not None:
                    self._last_path = self.path
                self.path = None
            else:  # a periodic replan failed but the current path is still clear: keep it
                self.last_valid_plan_s = now_s
            blocker = self._person_in_the_way(now_s, robot) if self.path is None else None
            if blocker is not None:
                # a (static) person blocks the way: wait for them, never give up on a person
                # (holding must not trap, nor abort: issue 11)
                self.last_valid_plan_s = now_s
                self.text = f"hold: waiting for person {blocker} (in the way)"
                return None, True
            if now_s - self.last_valid_plan_s >= self.p.planner_patience_s and self._recover():
                self.last_valid_plan_s = now_s
                self.text = f"recovery: laser marks cleared, replanning ({e.reason})"
                return None, True
            if now_s - self.last_valid_plan_s >= self.p.planner_patience_s:
                self._abort(
                    f"no path to the goal for {self.p.planner_patience_s:.1f} s: {e.reason}"
                )
                return None, True
            if self.path is None:
                self.text = f"replanning: {e.reason}"
                return None, True
            return None, False
        self.last_valid_plan_s = now_s
        self.last_plan_s = now_s
        self._last_path = None
        return self.path, False

    def _recover(self) -> bool:
        """The recovery before an abort, once per goal: the laser marks cleared. False when it
        is off or was done for this goal (then: abort)."""
        if not self.p.clear_marks_recovery or self._recovered:
            return False
        self._recovered = True
        n = self.costmap.clear_marks()
        log.warning(
            "goal %d: no path for %.1f s: %d laser marks cleared, replanning (recovery)",
            self.goal_id, self.p.planner_patience_s, n,
        )  # fmt: skip
        return True

    def _person_in_the_way(self, now_s: float, robot: np.ndarray) -> int | None:
        """The static person (marked in the costmap) standing on the last valid path (or the
        straight line to the goal, if there never was one) within blocked_check_distance_m
        ahead - closer to it than the footprint's inscribed radius plus the person's body and
        PERSON_BLOCK_MARGIN_M - or None (then the path is blocked by something else and the
        planner's patience runs)."""
        if self.goal is None:
            return None
        path = self._last_path if self._last_path is not None else self.path
        if path is None:  # never had a path: the straight line to the goal
            n = max(int(np.hypot(*(self.goal[:2] - robot[:2])) / self.p.path_spacing_m), 1) + 1
            path = np.linspace(robot[:2], self.goal[:2], n)
        d = np.linalg.norm(path[:, :2] - robot[:2], axis=1)
        ahead = path[int(np.argmin(d)) :, :2]
        s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(ahead, axis=0), axis=1))])
        ahead = ahead[s <= self.p.blocked_check_distance_m]
        reach = self.fp.inscribed_radius_m + self.p.people.body_radius_m + PERSON_BLOCK_MARGIN_M
        best = None
        for q in self.people(now_s):
            if not q.static or not len(ahead):
                continue
            dq = float(np.min(np.hypot(ahead[:, 0] - q.x, ahead[:, 1] - q.y)))
            if dq <= reach and (best is None or dq < best[0]):
                best = (dq, q.id)
        return None if best is None else best[1]

    def _local_segment(self, robot: np.ndarray) -> tuple[np.ndarray, bool]:
        """The next horizon_m of the global path after the robot's nearest pose, and whether it
        ends at the goal (the band then stops there)."""
        i0 = self._nearest(robot)
        seg = self.path[i0:]
        s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(seg[:, :2], axis=0), axis=1))])
        k = int(np.searchsorted(s, self.p.local_planner.horizon_m))
        local = seg[1 : k + 1] if k + 1 <= len(seg) else seg[1:]
        if len(local) == 0:
            local = seg[-1:]
        return local, i0 + len(local) >= len(self.path)

    def _local_plan(
        self, now_s: float, robot: np.ndarray, robot_vel: np.ndarray, new_plan: np.ndarray | None
    ) -> StepResult:
        """The TEB over the next horizon_m (warm-started, the moving people predicted); its
        poses are X_B_targets unless its base rectangle touches an obstacle cell, the TTC
        guard stops, or the band cannot keep clear of a person (then: hold)."""
        local, at_goal = self._local_segment(robot)
        dyn = [DynamicObstacle.from_person(q, now_s) for q in self.people(now_s) if not q.static]
        band = self.teb.plan(
            robot,
            robot_vel,
            local,
            self.costmap.distance_at,
            dyn,
            stop_at_goal=at_goal,
            trail_xy=np.array(self.history) if self.history else None,
        )
        # the circles over-cover the rectangle; hold only if the band's base rectangle itself
        # touches an obstacle cell
        _, base_c, _, _ = self.fp.clearance(
            band.poses, self.costmap.obstacle_tree, self.p.path_spacing_m, parts=True
        )
        band.info["min_base_clearance_m"] = float(base_c[1:].min()) if len(base_c) > 1 else 1.0
        touching = self._counted(band.poses[:, :2], base_c)
        in_collision = touching.size > 0
        if in_collision:
            self.teb.reset()
        # a hold because of a person first (the reason the band may have been pushed into a
        # wall), then the band's own collision
        if self.guard_decision.stop:  # the last line (contract 5): it does not trust the band
            return self._hold_here(robot, new_plan, band, self.guard_decision.text)
        blocker = self._yield_to(robot, band, dyn)
        if blocker is not None:
            return self._hold_here(robot, new_plan, band, f"hold: yielding to person {blocker}")
        if self._cells_person is not None:  # the latch below: still near the band?
            pid, since = self._cells_person
            fresh = 0.0 <= now_s - since < CELLS_HOLD_MAX_S  # then the band is judged anew
            if fresh and self._person_near(now_s, band.poses, pid):
                return self._hold_here(robot, new_plan, band, f"hold: yielding to person {pid}")
            log.info("yield over (person %s clear of the band, or %.0f s)", pid, CELLS_HOLD_MAX_S)
            self._cells_person = None
        if in_collision:
            near = self._static_person_near(now_s, band.poses)
            if near is not None:  # the cells it touches are a (static) person's
                return self._hold_here(robot, new_plan, band, f"hold: person {near} in the way")
            near = self._moving_person_at(now_s, band.poses[touching])
            if near is not None:
                # the touching poses are next to a moving person (one slowing in a door,
                # whose legs are marked): hold, latched while they stay within reach of the
                # band (released when they leave it, turn static, are lost, or after
                # CELLS_HOLD_MAX_S; a band still in collision holds again). A one-cycle hold
                # let the next cycle's band, which missed their cells, drive on: the base crept
                # on between the holds, 0.7 m toward a door a pedestrian was coming through,
                # and blocked its exit (people_doorway social)
                log.info("yielding to person %s (the band meets their cells)", near)
                self._cells_person = (near, now_s)
                return self._hold_here(robot, new_plan, band, f"hold: yielding to person {near}")
            log.warning(
                "local plan in collision (%.2f m): holding", band.info["min_base_clearance_m"]
            )
            self.text = "local plan in collision: holding"
            return self._hold_here(robot, new_plan, band)
        return StepResult(self.status, self.text, band.poses.copy(), band.times, new_plan, band)

    def _hold_here(
        self, robot: np.ndarray, new_plan: np.ndarray | None, band: Band, text: str | None = None
    ) -> StepResult:
        """Targets = the robot's pose (hold where it is), status unchanged (ACTIVE); ``text``
        for this cycle only."""
        return StepResult(
            self.status,
            self.text if text is None else text,
            robot[None, :].copy(),
            np.zeros(1),
            new_plan,
            band,
            hold=True,
        )

    def _person_reach_m(self) -> float:
        """A person this close to a band pose (base centre to body centre) is next to its base
        rectangle: its circumscribed radius, their body and PERSON_BLOCK_MARGIN_M [m]."""
        return (
            self.fp.base_circumscribed_radius_m
            + self.p.people.body_radius_m
            + PERSON_BLOCK_MARGIN_M
        )

    def _people_near(self, now_s: float, poses: np.ndarray) -> list[tuple[PredictedPerson, float]]:
        """The tracked people within :meth:`_person_reach_m` of some of ``poses`` (N, 3), each
        with that smallest distance [m], in the tracker's order; none for no poses."""
        if len(poses) == 0:
            return []
        reach = self._person_reach_m()
        out = []
        for q in self.people(now_s):
            d = float(np.min(np.hypot(poses[:, 0] - q.x, poses[:, 1] - q.y)))
            if d <= reach:
                out.append((q, d))
        return out

    def _person_near(self, now_s: float, poses: np.ndarray, pid: int) -> bool:
        """Person ``pid`` is tracked, not static, and within reach of some pose."""
        return any(q.id == pid and not q.static for q, _ in self._people_near(now_s, poses))

    def _moving_person_at(self, now_s: float, poses: np.ndarray) -> int | None:
        """The nearest moving (not static) person within reach of some of ``poses`` (the band
        poses whose base touches an obstacle cell), or None."""
        moving = [(d, q.id) for q, d in self._people_near(now_s, poses) if not q.static]
        return min(moving)[1] if moving else None

    def _static_person_near(self, now_s: float, poses: np.ndarray) -> int | None:
        """A static person within reach of the band's base rectangle (its circumscribed
        radius plus the person's body and PERSON_BLOCK_MARGIN_M) of some pose, or None."""
        return next((q.id for q, _ in self._people_near(now_s, poses) if q.static), None)

    def _yield_to(self, robot: np.ndarray, band: Band, dyn: list[DynamicObstacle]) -> int | None:
        """The person to yield to, or None. The band still violates the people clearance when
        a base circle, the arm or the person (at the band pose each reaches at t_i) comes
        closer than yield_clearance_m to a person's inflated disc within yield_horizon_s: no
        room to sidestep (a narrow corridor, a crossing); hold until the band clears it by
        the resume margin. People behind the base's rear (overtaking) are not yielded to:
        standing still would let them walk into the person; the TTC guard watches them."""
        p = self.p
        if not dyn:
            self.yielding_to = None
            return None
        c, s = math.cos(robot[2]), math.sin(robot[2])
        ahead = {
            o.id
            for o in dyn
            if c * (o.x - robot[0]) + s * (o.y - robot[1]) > -self.fp.half_length_m
        }
        # start yielding for a violation within yield_horizon_s; once yielding, go on only
        # when the whole band clears by the resume margin (hysteresis in space and time)
        yielding = self.yielding_to is not None
        need = p.yield_clearance_m + (p.yield_resume_margin_m if yielding else 0.0)
        horizon = math.inf if yielding else p.yield_horizon_s
        clear = band.info["people_clearance_m"]
        ids = band.info["people_clearance_id"]
        bad = [
            int(ids[i])
            for i in np.nonzero((band.times <= horizon) & (clear < need))[0]
            if int(ids[i]) in ahead
        ]
        now = bad[0] if bad else None
        if now is None:
            self._violated_since = None
        elif self.yielding_to is None:  # a new violation: hold once it persisted
            if self._violated_since is None:
                self._violated_since = self._now
            if self._now - self._violated_since < p.yield_after_s:
                now = None
        if now != self.yielding_to:
            log.info("yielding to person %s" if now is not None else "yield over (%s)", now)
        self.yielding_to = now
        return now


def _dilate(mask: np.ndarray, cells: int) -> np.ndarray:
    from scipy import ndimage

    if cells <= 0:
        return mask
    return ndimage.binary_dilation(mask, iterations=cells)
