"""Running one bringup run: roscore, parameters, nodes, rosbag, supervision, shutdown.

ROS-free at import time and free of ``adaptive_guide.ros``: the ROS client that watches the run
(:class:`adaptive_guide.ros.run_monitor.RunMonitor`) is given as a factory (scripts/bringup
passes it), called only after the environment points at this run's own master, so rospy never
meets another master. Everything started here is stopped in ``finally``, on success, exception,
Ctrl-C or SIGTERM alike. What to start is :mod:`.planning`'s, what to write :mod:`.reporting`'s.
"""

from __future__ import annotations

import json
import os
import signal
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any, Protocol

import yaml

from adaptive_guide.bringup.config import BringupParams
from adaptive_guide.bringup.destination import DestinationPlan, with_destination_node
from adaptive_guide.bringup.patrol import PATROL_LOOP, PATROL_RANDOM, PatrolPlan, plan_patrol
from adaptive_guide.bringup.planning import NodeSpec, Target, goal_of, plan_nodes
from adaptive_guide.bringup.reporting import (
    RunTiming,
    format_summary,
    run_report,
    write_plots,
    write_run_files,
)
from adaptive_guide.bringup.resources import ResourceLog
from adaptive_guide.bringup.run_folder import RunFolder, make_run_id
from adaptive_guide.bringup.supervisor import (
    LOOPBACK_IP,
    LOOPBACK_SHIM,
    Supervisor,
    free_port,
    nodes_registered,
    ros_env,
    set_params,
    start_roscore,
)
from adaptive_guide.bringup.viewer import Viewer
from adaptive_guide.emulator.scenario import load_scenario, scenario_path
from adaptive_guide.evaluation import judge
from adaptive_guide.evaluation.clearance import ClearanceModel
from adaptive_guide.evaluation.judge import GoalJudge, load_goal_region
from adaptive_guide.evaluation.patrol import LOOP, SEQUENCE
from adaptive_guide.evaluation.trace import RunTrace
from adaptive_guide.robot_description import URDF_PATH

POLL_S = 0.02  # wall period of the supervision loop
ROS_ENV_KEYS = ("ROS_MASTER_URI", "ROS_IP", "ROS_HOSTNAME", "ROS_LOG_DIR", "ROS_HOME")
#: exit code of scripts/bringup per outcome (any other outcome: 1)
EXIT_CODES = {judge.REACHED: 0, judge.COMPLETED: 0, judge.INTERRUPTED: 130, judge.FAILED: 2}


class RunWatcher(Protocol):
    """What the runner uses of the ROS client watching the run (ros/run_monitor.RunMonitor)."""

    counts: dict[str, int]
    sim_now_s: float
    speed_log: Sequence[tuple[float, float]]
    outcome: str | None
    reason: str
    goals_reached: int
    trace: RunTrace
    map_msg: Any

    def subscribe_status(self) -> bool: ...
    def send_goal(self, reset_clock: bool = True) -> None: ...
    def elapsed_since_goal_s(self) -> float: ...
    def travelled_m(self) -> float: ...
    def snapshot(self) -> dict: ...
    def shutdown(self) -> None: ...


#: builds the watcher: (goal, judge, clearance model, sample rate, static targets, relay the
#: ground truth on /human_pose, patrol goals, their mode and budgets) as keywords
MonitorFactory = Callable[..., RunWatcher]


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

    def summary(self) -> dict:
        """The report's ``fault`` entry."""
        at, after = self.at_s, self.after_m
        return {"node": self.node, "at_s": at, "after_m": after, "injected": self.done}


@dataclass
class RunResult:
    folder: RunFolder
    report: dict
    summary: str
    exit_code: int
    extras: dict = field(default_factory=dict)


@dataclass
class _DeathWatch:
    """Nodes that died during the walk and the stop watch started at the first death."""

    died: list[str] = field(default_factory=list)
    watch: judge.StopWatch | None = None
    wall_s: float = 0.0  # monotonic time of the first death


class Bringup:
    """Run the whole graph once. ``run()`` never leaves a process behind."""

    def __init__(
        self,
        cfg: BringupParams,
        monitor_factory: MonitorFactory,
        run_id: str | None = None,
        out_dir: Path | None = None,
        fault: Fault | None = None,
        make_plots: bool = True,
        log: Callable[[str], None] = print,
        patrol: bool | str | None = None,
        rviz: str | None = None,
        rviz_snapshot_at_s: float = 5.0,
        destination: str | None = None,
    ):
        """``patrol``: None (one goal), "loop" (or True: the benchmarks' reference-path loop)
        or "random" (cfg.patrol_goals random goals on the planner's map, bringup/patrol.py).
        ``destination``: a place name of the planner's map, sent on /guide/destination
        (bringup/destination.py)."""
        self.destination = destination
        self.destination_plan: DestinationPlan | None = None
        self.cfg = cfg
        self.monitor_factory = monitor_factory
        self.fault = fault
        self.patrol = PATROL_LOOP if patrol is True else (patrol or None)
        self.patrol_plan: PatrolPlan | None = None
        self.make_plots = make_plots
        self.log = log
        self.scenario_file = scenario_path(cfg.scenario).resolve()
        self.scenario = load_scenario(cfg.scenario)
        default_id = make_run_id(cfg.scenario, cfg.subject_id, cfg.condition)
        self.folder = RunFolder.create(run_id, out_dir, default_id)
        self.sup: Supervisor | None = None
        self.monitor: RunWatcher | None = None
        self.resources = ResourceLog(cfg.resource_period_s)
        self.static_targets: list[Target] | None = None
        # rviz: None, "window" (--rviz) or "snapshot" (--rviz-snapshot: Xvfb, <run>/rviz.png)
        self.rviz, self.rviz_snapshot_at_s = rviz, rviz_snapshot_at_s
        self.viewer: Viewer | None = None

    # ------------------------------------------------------------------ start
    def _write_params(self, specs: list[NodeSpec]) -> dict[str, Any]:
        """Every node's parameters into params/ of the run folder; the master's values."""
        # the URDF for robot_state_publisher and rviz, as launch/robot.launch sets it
        params: dict[str, Any] = {
            "/use_sim_time": True,
            "/robot_description": URDF_PATH.read_text(),
        }
        for s in specs:
            params[f"/{s.name}"] = s.params
            text = yaml.safe_dump(s.params, sort_keys=False)
            (self.folder.params / f"{s.name}.yaml").write_text(text)
        cfg_data = json.loads(json.dumps(asdict(self.cfg)))
        (self.folder.params / "bringup.yaml").write_text(yaml.safe_dump(cfg_data, sort_keys=False))
        return params

    def _start_graph(self, specs: list[NodeSpec]) -> None:
        cfg, folder = self.cfg, self.folder
        ros_ip = cfg.ros_ip or None  # "" = loopback only (every listening socket)
        port = free_port(ros_ip or LOOPBACK_IP)
        env = ros_env(port, folder.ros_logs, ros_ip=ros_ip)
        self.sup = Supervisor(env, folder.logs, cfg.stop_timeout_s, pids_path=folder.pids)
        self.log(f"bringup: roscore on {ros_ip or LOOPBACK_IP}:{port}, run folder {folder.root}")
        if str(LOOPBACK_SHIM) not in env.get("LD_PRELOAD", ""):
            self.log(f"bringup: WARNING: no {LOOPBACK_SHIM} (scripts/setup build): C++ nodes' "
                     "XML-RPC servers will listen on every interface")  # fmt: skip
        start_roscore(self.sup, port, cfg.startup_timeout_s)
        uri = env["ROS_MASTER_URI"]
        set_params(uri, self._write_params(specs))
        if self.rviz is not None:  # early (its first frames are slow), after /use_sim_time
            self.viewer = Viewer(self.sup, self.rviz, folder.root / "rviz.png",
                                 self.rviz_snapshot_at_s, log=self.log)  # fmt: skip
            self.viewer.start()
        listeners = [s for s in specs if s.name != "emulator"]
        for s in listeners:
            if s.executable:
                self.sup.start(s.name, [s.executable, f"__name:={s.name}", *s.args])
            else:
                self.sup.start_node(s.name, *s.args)
        recorder = ["bringup_rosbag"] if cfg.record_bag else []
        if cfg.record_bag:  # before the clock starts, so the bag has the whole walk
            self.sup.start(
                "rosbag",
                ["rosbag", "record", "-O", str(folder.bag), "__name:=bringup_rosbag",
                 *cfg.bag_topics],
            )  # fmt: skip
        # the rest must be listening before the emulator starts the clock
        names = [s.name for s in listeners]
        self._wait(lambda: nodes_registered(uri, names, recorder), "nodes to register")
        self.sup.start_node("emulator")

    def _wait(self, ready: Callable[[], bool], what: str) -> None:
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

    def _start_monitor(self) -> None:
        """The watcher, once this process's environment points at the run's master."""
        cfg = self.cfg
        for k in ROS_ENV_KEYS:
            os.environ[k] = self.sup.env[k]
        plan = self.patrol_plan
        goals = plan.goals if plan is not None else None
        goal = goals[0] if goals else self._goal()
        dest = self.destination_plan
        self.monitor = self.monitor_factory(
            **({"destination": dest.asked} if dest is not None else {}),
            goal=goal,
            judge=GoalJudge(goal[:2], load_goal_region("bringup"), cfg.uses_planner_node),
            clearance=ClearanceModel(self.scenario, cfg.person_radius_m, cfg.arm_radius_m),
            sample_rate_hz=cfg.sample_rate_hz,
            static_targets=self.static_targets,
            relay_ground_truth=cfg.human_pose_source == "ground_truth",
            patrol=goals,
            patrol_mode=SEQUENCE if plan is not None and plan.kind == PATROL_RANDOM else LOOP,
            patrol_budgets_s=plan.budgets_s if plan is not None else None,
            contact_m=cfg.contact_m,  # the same contact threshold as the report's collisions
        )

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
        # the supervisor's first (latched) state: it is judging, so the limit flows
        return not self.cfg.safety_supervisor or c.get("safety_state", 0) > 0

    # ------------------------------------------------------------------ supervise
    def _sample_resources(self, sim_s: float, force: bool = False) -> None:
        self.resources.maybe_sample({n: m.pid for n, m in self.sup.procs.items()}, sim_s, force)

    def _inject_fault(self) -> None:
        f, mon = self.fault, self.monitor
        elapsed = mon.elapsed_since_goal_s()
        if f is not None and f.due(elapsed, mon.travelled_m()):
            self.log(
                f"bringup: fault injection: SIGKILL {f.node} at {elapsed:.2f} s, "
                f"{mon.travelled_m():.2f} m from the start"
            )
            self.sup.kill(f.node)
            f.done = True

    def _note_deaths(self, deaths: _DeathWatch) -> None:
        dead = [m for m in self.sup.dead() if m.name not in deaths.died]
        if not dead:
            return
        deaths.died += [m.name for m in dead]
        if deaths.watch is None:
            deaths.watch = judge.StopWatch(self.monitor.sim_now_s, self.cfg.stopped_speed_mps)
            deaths.wall_s = time.monotonic()
        for m in dead:
            self.log(f"bringup: {m.name} died (exit code {m.exit_code}), see {m.log_path}")

    def _death_verdict(self, deaths: _DeathWatch) -> tuple[str, str, dict] | None:
        """After a death: the base is watched for death_watch_s (sim), then the run aborts."""
        cfg, mon, watch = self.cfg, self.monitor, deaths.watch
        clock_dead = "emulator" in deaths.died or "roscore" in deaths.died
        watched = mon.sim_now_s - watch.t_death_s
        stalled = time.monotonic() - deaths.wall_s > 10.0 + 5.0 * cfg.death_watch_s
        if not (clock_dead or watched >= cfg.death_watch_s or stalled):
            return None
        for t, v in list(mon.speed_log):
            watch.add(t, v)
        d = watch.summary()
        d["nodes"] = deaths.died
        return judge.ABORTED, f"node died: {', '.join(deaths.died)}", d

    def _timeout_verdict(self, wall0: float) -> tuple[str, str, None] | None:
        cfg, mon = self.cfg, self.monitor
        if mon.elapsed_since_goal_s() > cfg.timeout_s:
            if self.patrol == PATROL_LOOP and mon.goals_reached > 0:
                why = f"patrol: {mon.goals_reached} goals in {cfg.timeout_s:.0f} s sim"
                return judge.COMPLETED, why, None
            return judge.TIMEOUT, f"{cfg.timeout_s:.0f} s sim after the goal", None
        if time.monotonic() - wall0 > cfg.wall_timeout_s:
            return judge.TIMEOUT, f"wall-clock guard {cfg.wall_timeout_s:.0f} s", None
        return None

    def _supervise(self) -> tuple[str, str, dict | None]:
        """Until an outcome: (outcome, reason, node death summary or None)."""
        wall0 = time.monotonic()
        deaths = _DeathWatch()
        while True:
            time.sleep(POLL_S)
            self._sample_resources(self.monitor.sim_now_s)
            self._inject_fault()
            if self.viewer is not None and self.viewer.due(self.monitor.elapsed_since_goal_s()):
                self.viewer.snapshot()
            self._note_deaths(deaths)
            if deaths.watch is not None:
                verdict = self._death_verdict(deaths)
                if verdict is not None:
                    return verdict
                continue
            if self.monitor.outcome is not None:
                return self.monitor.outcome, self.monitor.reason, None
            verdict = self._timeout_verdict(wall0)
            if verdict is not None:
                return verdict

    # ------------------------------------------------------------------ run
    def _walk(self, timing: RunTiming) -> tuple[str, str, dict | None]:
        """Start everything, send the goal, supervise until an outcome."""
        specs, self.static_targets = plan_nodes(
            self.cfg, self.scenario_file, self.scenario, self.folder.root
        )
        if self.destination is not None and self.patrol is not None:
            raise ValueError("--destination and --patrol do not go together")
        specs, self.destination_plan = with_destination_node(specs, self.destination)
        if self.destination_plan is not None:
            d = self.destination_plan
            self.log(f"bringup: destination {d.asked!r} = place {d.place} at {d.goal}")
        self._plan_patrol(specs)
        self._start_graph(specs)
        self._start_monitor()
        self._wait(self._graph_ready, "the graph's first messages")
        self._sample_resources(0.0, True)
        self.monitor.send_goal()
        timing.goal_wall_s, timing.sim_goal_s = time.monotonic(), self.monitor.sim_now_s
        self.log(
            f"bringup: graph up in {timing.goal_wall_s - timing.wall0_s:.1f} s, goal sent at "
            f"sim {timing.sim_goal_s:.2f} s"
        )
        verdict = self._supervise()
        if self.viewer is not None:  # a run that ended before the snapshot's time
            self.viewer.snapshot()
        timing.wall_end_s, timing.sim_end_s = time.monotonic(), self.monitor.sim_now_s
        self._sample_resources(timing.sim_end_s, True)
        return verdict

    def _plan_patrol(self, specs: list[NodeSpec]) -> None:
        """The patrol's goals (before anything starts: a patrol that cannot be planned fails
        the run with the picker's reason); a random patrol's timeouts cover its budgets."""
        cfg = self.cfg
        rp = cfg.random_patrol
        self.patrol_plan = plan_patrol(
            self.patrol, specs, self.scenario, cfg.patrol_goals, cfg.seed, rp
        )
        plan = self.patrol_plan
        if plan is None or plan.budgets_s is None:
            return
        total_s = sum(plan.budgets_s) + rp.goal_base_time_s
        self.cfg = replace(
            cfg,
            timeout_s=max(cfg.timeout_s, total_s),
            wall_timeout_s=max(cfg.wall_timeout_s, 3.0 * total_s),
        )
        for i, (g, p) in enumerate(zip(plan.goals, plan.picked, strict=True)):
            self.log(
                f"bringup: patrol goal {i + 1}/{len(plan.goals)} ({g[0]:.2f}, {g[1]:.2f}, "
                f"{g[2]:.2f}): plan {p.path_length_m:.1f} m, budget {plan.budgets_s[i]:.0f} s"
            )

    def run(self) -> RunResult:
        timing = RunTiming(time.monotonic())
        outcome, reason, death = judge.FAILED, "", None
        error: BaseException | None = None
        try:
            outcome, reason, death = self._walk(timing)
        except KeyboardInterrupt as e:
            outcome, reason, error = judge.INTERRUPTED, f"interrupted ({e or 'Ctrl-C'})", e
        except Exception as e:
            outcome, reason, error = judge.FAILED, f"{type(e).__name__}: {e}", e
        finally:
            self._shutdown()
        t_rep = time.monotonic()
        report = self._report(outcome, reason, death, timing)
        self.log(f"bringup: report and plots in {time.monotonic() - t_rep:.1f} s")
        summary = format_summary(report, self.folder)
        self.folder.summary.write_text(summary + "\n")
        if error is not None and not isinstance(error, KeyboardInterrupt):
            self.log(f"bringup: failed: {reason}")
        return RunResult(self.folder, report, summary, EXIT_CODES.get(outcome, 1))

    def _report(self, outcome: str, reason: str, death: dict | None, timing: RunTiming) -> dict:
        mon, folder = self.monitor, self.folder
        trace = mon.trace if mon is not None else RunTrace()
        extras = mon.snapshot() if mon is not None else {}
        report = run_report(
            self.cfg,
            self.scenario,
            trace,
            extras,
            run_id=folder.run_id,
            outcome=outcome,
            reason=reason,
            goal=self._goal(),
            timing=timing,
            death=death,
            patrol=self.patrol is not None,
            patrol_plan=self.patrol_plan.report() if self.patrol_plan is not None else None,
            resources=self.resources.summary(),
            bag=str(folder.bag) if self.cfg.record_bag and folder.bag.exists() else None,
            fault=self.fault.summary() if self.fault is not None else None,
        )
        write_run_files(folder, report, trace, self.resources.samples)
        if self.make_plots:
            map_msg = getattr(mon, "map_msg", None)
            write_plots(folder, trace, self.scenario, extras, map_msg, self.log)
        return report

    def _goal(self) -> Target:
        """X_B_goal: the --destination place's pose, else the scenario's goal."""
        if self.destination_plan is not None:
            return self.destination_plan.goal
        return goal_of(self.scenario, self.static_targets)

    # ------------------------------------------------------------------ stop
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
        grace = f" (SIGKILL after {self.cfg.stop_timeout_s:.0f} s: {', '.join(killed)})"
        self.log(
            f"bringup: stopped {len(codes)} processes in {time.monotonic() - t0:.1f} s"
            + (grace if killed else "")
        )
        if not self.sup.all_stopped():  # pragma: no cover - stop() SIGKILLs what is left
            self.log("bringup: WARNING: some process groups are still alive")


def with_overrides(cfg: BringupParams, **kw: Any) -> BringupParams:
    """``cfg`` with the non-None keyword values replaced (validated again)."""
    return replace(cfg, **{k: v for k, v in kw.items() if v is not None})
