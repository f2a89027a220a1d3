"""The ROS-free body of nodes/obstacle_avoidance: inputs in, outputs out (no rospy).

:class:`ObstacleAvoidanceCore` takes the node's inputs already converted from messages (a map,
poses, scans as arrays) and returns what to publish; the node only converts messages, owns the
publishers and subscribers and calls :meth:`ObstacleAvoidanceCore.cycle` from its timer
(``controller_frequency_hz``). Frames go through a :class:`~.frames.FrameResolver` over the
node's tf lookup. The planning itself is :class:`~.planner.NavigationPlanner` (paper Sec. II-E).

Callbacks arrive on several threads: every method is thread-safe (one lock around the planner;
tf lookups of scans and of the human pose run outside it, as they may wait ``tf_timeout_s``;
a scan is handed to the planner under the planner's own scan lock, never waiting for a cycle:
under load a cycle took up to 0.7 s and the scan callbacks blocked behind it let rospy's queue
drop the scans, 4-6 reached a cycle whatever its length, and tracked people aged out).
Bad input (no map yet, unknown frame, non-finite numbers, empty scans) is logged and ignored or
rejected; a planning cycle that raises is logged and skipped (the node keeps running).

Without a /map the costmap is a lasers-only window in odom that follows the robot and the goal
(:meth:`ObstacleAvoidanceCore._hold_window` over ``Costmap.hold``): each cycle it grows (or,
beyond ``costmap.window_max_cells``, rolls) to keep the robot and the active goal at least
``costmap.window_margin_m`` inside; a goal that cannot fit with the robot is rejected with that
reason, and an active goal that no longer fits (the robot went the other way) is aborted.

Each cycle also hands out the tracked people (``NavigationPlanner.people``, contract 1) for
/obstacle_avoidance/people and its markers, and the TTC guard's last decision
(``NavigationPlanner.guard_decision``, contract 5) with whether /diagnostics is due: every
``DIAGNOSTICS_PERIOD_S`` and at once when the guard's level (hold or not) changes.
"""

from __future__ import annotations

import logging
import math
import threading
import time
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from adaptive_guide.geometry import Pose2D, rot2, se2_compose
from adaptive_guide.navigation.costmap import Costmap, WindowFit
from adaptive_guide.navigation.frames import FrameResolver, LookupFn
from adaptive_guide.navigation.map_io import OccupancyMap
from adaptive_guide.navigation.people import PredictedPerson
from adaptive_guide.navigation.planner import (
    ACTIVE,
    NavigationParams,
    NavigationPlanner,
    StepResult,
)
from adaptive_guide.navigation.ttc_guard import GuardDecision

#: repeated warnings (every scan, every cycle) are logged at most this often [s] (as rospy's
#: log*_throttle(5.0, ...) did)
LOG_THROTTLE_S = 5.0
#: the TTC guard's /diagnostics status at least this often [s] (and at once on a level change)
DIAGNOSTICS_PERIOD_S = 1.0
#: a hold (one target: the robot's pose, status text "hold: ...") follows the base while it
#: brakes and is latched where it came to rest, once slower than this [m/s] (the stall
#: detector's "still"): a target that moved with the base gave no virtual torque against the
#: guided person's push, and the held base crept on at ~0.1 m/s into a crossing pedestrian
HOLD_LATCH_SPEED_MPS = 0.05
#: a cycle that takes more scans than this logs that it lags (two lasers at 25 Hz bring 5 per
#: 10 Hz cycle; 10: the cycle came 0.2 s late). Each scan still feeds the people tracker at its
#: own stamp (planner._process_scans), so this is a note for whoever reads the log
LAGGING_CYCLE_SCANS = 10


class NodeLog(Protocol):
    """Where the core's log lines go (the node: rospy.loginfo/logwarn/logerr)."""

    def info(self, text: str) -> None: ...
    def warn(self, text: str) -> None: ...
    def error(self, text: str) -> None: ...


class _PyLog:
    """Default: the ``adaptive_guide.navigation.node`` Python logger."""

    def __init__(self) -> None:
        self._log = logging.getLogger("adaptive_guide.navigation.node")

    def info(self, text: str) -> None:
        self._log.info(text)

    def warn(self, text: str) -> None:
        self._log.warning(text)

    def error(self, text: str) -> None:
        self._log.error(text)


@dataclass(frozen=True)
class StatusReport:
    """One /obstacle_avoidance/status entry (GoalStatus code None: no goal yet, empty array)."""

    goal_id: int
    goal_stamp: Any  # the goal message's stamp, echoed (opaque here)
    status: int | None
    text: str


@dataclass
class CycleOutput:
    """What one timer cycle publishes."""

    status: StatusReport
    targets: np.ndarray | None  # (K, 3) X_B_targets in targets_frame; None: publish no Path
    target_times_s: np.ndarray  # per target, from the cycle's stamp [s]
    targets_frame: str
    global_plan: np.ndarray | None  # (M, 3) a new global plan in plan_frame, else None
    plan_frame: str
    # publish it now (throttled to costmap_publish_frequency_hz): a Costmap.snapshot, read
    # only its cost / to_occupancy_values and geometry
    costmap: Costmap | None
    # the tracked people in plan_frame (the global frame), never the guided one
    people: list[PredictedPerson] = field(default_factory=list)
    people_horizon_s: float = 0.0  # predict their paths this far for the markers [s]
    guard: GuardDecision | None = None  # the TTC guard's last decision
    guard_diagnostics: bool = False  # publish the guard's /diagnostics status now
    # /obstacle_avoidance/hold: a goal is ACTIVE and the planner holds (base_admittance then
    # brakes the base to rest and ignores the person's push)
    hold: bool = False


class ObstacleAvoidanceCore:
    """nodes/obstacle_avoidance without ROS (see the module doc)."""

    def __init__(
        self,
        params: NavigationParams,
        lookup: LookupFn,
        start_s: float,
        log: NodeLog | None = None,
    ):
        self.p = params
        self.log = log or _PyLog()
        self.planner = NavigationPlanner(params)
        self.frames = FrameResolver(
            lookup,
            params.odom_frame,
            params.base_frame,
            params.map_equals_odom_fallback,
            warn=self.log.warn,
        )
        self._lock = threading.Lock()
        self._start_s = start_s
        self._odom_vel = np.zeros(3)  # world velocity (vx, vy, wz) of the base [m/s, rad/s]
        self._goal_stamp: Any = None
        self._was_active = False
        self._hold_pose: np.ndarray | None = None  # the latched hold target (global frame)
        self._last_costmap_s = -math.inf
        self._last_diag_s = -math.inf
        self._last_diag_stop: bool | None = None
        self._last_log_s: dict[str, float] = {}
        self._lasers_only = False  # the costmap is the map-less window (it grows and rolls)

    # ------------------------------------------------------------------ logging
    def _throttled(self, key: str, now_s: float, text: str, error: bool = False) -> None:
        """Log ``text`` unless ``key`` was logged less than LOG_THROTTLE_S ago."""
        last = self._last_log_s.get(key)
        if last is not None and now_s - last < LOG_THROTTLE_S:
            return
        self._last_log_s[key] = now_s
        (self.log.error if error else self.log.warn)(text)

    # ------------------------------------------------------------------ inputs
    def on_map(self, m: OccupancyMap) -> None:
        """A valid /map: the static layer and the global frame (unless ``use_map`` is off)."""
        if not self.p.use_map:
            return
        with self._lock:
            self.planner.set_map(m)
            self._lasers_only = False
        self.log.info(f"map {m.width}x{m.height} at {m.resolution_m:.3f} m in {m.frame_id}")

    def on_odom(self, now_s: float, pose: Pose2D | None, twist: tuple[float, float, float]):
        """/odom: the base's pose in odom (None: invalid) and its velocity (vx, vy, wz) in
        base_link [m/s, rad/s]; the velocity is kept in the world frame for the band's start."""
        vx, vy, wz = twist
        if pose is None or not (pose.is_finite() and all(math.isfinite(v) for v in twist)):
            self._throttled("odom", now_s, "non-finite /odom ignored")
            return
        self.frames.set_odom(pose)
        self._odom_vel = np.array([*rot2(vx, vy, pose.yaw), wz])

    def on_scan(
        self,
        now_s: float,
        frame_id: str,
        stamp: Any,
        stamp_s: float,
        ranges: np.ndarray,
        angle_min: float,
        angle_increment: float,
        range_min: float,
        range_max: float,
    ) -> None:
        """A LaserScan (``stamp``: the message's, for the tf lookup; ``stamp_s`` the same [s])."""
        g = self.planner.global_frame
        if g is None:
            return
        sensor = self.frames.resolve(g, frame_id, stamp)
        if sensor is None:
            self._throttled("scan_tf", now_s, f"no tf {g} -> {frame_id}: scan ignored")
            return
        if not len(ranges) or not math.isfinite(angle_increment):
            self._throttled("scan_bad", now_s, f"empty/invalid scan on {frame_id} ignored")
            return
        # not under self._lock: a cycle can hold it for long (planner.add_scan has its own)
        self.planner.add_scan(
            stamp_s,
            sensor,
            np.asarray(ranges, float),
            angle_min,
            angle_increment,
            range_min,
            range_max,
            frame_id,
        )

    def on_human(self, now_s: float, frame_id: str, stamp: Any, x: float, y: float) -> None:
        """/human_pose (Σ_H) at (x, y) [m] in ``frame_id`` (empty: base_frame): laser points
        near it are the guided person, not obstacles (for human_pose_timeout_s from now)."""
        g = self.planner.global_frame
        if g is None:
            return
        frame = self.frames.resolve(g, frame_id or self.p.base_frame, stamp)
        if frame is None:
            return
        hx, hy = frame.transform_point(x, y)
        with self._lock:
            self.planner.set_human_position(now_s, hx, hy)

    def on_goal(self, now_s: float, frame_id: str, stamp: Any, pose: Pose2D | None):
        """X_B_goal (None: a non-finite pose) in ``frame_id``: pre-empts the current goal.
        Returns the status to publish at once."""
        self._goal_stamp = stamp
        goal = Pose2D(math.nan, math.nan, math.nan) if pose is None else pose
        with self._lock:
            g = self.planner.global_frame
            err = None
            if g is None:
                err = "no map/costmap yet"
            elif not frame_id:
                err = "goal has an empty frame_id"
            else:
                tf_goal = self.frames.resolve(g, frame_id)
                if tf_goal is None:
                    err = f"unknown frame '{frame_id}' (no tf to '{g}')"
                else:
                    goal = tf_goal.compose(goal)
                    if self._lasers_only and goal.is_finite():
                        err = self._window_for_goal(g, goal)
            status, text = self.planner.set_goal(now_s, *goal, frame_error=err)
            report = self._status()
        (self.log.info if status == ACTIVE else self.log.warn)(text)
        return report

    def _status(self, text: str | None = None) -> StatusReport:
        """The current goal's status; ``text``: this cycle's (StepResult.text: a hold's reason,
        "hold: ttc 1.1 s to person 3 (arm)", lives one cycle), else the planner's."""
        pl = self.planner
        return StatusReport(
            pl.goal_id, self._goal_stamp, pl.status, pl.text if text is None else text
        )

    # ------------------------------------------------------------------ the timer
    def cycle(self, now_s: float) -> CycleOutput | None:
        """One control cycle at ``now_s`` [s]; None: nothing to publish (no costmap yet, no
        pose of the robot, or the cycle failed)."""
        p = self.p
        with self._lock:
            self._ensure_costmap(now_s)
            g = self.planner.global_frame
            if g is None:
                return None
            robot = self.frames.resolve(g, p.base_frame)
            if robot is None:
                self._throttled("robot", now_s, f"no pose of {p.base_frame} in {g}")
                return None
            if self._lasers_only:
                self._follow_robot(robot)
            try:
                res = self.planner.step(now_s, robot, self._odom_vel)
            except Exception as e:  # a bug must not take the guidance down: log, hold
                self._throttled("cycle", now_s, f"planning cycle failed: {e!r}", error=True)
                return None
            st = self.planner.scan_stats
            if st.count > LAGGING_CYCLE_SCANS:
                self._throttled(
                    "lag",
                    now_s,
                    f"{st.count} scans in one cycle (stamps over {st.span_s:.2f} s, {st.late} "
                    "out of sequence): the cycle lags",
                )
            costmap = None
            if p.costmap_publish_frequency_hz > 0 and (
                now_s - self._last_costmap_s >= 1.0 / p.costmap_publish_frequency_hz
            ):
                self._last_costmap_s = now_s
                # a snapshot: the node publishes it outside the lock, while on_goal may regrid
                costmap = self.planner.costmap.snapshot()
            res_targets = self._latched_hold(res.targets, res.text)
            status = self._status(res.text)
            people = self.planner.people(now_s)
            guard = self.planner.guard_decision
        active = res.status == ACTIVE
        targets = None
        if active or self._was_active:  # the last Path after a goal ends is empty (hold)
            targets = self._in_targets_frame(now_s, res_targets, g)
        self._was_active = active
        return CycleOutput(
            status, targets, res.target_times_s, p.targets_frame, res.global_plan, g, costmap,
            people, self._people_horizon_s(res), guard, self._diagnostics_due(now_s, guard),
            active and res.hold,
        )  # fmt: skip

    def _latched_hold(self, targets: np.ndarray, text: str) -> np.ndarray:
        """A hold's single target (the robot's pose) latched where the base came to rest
        (slower than HOLD_LATCH_SPEED_MPS), kept while the hold lasts; any other output
        unchanged (and the latch forgotten)."""
        if len(targets) != 1 or not text.startswith("hold: "):
            self._hold_pose = None
            return targets
        if self._hold_pose is None and np.hypot(*self._odom_vel[:2]) < HOLD_LATCH_SPEED_MPS:
            self._hold_pose = np.array(targets[0], dtype=float)
        return targets if self._hold_pose is None else self._hold_pose[None, :].copy()

    def _people_horizon_s(self, res: StepResult) -> float:
        """The TEB's horizon in time [s]: the band's duration, or without a band the time its
        horizon_m takes at max_vel_x_mps (the shortest band)."""
        band = res.band
        if band is not None and len(band.times) and band.times[-1] > 0.0:
            return float(band.times[-1])
        lp = self.p.local_planner
        return lp.horizon_m / lp.max_vel_x_mps

    def _diagnostics_due(self, now_s: float, guard: GuardDecision | None) -> bool:
        """The guard's /diagnostics: every DIAGNOSTICS_PERIOD_S and at once when its level (hold
        or not) changes; also when the clock went back (a sim restart)."""
        if guard is None:
            return False
        elapsed = now_s - self._last_diag_s
        if guard.stop == self._last_diag_stop and 0.0 <= elapsed < DIAGNOSTICS_PERIOD_S:
            return False
        self._last_diag_s, self._last_diag_stop = now_s, guard.stop
        return True

    def _ensure_costmap(self, now_s: float) -> None:
        """No /map (use_map off, or none within map_wait_s): a lasers-only window in odom
        around the robot."""
        p = self.p
        if self.planner.costmap is not None:
            return
        if p.use_map and now_s - self._start_s < p.map_wait_s:
            return
        odom_pose = self.frames.resolve(p.odom_frame, p.base_frame)
        if odom_pose is not None:
            self.planner.ensure_window(odom_pose.x, odom_pose.y, p.odom_frame)
            self._lasers_only = True
            self.log.info(f"no /map: planning in {p.odom_frame} on the lasers alone")

    # ------------------------------------------------------------------ lasers-only window
    def _hold_window(self, points_xy: np.ndarray) -> WindowFit:
        """Grow or roll the lasers-only costmap to hold ``points_xy`` (N, 2) [m] with the
        margin (Costmap.hold); a move is logged with its size and duration."""
        c = self.p.costmap
        cm = self.planner.costmap
        t0 = time.perf_counter()
        fit = cm.hold(points_xy, c.window_margin_m, c.window_grow_step_m, c.window_max_cells)
        if fit.regridded:
            ms = 1e3 * (time.perf_counter() - t0)
            how = "rolled" if fit.rolled else "grown"
            self.log.info(
                f"lasers-only costmap {how} to {cm.width}x{cm.height} cells "
                f"({cm.width * cm.resolution_m:.1f} m x {cm.height * cm.resolution_m:.1f} m, "
                f"origin ({cm.origin_x_m:.2f}, {cm.origin_y_m:.2f})) in {ms:.1f} ms"
            )
        return fit

    def _window_reason(self, goal_xy: tuple[float, float], fit: WindowFit) -> str:
        """Why the window cannot hold the robot and the goal (the status text's reason)."""
        c = self.p.costmap
        w, h = fit.needed_size_m
        return (
            f"({goal_xy[0]:.2f}, {goal_xy[1]:.2f}) is beyond the lasers-only costmap's bound: "
            f"the robot and the goal with the {c.window_margin_m:g} m margin need "
            f"{w:.1f} m x {h:.1f} m = {fit.needed_cells} cells > costmap.window_max_cells "
            f"({c.window_max_cells})"
        )

    def _window_for_goal(self, g: str, goal: Pose2D) -> str | None:
        """A new goal without a map: grow the window to the robot and the goal; the reason to
        reject it when they do not fit (None: they do)."""
        pts = [(goal.x, goal.y)]
        robot = self.frames.resolve(g, self.p.base_frame)
        if robot is not None:
            pts.append((robot.x, robot.y))
        fit = self._hold_window(np.array(pts))
        return None if fit.ok else self._window_reason((goal.x, goal.y), fit)

    def _follow_robot(self, robot: Pose2D) -> None:
        """Each cycle without a map: the window holds the robot and the active goal; when they
        no longer fit together the goal is aborted and the window holds the robot alone (so
        the robot's cell is never lost)."""
        pl = self.planner
        pts = [(robot.x, robot.y)]
        active = pl.goal is not None and pl.status == ACTIVE
        if active:
            pts.append((float(pl.goal[0]), float(pl.goal[1])))
        fit = self._hold_window(np.array(pts))
        if fit.ok:
            return
        goal_xy = pts[1]
        pl.abort("goal aborted: " + self._window_reason(goal_xy, fit))
        self.log.warn(pl.text)
        self._hold_window(np.array(pts[:1]))

    def _in_targets_frame(self, now_s: float, targets: np.ndarray, g: str) -> np.ndarray:
        """X_B_targets (K, 3) from the global frame to targets_frame (none without a tf)."""
        if not len(targets) or self.p.targets_frame == g:
            return targets
        t = self.frames.resolve(self.p.targets_frame, g)
        if t is None:
            self._throttled("targets_tf", now_s, f"no tf {g} -> {self.p.targets_frame}")
            return targets[:0]
        return se2_compose(np.array(t), targets)
