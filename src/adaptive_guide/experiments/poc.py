"""The proof of concept (paper Sec. III-C): the corridor with two 90 deg turns, boxes and a
crossing pedestrian, with the obstacle avoidance planner ON, for every subject.

:class:`PlannerTargets` is nodes/obstacle_avoidance in the in-process lane: the node's own core
(:class:`~adaptive_guide.navigation.node_core.ObstacleAvoidanceCore`, with
config/obstacle_avoidance.yaml) fed what the node subscribes to, as the lane produces it: the
scans with their frames and stamps, /odom (pose and the emulator's measured twist), the legs
tracker's /human_pose (Σ_H in base_link at the scan's stamp), the goal once. Its frame questions
go through the core's :class:`~adaptive_guide.navigation.frames.FrameResolver` over
:class:`EmulatorFrames` (the tf tree the emulator node publishes, without tf). The core's cycle
runs at ``controller_frequency_hz`` (the node's timer); its X_B_targets go to the human guidance
(Algorithm 1) as /obstacle_avoidance/targets does, its status to the judge. The static map is
the scenario's own (map_publisher's).
"""

from __future__ import annotations

import json
import logging
import time
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import replace
from multiprocessing import get_context
from pathlib import Path
from typing import Any

import numpy as np

from adaptive_guide import robot_description as rd
from adaptive_guide.evaluation.contacts import contact_totals
from adaptive_guide.experiments.config import ExperimentParams, load_experiment_params
from adaptive_guide.geometry import Pose2D, YawFrame
from adaptive_guide.guidance.history import StampedPoseBuffer
from adaptive_guide.navigation.frames import TransformUnavailableError
from adaptive_guide.navigation.node_core import ObstacleAvoidanceCore
from adaptive_guide.navigation.planner import ABORTED, SUCCEEDED, NavigationParams

log = logging.getLogger("adaptive_guide.experiments")

#: the frame of X_B_goal as the ROS lane sends it (RunMonitor's goal_frame)
GOAL_FRAME = "odom"


class EmulatorFrames:
    """The emulator node's tf tree as a :data:`~adaptive_guide.navigation.frames.LookupFn`
    (``lookup(target, source, stamp) -> Pose2D``), without tf: odom -> base_link from the base
    poses the lane hands it after every tick (at a stamp: interpolated, as tf2 between the
    emulator's /tf messages; past the newest: unavailable, as tf2's extrapolation error) and
    base_link -> the lasers (static, the URDF's, :meth:`bind`). Like the emulator it publishes
    no ``map -> odom`` (no localisation): a ``map`` lookup is unavailable and the resolver treats
    map as odom, as it does in the ROS graph."""

    def __init__(self, odom_frame: str, base_frame: str, buffer_s: float):
        self.odom_frame = odom_frame
        self.base_frame = base_frame
        self.static: dict[str, Pose2D] = {}  # frame -> its pose in base_link (planar)
        self.base = StampedPoseBuffer(max_age_s=buffer_s)  # base_link in odom over time

    def bind(self, static_frames: dict[str, YawFrame]) -> None:
        """The robot's static frames in base_link (``Emulator.static_frames``)."""
        self.static = {n: Pose2D(f.x, f.y, f.yaw) for n, f in static_frames.items()}

    def add_base(self, t_s: float, pose: Pose2D) -> None:
        """base_link in odom at sim time ``t_s`` [s] (the tf odom -> base_link)."""
        self.base.add(t_s, pose)

    def _in_odom(self, frame: str, stamp: float | None) -> Pose2D:
        if frame == self.odom_frame:
            return Pose2D()
        if frame != self.base_frame and frame not in self.static:
            raise TransformUnavailableError(f'"{frame}" is not a frame of the emulator\'s tree')
        newest = self.base.newest
        base = (newest[1] if newest else None) if stamp is None else self.base.at(stamp, 0.0)
        if base is None:
            raise TransformUnavailableError(f"no {self.base_frame} in {self.odom_frame} at {stamp}")
        return base if frame == self.base_frame else base.compose(self.static[frame])

    def __call__(self, target: str, source: str, stamp: Any = None) -> Pose2D:
        """The pose of ``source`` in ``target`` at ``stamp`` [s] (None: the latest)."""
        stamp_s = None if stamp is None else float(stamp)
        if target == source:
            return Pose2D()
        if target == self.base_frame and source in self.static:
            return self.static[source]
        if target == self.odom_frame:
            return self._in_odom(source, stamp_s)
        return self._in_odom(target, stamp_s).inverse().compose(self._in_odom(source, stamp_s))


class _LaneLog:
    """The core's log lines: warnings kept (distinct texts, for the report) and at debug level,
    errors (a failing cycle) as warnings of the lane's logger."""

    def __init__(self) -> None:
        self.warnings: list[str] = []

    def info(self, text: str) -> None:
        log.debug("obstacle_avoidance: %s", text)

    def warn(self, text: str) -> None:
        log.debug("obstacle_avoidance: %s", text)
        if text not in self.warnings and len(self.warnings) < 20:
            self.warnings.append(text)

    def error(self, text: str) -> None:
        log.warning("obstacle_avoidance: %s", text)
        self.warn(text)


def load_navigation_params() -> NavigationParams:
    """config/obstacle_avoidance.yaml (the node's parameters)."""
    from adaptive_guide.params import load_yaml

    cfg = rd.PACKAGE_ROOT / "config" / "obstacle_avoidance.yaml"
    return load_yaml(NavigationParams, cfg, strict=False) if cfg.exists() else NavigationParams()


class PlannerTargets:
    """X_B_targets from nodes/obstacle_avoidance's core (a :class:`~lane.TargetSource`): the
    lane's /odom, scans and /human_pose in, the core's cycle at its node's timer rate, its
    targets (odom) and status out (module doc)."""

    uses_planner = True  # the base has arrived when the planner reports SUCCEEDED

    def __init__(self, scenario, goal: Pose2D, params: NavigationParams | None = None):
        from adaptive_guide.navigation.map_io import map_from_scenario

        p = params or load_navigation_params()
        self.log = _LaneLog()
        self.frames = EmulatorFrames(p.odom_frame, p.base_frame, p.tf_cache_s)
        self.core = ObstacleAvoidanceCore(p, self.frames, start_s=0.0, log=self.log)
        self.core.on_map(map_from_scenario(scenario))  # map_publisher's latched /map
        self.period_s = 1.0 / p.controller_frequency_hz  # the node's timer
        self._goal = goal
        self._goal_sent = False
        self._next_s = -np.inf
        self.status: int | None = None  # the last /obstacle_avoidance/status (GoalStatus)
        self.text = ""
        self.hold_published: bool | None = None  # this update's /obstacle_avoidance/hold
        self.cycles = 0
        self.plan_time_s = 0.0  # wall time in the core's cycles [s]

    def goal(self) -> Pose2D:
        return self._goal

    @property
    def aborted(self) -> bool:
        """The planner aborted (or rejected) the goal: the trial ends."""
        return self.status == ABORTED

    @property
    def succeeded(self) -> bool:
        """The planner reports SUCCEEDED: the base is within its goal tolerance."""
        return self.status == SUCCEEDED

    def bind(self, emu) -> None:
        """The trial's emulator exists: its static frames (the lasers' mounts, URDF)."""
        self.frames.bind(emu.static_frames())

    def on_odom(self, t_s: float, pose: Pose2D, twist: tuple[float, float, float]) -> None:
        """/odom at sim time ``t_s`` [s]: base_link in odom and its velocity (vx, vy, wz) in
        base_link [m/s, rad/s] (the emulator's measured one); also the tf odom -> base_link."""
        self.frames.add_base(t_s, pose)
        self.core.on_odom(t_s, pose, twist)

    def on_scan(self, now_s: float, scan) -> None:
        """A scan (emulator ScanData, in its laser's frame, stamped) received at ``now_s``."""
        self.core.on_scan(
            now_s, scan.frame_id, scan.stamp_s, scan.stamp_s, scan.ranges, scan.angle_min,
            scan.angle_increment, scan.range_min, scan.range_max,
        )  # fmt: skip

    def on_human(self, now_s: float, stamp_s: float, xy: Sequence[float], frame_id: str) -> None:
        """/human_pose (Σ_H at (x, y) [m] in ``frame_id``, stamped ``stamp_s``) at ``now_s``."""
        self.core.on_human(now_s, frame_id, stamp_s, float(xy[0]), float(xy[1]))

    def update(self, t_s: float) -> list[Pose2D] | None:
        """The node at sim time ``t_s`` [s]: the goal once, then a cycle every 1 /
        controller_frequency_hz; the targets it publishes (empty: hold), else None."""
        if not self._goal_sent:  # /move_base_simple/goal, in odom as the ROS lane sends it
            report = self.core.on_goal(t_s, GOAL_FRAME, t_s, self._goal)
            self.status, self.text = report.status, report.text
            self._goal_sent = True
        self.hold_published = None
        if t_s + 1e-9 < self._next_s:
            return None
        self._next_s = t_s + self.period_s
        w0 = time.perf_counter()
        out = self.core.cycle(t_s)
        self.plan_time_s += time.perf_counter() - w0
        self.cycles += 1
        if out is None:
            return None
        self.status, self.text = out.status.status, out.status.text
        self.hold_published = out.hold
        if out.targets is None:
            return None
        return [Pose2D(float(x), float(y), float(a)) for x, y, a in out.targets]

    def costmap(self) -> tuple[np.ndarray, tuple[float, float], float] | None:
        cm = self.core.planner.costmap
        if cm is None:
            return None
        return np.asarray(cm.cost).copy(), (cm.origin_x_m, cm.origin_y_m), cm.resolution_m


def poc_scenario(params: ExperimentParams):
    """The corridor scenario plus the crossing pedestrian of config/experiment.yaml."""
    from adaptive_guide.emulator import load_scenario
    from adaptive_guide.emulator.scenario import PedestrianSpec

    pc = params.poc
    scn = load_scenario(pc.scenario)
    if pc.pedestrian_waypoints_m:
        ped = PedestrianSpec(
            waypoints_m=[list(w) for w in pc.pedestrian_waypoints_m],
            speed_mps=pc.pedestrian_speed_mps,
            loop=pc.pedestrian_loop,
            start_delay_s=pc.pedestrian_start_delay_s,
        )
        scn = replace(scn, pedestrians=[*scn.pedestrians, ped])
    return scn


def planner_trial(
    scenario_name: str,
    scn,
    subject: int,
    condition: str,
    seed: int,
    timeout_s: float,
    params: ExperimentParams | None = None,
    safety: bool = False,
):
    """One in-process trial of scenario ``scn`` (its name ``scenario_name`` in the report)
    with the obstacle_avoidance node's core (:class:`PlannerTargets`) driving the guidance to
    the scenario's goal (``safety``: the safety supervisor's core in the loop). Returns
    (lane.TrialResult, the PlannerTargets)."""
    from adaptive_guide.evaluation.judge import load_goal_region
    from adaptive_guide.experiments.lane import run_trial

    goal = Pose2D(scn.goal.x_m, scn.goal.y_m, scn.goal.yaw_rad)
    src = PlannerTargets(scn, goal)
    # the ROS lane's goal region; with the planner its SUCCEEDED is the base's arrival
    res = run_trial(
        scenario_name, subject, condition, seed, targets=src, params=params,
        timeout_s=timeout_s, scenario_obj=scn, goal_region=load_goal_region("bringup"),
        safety=safety,
    )  # fmt: skip
    return res, src


def _run_poc_trial(subject: int, params: ExperimentParams) -> tuple[dict, dict, object]:
    import os

    os.environ.setdefault("OMP_NUM_THREADS", "1")
    from adaptive_guide.evaluation.trace import trace_to_arrays

    pc = params.poc
    res, src = planner_trial(
        pc.scenario, poc_scenario(params), subject, pc.condition, pc.seed + subject,
        pc.timeout_s, params,
    )  # fmt: skip
    res.report["planner_status"] = src.status
    res.report["planner_text"] = src.text
    res.report["planner_cycles"] = src.cycles
    res.report["planner_time_s"] = src.plan_time_s
    res.report["planner_warnings"] = list(src.log.warnings)
    cm = src.costmap()
    return res.report, trace_to_arrays(res.trace), cm


def summarize_poc(reports: Sequence[dict], params: ExperimentParams, wall_time_s: float) -> dict:
    """poc.json: the pedestrian, how many subjects reached the goal, the collisions (contact
    events of base, arm or person) in total and per subject, the smallest clearance [m]; the
    contact episodes by part (unavoidable or not), people clearance and holds over the trials
    (:func:`~adaptive_guide.evaluation.contacts.contact_totals`)."""
    from adaptive_guide.evaluation.report import finite_or_none

    pc = params.poc
    return {
        "scenario": pc.scenario,
        "pedestrian": {
            "waypoints_m": pc.pedestrian_waypoints_m,
            "speed_mps": pc.pedestrian_speed_mps,
            "start_delay_s": pc.pedestrian_start_delay_s,
        },
        "subjects": len(reports),
        "reached": sum(bool(r["reached"]) for r in reports),
        "collisions_total": sum(int(r["collisions"]) for r in reports),
        "zero_collisions_every_subject": all(int(r["collisions"]) == 0 for r in reports),
        "min_clearance_m": min((r["min_clearance_m"] for r in reports), default=None),
        **contact_totals(reports),
        "wall_time_s": wall_time_s,
        "trials": [finite_or_none(r) for r in reports],
    }


def run_poc(
    out_dir: Path,
    params: ExperimentParams | None = None,
    *,
    subjects: Sequence[int] | None = None,
    jobs: int = 2,
    config_path: str | Path | None = None,
    progress: bool = True,
) -> dict:
    """Every subject through the corridor; writes poc/poc.json, poc/trials/*, fig7_poc.png."""
    from tqdm import tqdm

    from adaptive_guide.evaluation.report import finite_or_none
    from adaptive_guide.evaluation.trace import trace_from_arrays
    from adaptive_guide.experiments.figures import fig7_poc

    params = params or load_experiment_params(config_path)
    subjects = list(subjects or params.poc.subjects)
    out = Path(out_dir) / "poc"
    (out / "trials").mkdir(parents=True, exist_ok=True)
    cfg = params  # passed to the workers (picklable)
    results: list[tuple[dict, dict, object]] = []
    t0 = time.perf_counter()
    bar = tqdm(total=len(subjects), desc="proof of concept", unit="trial", disable=not progress)
    try:
        if jobs <= 1:
            for s in subjects:
                results.append(_run_poc_trial(s, cfg))
                bar.update(1)
        else:
            with ProcessPoolExecutor(max_workers=jobs, mp_context=get_context("fork")) as ex:
                for f in as_completed([ex.submit(_run_poc_trial, s, cfg) for s in subjects]):
                    results.append(f.result())
                    bar.update(1)
    finally:
        bar.close()
    results.sort(key=lambda r: r[0]["subject"])
    traces = []
    for rep, arrays, _ in results:
        d = out / "trials" / f"s{rep['subject']:02d}-{rep['condition']}"
        d.mkdir(parents=True, exist_ok=True)
        rep["trial_dir"] = str(d.relative_to(out_dir))
        (d / "report.json").write_text(json.dumps(finite_or_none(rep), indent=2) + "\n")
        np.savez_compressed(d / "trace.npz", **arrays)
        traces.append((rep, trace_from_arrays(arrays)))
    summary = summarize_poc([r for r, _, _ in results], params, time.perf_counter() - t0)
    (out / "poc.json").write_text(json.dumps(finite_or_none(summary), indent=2) + "\n")
    if traces:
        fig7_poc(traces, results[0][2], poc_scenario(params), Path(out_dir) / "fig7_poc.png")
    return summary
