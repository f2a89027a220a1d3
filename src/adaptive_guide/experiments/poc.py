"""The proof of concept (paper Sec. III-C): the corridor with two 90 deg turns, boxes and a
crossing pedestrian, with the obstacle avoidance planner ON, for every subject.

:class:`PlannerTargets` is the in-process stand-in of nodes/obstacle_avoidance: the same
:class:`~adaptive_guide.navigation.planner.NavigationPlanner` core, fed the emulator's scans
(placed in odom with the base pose and the lasers' mounts) and stepped at its
``controller_frequency_hz``; its X_B_targets go to the human guidance (Algorithm 1), exactly as
/obstacle_avoidance/targets does. The static map is the scenario's own (map_publisher's).
"""

from __future__ import annotations

import json
import time
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import replace
from multiprocessing import get_context
from pathlib import Path

import numpy as np

from adaptive_guide import robot_description as rd
from adaptive_guide.experiments.config import ExperimentParams, load_experiment_params
from adaptive_guide.geometry import Pose2D, wrap_angle
from adaptive_guide.guidance.steps import to_odom


class PlannerTargets:
    """X_B_targets from the navigation core (a :class:`~lane.TargetSource`)."""

    def __init__(self, scenario, goal: Pose2D, params=None):
        from adaptive_guide.navigation.map_io import map_from_scenario
        from adaptive_guide.navigation.planner import NavigationParams, NavigationPlanner
        from adaptive_guide.params import load_yaml

        cfg = rd.PACKAGE_ROOT / "config" / "obstacle_avoidance.yaml"
        if params is None:
            params = (
                load_yaml(NavigationParams, cfg, strict=False) if cfg.exists() else None
            )  # fmt: skip
        self.core = NavigationPlanner(params)
        self.core.set_map(map_from_scenario(scenario))
        self.frames: dict = {}  # laser frame name -> YawFrame in base_link (bind)
        self.period_s = 1.0 / self.core.p.controller_frequency_hz
        self._goal = goal
        self._goal_sent = False
        self._next_s = 0.0
        self._prev: tuple[float, Pose2D] | None = None
        self.status: int | None = None
        self.text = ""
        self.cycles = 0
        self.plan_time_s = 0.0

    def goal(self) -> Pose2D:
        return self._goal

    @property
    def aborted(self) -> bool:
        """The planner aborted the goal (ABORTED): the trial ends."""
        from adaptive_guide.navigation.planner import ABORTED

        return self.status == ABORTED

    def bind(self, emu) -> None:
        """The trial's emulator exists: take the lasers' mounts (URDF) from it."""
        fr = emu.static_frames()
        self.frames = {rd.FRONT_LASER: fr[rd.FRONT_LASER], rd.REAR_LASER: fr[rd.REAR_LASER]}

    def update(self, t_s: float, base: Pose2D, scans: list) -> list[Pose2D] | None:
        core = self.core
        for s in scans:  # the scans cast during the last tick, stamped in sim time
            f = self.frames[s.frame_id]  # the laser in odom: X_B ∘ (its mount in base_link)
            pose = (*to_odom(base, (f.x, f.y)), base.yaw + f.yaw)
            core.add_scan(
                t_s, pose, np.asarray(s.ranges, float), s.angle_min, s.angle_increment,
                s.range_min, s.range_max,
            )  # fmt: skip
        if not self._goal_sent:
            g = self._goal
            self.status, self.text = core.set_goal(t_s, g.x, g.y, g.yaw)
            self._goal_sent = True
        if t_s + 1e-9 < self._next_s:
            return None
        self._next_s = t_s + self.period_s
        vel = np.zeros(3)
        if self._prev is not None and t_s > self._prev[0]:
            p0 = self._prev[1]
            dt = t_s - self._prev[0]
            vel = np.array([(base.x - p0.x) / dt, (base.y - p0.y) / dt,
                            wrap_angle(base.yaw - p0.yaw) / dt])  # fmt: skip
        self._prev = (t_s, base)
        w0 = time.perf_counter()
        res = core.step(t_s, np.array(base, float), vel)
        self.plan_time_s += time.perf_counter() - w0
        self.cycles += 1
        self.status, self.text = res.status, res.text
        return [Pose2D(float(x), float(y), float(a)) for x, y, a in res.targets]

    def costmap(self) -> tuple[np.ndarray, tuple[float, float], float] | None:
        cm = self.core.costmap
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


def _run_poc_trial(subject: int, params: ExperimentParams) -> tuple[dict, dict, object]:
    import os

    os.environ.setdefault("OMP_NUM_THREADS", "1")
    from adaptive_guide.evaluation.trace import trace_to_arrays
    from adaptive_guide.experiments.lane import run_trial

    pc = params.poc
    scn = poc_scenario(params)
    goal = Pose2D(scn.goal.x_m, scn.goal.y_m, scn.goal.yaw_rad)
    src = PlannerTargets(scn, goal)
    res = run_trial(
        pc.scenario, subject, pc.condition, pc.seed + subject, targets=src, params=params,
        timeout_s=pc.timeout_s, scenario_obj=scn,
    )  # fmt: skip
    inner = src
    res.report["planner_status"] = None if inner is None else inner.status
    res.report["planner_text"] = None if inner is None else inner.text
    res.report["planner_cycles"] = 0 if inner is None else inner.cycles
    res.report["planner_time_s"] = 0.0 if inner is None else inner.plan_time_s
    cm = None if inner is None else inner.costmap()
    return res.report, trace_to_arrays(res.trace), cm


def summarize_poc(reports: Sequence[dict], params: ExperimentParams, wall_time_s: float) -> dict:
    """poc.json: the pedestrian, how many subjects reached the goal, the collisions (contact
    events of base, arm or person) in total and per subject, the smallest clearance [m]."""
    from adaptive_guide.experiments.batch import finite_or_none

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

    from adaptive_guide.evaluation.trace import trace_from_arrays
    from adaptive_guide.experiments.batch import finite_or_none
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
