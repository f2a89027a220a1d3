"""One bringup run: roscore, parameters, nodes, rosbag, the monitor, the report (docs/bringup.md).

ROS-free at import time; rospy is imported (through adaptive_guide.ros.run_monitor) only after
the environment points at this run's own master. Everything started here is stopped in
``finally``, on success, exception, Ctrl-C or SIGTERM alike.
"""

from __future__ import annotations

import csv
import itertools
import json
import math
import os
import signal
import subprocess
import threading
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from adaptive_guide import robot_description as rd
from adaptive_guide.bringup import judge
from adaptive_guide.bringup.config import PLANNER_REFERENCE, BringupParams
from adaptive_guide.bringup.resources import ResourceLog
from adaptive_guide.bringup.run_folder import RunFolder, make_run_id
from adaptive_guide.bringup.supervisor import (
    Supervisor,
    free_port,
    ros_env,
    set_params,
    start_roscore,
)
from adaptive_guide.emulator.scenario import Scenario, load_scenario, scenario_path
from adaptive_guide.metrics import RunTrace, compute_report, swept_footprint_mask
from adaptive_guide.robot_description import PACKAGE_ROOT

CONFIG_DIR = PACKAGE_ROOT / "config"
NODES_DIR = PACKAGE_ROOT / "nodes"
MAPS_DIR = CONFIG_DIR / "maps"
GUIDANCE_NODES = ("human_guidance", "adaptive_pulling", "virtual_torques", "base_admittance")
POLL_S = 0.02  # wall period of the supervision loop


@dataclass(frozen=True)
class NodeSpec:
    """A node to start: nodes/<name>, its private parameters and extra ROS args."""

    name: str
    params: dict[str, Any]
    args: tuple[str, ...] = ()


@dataclass
class Fault:
    """Fault injection (tests): SIGKILL ``node`` ``at_s`` sim seconds after the goal and, if
    ``after_m`` is set, once the base has also moved that far from where it was at the goal
    (so the kill hits a moving base however long the person takes to be tracked)."""

    node: str
    at_s: float
    after_m: float | None = None
    done: bool = False

    def due(self, elapsed_s: float, travelled_m: float) -> bool:
        if self.done or elapsed_s < self.at_s:
            return False
        return self.after_m is None or travelled_m >= self.after_m


@dataclass
class RunResult:
    folder: RunFolder
    report: dict
    summary: str
    exit_code: int
    extras: dict = field(default_factory=dict)


def node_yaml(name: str) -> dict[str, Any]:
    path = CONFIG_DIR / f"{name}.yaml"
    data = yaml.safe_load(path.read_text()) if path.exists() else None
    return data or {}


def node_available(name: str) -> bool:
    return (NODES_DIR / name).is_file()


def write_targets_csv(points: list[list[float]], path: Path) -> Path:
    """A predefined trajectory (x_m, y_m per line) for human_guidance's ~targets_file."""
    lines = ["# x_m, y_m (odom): predefined X_B_targets written by scripts/bringup"]
    lines += [f"{p[0]:.4f}, {p[1]:.4f}" for p in points]
    path.write_text("\n".join(lines) + "\n")
    return path


def densify(points: list[list[float]], spacing_m: float = 0.1) -> list[list[float]]:
    """Targets every ``spacing_m`` along a polyline (Alg. 1 picks the first one >= D1 away)."""
    out: list[list[float]] = []
    for (x0, y0), (x1, y1) in itertools.pairwise(points):
        n = max(1, math.ceil(math.hypot(x1 - x0, y1 - y0) / spacing_m))
        out += [[x0 + (x1 - x0) * i / n, y0 + (y1 - y0) * i / n] for i in range(n)]
    if points:
        out.append(list(points[-1]))
    return out


def plan_nodes(
    cfg: BringupParams, scenario_file: Path, scenario: Scenario, folder: RunFolder
) -> tuple[list[NodeSpec], list[tuple[float, float, float]] | None]:
    """The nodes of this run with their parameters; and the predefined targets (or None)."""
    specs: list[NodeSpec] = []
    emu = node_yaml("emulator")
    emu.update(
        scenario=str(scenario_file),
        subject_id=cfg.subject_id,
        seed=cfg.seed,
        real_time_factor=cfg.real_time_factor,
    )
    if cfg.human_pose_source == "legs_tracker":
        if not node_available("legs_tracker"):
            raise FileNotFoundError(
                "nodes/legs_tracker is missing: use --human-pose ground_truth to relay the "
                "emulator's ground truth on /human_pose instead"
            )
        specs.append(NodeSpec("legs_tracker", node_yaml("legs_tracker")))
    static_targets = None
    hg = node_yaml("human_guidance")
    if cfg.uses_planner_node:
        for n in ("obstacle_avoidance",):
            if not node_available(n):
                raise FileNotFoundError(
                    f"nodes/{n} is missing: use --planner reference (the scenario's predefined "
                    "trajectory) or --planner FILE"
                )
        map_yaml = MAPS_DIR / f"{scenario.name}.yaml"
        if node_available("map_publisher") and map_yaml.exists():
            mp = node_yaml("map_publisher")
            mp["map_file"] = str(map_yaml)
            specs.append(NodeSpec("map_publisher", mp))
        specs.append(NodeSpec("obstacle_avoidance", node_yaml("obstacle_avoidance")))
        hg["targets_file"] = ""
    else:
        if cfg.planner == PLANNER_REFERENCE:
            if len(scenario.reference_path_m) < 2:
                raise ValueError(f"scenario {scenario.name} has no reference_path_m")
            path = write_targets_csv(
                densify(scenario.reference_path_m), folder.root / "targets.csv"
            )
        else:
            path = Path(cfg.planner).resolve()
            if not path.exists():
                raise FileNotFoundError(f"no targets file {path}")
        from adaptive_guide.guidance.human_guidance import load_targets_file

        static_targets = [tuple(t) for t in load_targets_file(path)]
        hg["targets_file"] = str(path)
    specs.append(NodeSpec("human_guidance", hg))
    ap = node_yaml("adaptive_pulling")
    ap["mode"] = cfg.condition
    specs.append(NodeSpec("adaptive_pulling", ap))
    specs.append(NodeSpec("virtual_torques", node_yaml("virtual_torques")))
    specs.append(NodeSpec("base_admittance", node_yaml("base_admittance")))
    specs.append(NodeSpec("emulator", emu))  # last: /clock starts once the rest listens
    return specs, static_targets


def patrol_goals(scenario: Scenario) -> list[tuple[float, float, float]]:
    """The scenario's reference_path_m as a closed loop of goals, starting with the point after
    the start; each goal's yaw points to the next one."""
    pts = [tuple(p) for p in scenario.reference_path_m]
    if len(pts) < 2:
        raise ValueError(f"scenario {scenario.name}: a patrol needs reference_path_m points")
    loop = pts[1:] + pts[:1]
    return [
        (a[0], a[1], math.atan2(b[1] - a[1], b[0] - a[0]))
        for a, b in zip(loop, loop[1:] + loop[:1], strict=True)
    ]


def goal_of(scenario: Scenario, static_targets) -> tuple[float, float, float]:
    """X_B_goal: the scenario's goal; with a predefined trajectory its last target."""
    if static_targets:
        x, y, yaw = static_targets[-1]
        return (float(x), float(y), float(yaw))
    g = scenario.goal
    return (g.x_m, g.y_m, g.yaw_rad)


def finite_or_none(obj: Any) -> Any:
    """JSON has no NaN/inf: they become null."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: finite_or_none(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [finite_or_none(v) for v in obj]
    return obj


def write_trace_csv(trace: RunTrace, path: Path) -> None:
    def fmt(v):
        return "" if v is None else f"{v:.5g}"

    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(
            "t_s base_x_m base_y_m base_yaw_rad human_x_m human_y_m hdes_x_m hdes_y_m "
            "hdes_yaw_rad eedes_x_m eedes_y_m hand_force_n clearance_m p_sat_x_m p_sat_y_m "
            "k_y_n_per_m alpha_base".split()
        )
        for i, t in enumerate(trace.t_s):
            h, d, e, p = trace.human[i], trace.human_desired[i], trace.ee_desired[i], trace.p_sat[i]
            w.writerow(
                [fmt(t), *map(fmt, trace.base[i])]
                + [fmt(None if h is None else h[0]), fmt(None if h is None else h[1])]
                + [fmt(None if d is None else v) for v in (d or (None, None, None))]
                + [fmt(None if e is None else e[0]), fmt(None if e is None else e[1])]
                + [fmt(trace.hand_force_n[i]), fmt(trace.clearance_m[i])]
                + [fmt(None if p is None else p[0]), fmt(None if p is None else p[1])]
                + [fmt(trace.k_y_n_per_m[i]), fmt(trace.alpha_base[i])]
            )


def outside_footprint_after_entry_pct(trace: RunTrace) -> float | None:
    """% of Σ_H samples outside the swept footprint, counted from the first sample inside it.

    The trace starts with the person standing ~D2 + D3 behind the base's start pose, where the
    base has not been; ``outside_footprint_pct`` counts that approach too. This figure leaves
    it out (the paper's Fig. 4 shows trajectories that start with the person behind the base).
    """
    base = np.asarray(trace.base, dtype=float).reshape(-1, 3)
    human = np.asarray([h for h in trace.human if h is not None], dtype=float).reshape(-1, 2)
    if len(base) == 0 or len(human) == 0:
        return None
    mask, lo, g = swept_footprint_mask(base, rd.BASE_LENGTH_M, rd.BASE_WIDTH_M, 0.02)
    cols = np.round((human[:, 0] - lo[0]) / g).astype(int)
    rows = np.round((human[:, 1] - lo[1]) / g).astype(int)
    ok = (rows >= 0) & (rows < mask.shape[0]) & (cols >= 0) & (cols < mask.shape[1])
    inside = np.zeros(len(human), dtype=bool)
    inside[ok] = mask[rows[ok], cols[ok]]
    if not inside.any():
        return 100.0
    first = int(np.argmax(inside))
    return 100.0 * float(np.mean(~inside[first:]))


def summarize_status(changes: list[tuple[float, str]]) -> dict:
    """/legs_tracker/status changes: how many of each, and the first few (t [s], status)."""
    counts: dict[str, int] = {}
    for _t, st in changes:
        counts[st] = counts.get(st, 0) + 1
    return {"changes": len(changes), "counts": counts, "first": [list(c) for c in changes[:10]]}


def git_commit() -> str | None:
    try:
        out = subprocess.run(
            ["git", "-C", str(PACKAGE_ROOT), "rev-parse", "--short", "HEAD"],
            capture_output=True,
            text=True,
            timeout=5,
        )
        return out.stdout.strip() or None
    except (OSError, subprocess.SubprocessError):
        return None


def format_summary(report: dict, folder: RunFolder) -> str:
    def f(key, unit="", nd=2):
        v = report.get(key)
        return "n/a" if v is None else (f"{v:.{nd}f}{unit}" if isinstance(v, float) else f"{v}")

    lines = [
        f"run {report['run_id']}: {report['scenario']}, subject {report['subject']}, "
        f"{report['condition']}, planner {report['planner']}",
        f"  outcome        {report['outcome']} ({report['reason']})",
        f"  reached        {report['reached']} in {f('duration_s', ' s', 1)} sim "
        f"({f('wall_s', ' s', 1)} wall, real-time factor {f('achieved_real_time_factor', '', 2)})",
        f"  path length    base {f('path_length_m', ' m')}, person "
        f"{f('human_path_length_m', ' m')}",
        f"  collisions     {report['collisions']}, min clearance {f('min_clearance_m', ' m')} "
        f"(base {f('min_clearance_base_m', ' m')}, arm {f('min_clearance_arm_m', ' m')}, "
        f"person {f('min_clearance_person_m', ' m')})",
        f"  person         outside the swept footprint {f('outside_footprint_pct', ' %', 1)} "
        f"({f('outside_footprint_after_entry_pct', ' %', 1)} once inside), "
        f"|p_y| mean {f('mean_abs_py_m', ' m', 3)} max {f('max_abs_py_m', ' m', 3)}",
        f"  hand force     max {f('max_hand_force_n', ' N', 1)}",
    ]
    if report.get("node_death"):
        d = report["node_death"]
        lines.append(
            f"  node died      {d['nodes']}: base stopped {d['base_stopped']} "
            f"after {d['stop_time_s'] if d['stop_time_s'] is not None else 'n/a'} s"
        )
    names = [p.name for p in (folder.report, folder.xy_plot, folder.time_plot, folder.bag)]
    files = " ".join(n for n in names if n == "report.json" or (folder.root / n).exists())
    lines.append(f"  files          {files} logs/ in {folder.root}")
    lines.append(str(folder.root))
    return "\n".join(lines)


class Bringup:
    """Run the whole graph once. ``run()`` never leaves a process behind."""

    def __init__(
        self,
        cfg: BringupParams,
        run_id: str | None = None,
        out_dir: Path | None = None,
        fault: Fault | None = None,
        make_plots: bool = True,
        log=print,
        patrol: bool = False,
    ):
        self.cfg = cfg
        self.fault = fault
        self.patrol = patrol
        self.make_plots = make_plots
        self.log = log
        self.scenario_file = scenario_path(cfg.scenario).resolve()
        self.scenario = load_scenario(cfg.scenario)
        default_id = make_run_id(cfg.scenario, cfg.subject_id, cfg.condition)
        self.folder = RunFolder.create(run_id, out_dir, default_id)
        self.sup: Supervisor | None = None
        self.monitor = None
        self.resources = ResourceLog(cfg.resource_period_s)

    # ------------------------------------------------------------------ phases
    def _start_graph(self, specs: list[NodeSpec]) -> None:
        cfg, folder = self.cfg, self.folder
        port = free_port()
        env = ros_env(port, folder.ros_logs)
        self.sup = Supervisor(env, folder.logs, cfg.stop_timeout_s, pids_path=folder.pids)
        self.log(f"bringup: roscore on 127.0.0.1:{port}, run folder {folder.root}")
        start_roscore(self.sup, port, cfg.startup_timeout_s)
        uri = env["ROS_MASTER_URI"]
        params: dict[str, Any] = {"/use_sim_time": True}
        for s in specs:
            params[f"/{s.name}"] = s.params
            (folder.params / f"{s.name}.yaml").write_text(yaml.safe_dump(s.params, sort_keys=False))
        (folder.params / "bringup.yaml").write_text(
            yaml.safe_dump(json.loads(json.dumps(cfg.__dict__)), sort_keys=False)
        )
        set_params(uri, params)
        for s in specs:
            if s.name == "emulator":
                continue
            self.sup.start_node(s.name, *s.args)
        if cfg.record_bag:  # before the clock starts, so the bag has the whole walk
            self.sup.start(
                "rosbag",
                ["rosbag", "record", "-O", str(folder.bag), "__name:=bringup_rosbag",
                 *cfg.bag_topics],
            )  # fmt: skip
        # the rest must be listening before the emulator starts the clock
        listeners = [s.name for s in specs if s.name != "emulator"]
        self._wait(
            lambda: self._node_registered(listeners, ["bringup_rosbag"] if cfg.record_bag else []),
            "nodes to register",
        )
        self.sup.start_node("emulator")

    def _node_registered(self, names: list[str], subscribers: list[str] = ()) -> bool:
        import rosgraph

        master = rosgraph.Master("/bringup", master_uri=self.sup.env["ROS_MASTER_URI"])
        try:
            pubs, _subs, _srvs = master.getSystemState()
        except Exception:
            return False
        nodes = {n for _t, ns in pubs for n in ns}
        subs = {n for _t, ns in _subs for n in ns}
        return all(f"/{n}" in nodes for n in names) and all(f"/{n}" in subs for n in subscribers)

    def _wait(self, ready, what: str) -> None:
        deadline = time.monotonic() + self.cfg.startup_timeout_s
        while time.monotonic() < deadline:
            dead = self.sup.dead()
            if dead:
                m = dead[0]
                tail = m.log_path.read_text()[-1500:] if m.log_path.exists() else ""
                raise RuntimeError(
                    f"{m.name} exited with {m.exit_code} while waiting for {what} "
                    f"(log {m.log_path}):\n{tail}"
                )
            if ready():
                return
            time.sleep(0.1)
        raise RuntimeError(f"timed out after {self.cfg.startup_timeout_s:.0f} s waiting for {what}")

    def _graph_ready(self) -> bool:
        mon = self.monitor
        c = mon.counts
        if not (c.get("truth", 0) > 0 and mon.sim_now_s > 0.0):
            return False
        if c.get("hdes", 0) == 0 or c.get("eedes", 0) == 0:
            return False
        if self.cfg.uses_planner_node:
            if not mon.subscribe_status() or c.get("costmap", 0) == 0:
                return False
        return True

    def _supervise(self) -> tuple[str, str, dict | None]:
        """Until an outcome: (outcome, reason, node death summary or None)."""
        cfg, mon, sup = self.cfg, self.monitor, self.sup
        wall0 = time.monotonic()
        groups = {n: m.pid for n, m in sup.procs.items()}
        watch: judge.StopWatch | None = None
        death_wall = 0.0
        died: list[str] = []
        while True:
            time.sleep(POLL_S)
            self.resources.maybe_sample(groups, mon.sim_now_s)
            elapsed = mon.elapsed_since_goal_s()
            f = self.fault
            if f is not None and f.due(elapsed, mon.travelled_m()):
                self.log(
                    f"bringup: fault injection: SIGKILL {f.node} at {elapsed:.2f} s, "
                    f"{mon.travelled_m():.2f} m from the start"
                )
                sup.kill(f.node)
                f.done = True
            dead = [m for m in sup.dead() if m.name not in died]
            if dead:
                died += [m.name for m in dead]
                if watch is None:
                    watch = judge.StopWatch(mon.sim_now_s, cfg.stopped_speed_mps)
                    death_wall = time.monotonic()
                for m in dead:
                    self.log(f"bringup: {m.name} died (exit code {m.exit_code}), see {m.log_path}")
            if watch is not None:
                clock_dead = "emulator" in died or "roscore" in died
                watched = mon.sim_now_s - watch.t_death_s
                stalled = time.monotonic() - death_wall > 10.0 + 5.0 * cfg.death_watch_s
                if clock_dead or watched >= cfg.death_watch_s or stalled:
                    for t, v in list(mon.speed_log):
                        watch.add(t, v)
                    d = watch.summary()
                    d["nodes"] = died
                    return judge.ABORTED, f"node died: {', '.join(died)}", d
                continue
            if mon.outcome is not None:
                return mon.outcome, mon.reason, None
            if elapsed > cfg.timeout_s:
                if self.patrol and mon.goals_reached > 0:
                    return (
                        judge.COMPLETED,
                        f"patrol: {mon.goals_reached} goals in {cfg.timeout_s:.0f} s sim",
                        None,
                    )
                return judge.TIMEOUT, f"{cfg.timeout_s:.0f} s sim after the goal", None
            if time.monotonic() - wall0 > cfg.wall_timeout_s:
                return judge.TIMEOUT, f"wall-clock guard {cfg.wall_timeout_s:.0f} s", None

    # ------------------------------------------------------------------ run
    def run(self) -> RunResult:
        cfg, folder = self.cfg, self.folder
        wall0 = time.monotonic()
        outcome, reason, death = judge.FAILED, "", None
        goal_wall = sim_goal = sim_end = wall_end = None
        static_targets = None
        error: BaseException | None = None
        try:
            specs, static_targets = plan_nodes(cfg, self.scenario_file, self.scenario, folder)
            self._start_graph(specs)
            for k in ("ROS_MASTER_URI", "ROS_IP", "ROS_HOSTNAME", "ROS_LOG_DIR", "ROS_HOME"):
                os.environ[k] = self.sup.env[k]
            from adaptive_guide.ros.run_monitor import RunMonitor

            goals = patrol_goals(self.scenario) if self.patrol else None
            self.monitor = RunMonitor(
                cfg,
                self.scenario,
                goals[0] if goals else goal_of(self.scenario, static_targets),
                static_targets,
                relay_ground_truth=cfg.human_pose_source == "ground_truth",
                patrol=goals,
            )
            self._wait(self._graph_ready, "the graph's first messages")
            self.resources.maybe_sample({n: m.pid for n, m in self.sup.procs.items()}, 0.0, True)
            self.monitor.send_goal()
            goal_wall, sim_goal = time.monotonic(), self.monitor.sim_now_s
            self.log(
                f"bringup: graph up in {goal_wall - wall0:.1f} s, goal sent at sim {sim_goal:.2f} s"
            )
            outcome, reason, death = self._supervise()
            wall_end, sim_end = time.monotonic(), self.monitor.sim_now_s
            self.resources.maybe_sample(
                {n: m.pid for n, m in self.sup.procs.items()}, sim_end, True
            )
        except KeyboardInterrupt as e:
            outcome, reason, error = judge.INTERRUPTED, f"interrupted ({e or 'Ctrl-C'})", e
        except Exception as e:
            outcome, reason, error = judge.FAILED, f"{type(e).__name__}: {e}", e
        finally:
            self._shutdown()
        t_rep = time.monotonic()
        report = self._report(
            outcome, reason, death, wall0, goal_wall, sim_goal, wall_end, sim_end, static_targets
        )
        self.log(f"bringup: report and plots in {time.monotonic() - t_rep:.1f} s")
        summary = format_summary(report, folder)
        folder.summary.write_text(summary + "\n")
        code = {judge.REACHED: 0, judge.COMPLETED: 0, judge.INTERRUPTED: 130, judge.FAILED: 2}
        code = code.get(outcome, 1)
        if error is not None and not isinstance(error, KeyboardInterrupt):
            self.log(f"bringup: failed: {reason}")
        return RunResult(folder, report, summary, code)

    def _shutdown(self) -> None:
        if self.sup is None:
            return
        # a second Ctrl-C must not cut the shutdown short (that would leave processes behind)
        old = {}
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
                old[sig] = signal.signal(sig, signal.SIG_IGN)
        try:
            self._stop_everything()
        finally:
            for sig, handler in old.items():
                signal.signal(sig, handler)

    def _stop_everything(self) -> None:
        t0 = time.monotonic()
        names = [n for n in self.sup.procs if n != "roscore"]
        codes = self.sup.stop(names)
        if self.monitor is not None:
            self.monitor.shutdown()
        codes.update(self.sup.stop_all())
        killed = sorted(n for n, c in codes.items() if c == -9)
        self.log(
            f"bringup: stopped {len(codes)} processes in {time.monotonic() - t0:.1f} s"
            + (
                f" (SIGKILL after {self.cfg.stop_timeout_s:.0f} s: {', '.join(killed)})"
                if killed
                else ""
            )
        )
        if not self.sup.all_stopped():  # pragma: no cover - stop() SIGKILLs what is left
            self.log("bringup: WARNING: some process groups are still alive")

    def _report(
        self, outcome, reason, death, wall0, goal_wall, sim_goal, wall_end, sim_end, static_targets
    ) -> dict:
        cfg, mon = self.cfg, self.monitor
        trace = mon.trace if mon is not None else RunTrace()
        extras = mon.snapshot() if mon is not None else {}
        report = compute_report(
            trace,
            scenario=self.scenario.name,
            subject=cfg.subject_id,
            condition=cfg.condition,
            reached=outcome == judge.REACHED,
            contact_m=cfg.contact_m,
        )
        part = extras.get("part_min_clearance_m", {})
        te = extras.get("tracking_error") or {}
        walk_wall = (wall_end - goal_wall) if wall_end and goal_wall else None
        walk_sim = (sim_end - sim_goal) if sim_end is not None and sim_goal is not None else None
        report.update(
            run_id=folder_id(self.folder),
            outcome=outcome,
            reason=reason,
            planner=cfg.planner,
            human_pose_source=cfg.human_pose_source,
            seed=cfg.seed,
            goal=list(goal_of(self.scenario, static_targets)),
            timeout_s=cfg.timeout_s,
            real_time_factor=cfg.real_time_factor,
            achieved_real_time_factor=(walk_sim / walk_wall) if walk_wall and walk_sim else None,
            wall_s=walk_wall,
            startup_wall_s=(goal_wall - wall0) if goal_wall else None,
            outside_footprint_after_entry_pct=outside_footprint_after_entry_pct(trace),
            min_clearance_base_m=part.get("base"),
            min_clearance_arm_m=part.get("arm"),
            min_clearance_person_m=part.get("person"),
            planner_status=extras.get("planner_status"),
            goals_reached=extras.get("goals_reached"),
            tracking_error_mean_m=(te["sum_m"] / te["n"]) if te.get("n") else None,
            tracking_error_max_m=te.get("max_m") if te.get("n") else None,
            tracker_status=summarize_status(extras.get("tracker_status") or []),
            patrol=self.patrol,
            planner_text=extras.get("planner_text"),
            node_death=death,
            message_counts=extras.get("message_counts"),
            resources=self.resources.summary(),
            bag=str(self.folder.bag) if cfg.record_bag and self.folder.bag.exists() else None,
            commit=git_commit(),
        )
        if self.fault is not None:
            report["fault"] = {
                "node": self.fault.node,
                "at_s": self.fault.at_s,
                "after_m": self.fault.after_m,
                "injected": self.fault.done,
            }
        report = finite_or_none(report)
        self.folder.report.write_text(json.dumps(report, indent=1) + "\n")
        self.folder.resources.write_text(
            json.dumps(finite_or_none(self.resources.samples), indent=1) + "\n"
        )
        write_trace_csv(trace, self.folder.trace_csv)
        if self.make_plots and trace.t_s:
            from adaptive_guide.bringup import plots

            try:
                plots.plot_xy(
                    trace,
                    self.scenario,
                    self.folder.xy_plot,
                    extras,
                    map_msg=getattr(mon, "map_msg", None),
                )
                plots.plot_timeseries(trace, self.folder.time_plot)
            except Exception as e:  # a plot must not lose the report
                self.log(f"bringup: plots failed: {type(e).__name__}: {e}")
        return report


def folder_id(folder: RunFolder) -> str:
    return folder.run_id


def with_overrides(cfg: BringupParams, **kw: Any) -> BringupParams:
    """``cfg`` with the non-None keyword values replaced (validated again)."""
    return replace(cfg, **{k: v for k, v in kw.items() if v is not None})
