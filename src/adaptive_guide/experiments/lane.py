"""The in-process lane: one trial of the guided walk without a roscore.

:func:`run_trial` steps the PyBullet :class:`~adaptive_guide.emulator.Emulator` and the
guidance nodes' own per-cycle steps (:mod:`adaptive_guide.guidance.steps`, the classes the
nodes in nodes/ wrap), each at its node's rate (config/<node>.yaml); what a node publishes goes
to its subscribers' ``on_*`` methods at once (:class:`LaneSteps`):

- every scan (25 Hz per scanner): ``legs_tracker`` core on the emulator's scan -> Σ_H in
  base_link, stamped with the scan, to adaptive_pulling's step, which moves it into odom with
  the base pose at that stamp as the node does with /odom (:class:`ScanFeed`);
- every 1 / rate_hz of the guidance nodes (50 Hz): ``HumanGuidanceStep`` (Alg. 1) with the last
  y_A_adaptive -> X_B_target, X̂_EE_des, X_H_des; X̂_EE_des -> the emulator controller's
  equilibrium (set_equilibrium, odom); ``AdaptivePullingStep`` (eqs. 13-17) on the tracker's Σ_H
  and X_H_des -> k_x, k_ŷ, k_z (set_stiffness), α_B, y_A_adaptive; ``VirtualTorquesStep``
  (eqs. 18-24) -> τ_B^vir;
- every t_s of ``BaseAdmittanceStep`` (100 Hz): eq. 12 with τ_B^ext from the emulator's
  ee_wrench (arm_link0 axes, acting at the measured handle) -> the emulator's cmd_vel;
- /odom after every tick; the emulator's physics runs at 1 kHz in between.

Within one 50 Hz tick the chain runs in the nodes' data order, human_guidance using the
y_A_adaptive of the previous tick (the loop human_guidance -> adaptive_pulling ->
human_guidance has one tick of delay, as two timers on ROS have).

The target source (:class:`TargetSource`) is a predefined list (the validation study) or
nodes/obstacle_avoidance's core (:class:`adaptive_guide.experiments.poc.PlannerTargets`), which
gets /odom, every scan and /human_pose as they happen and runs its cycle at its timer's rate.

A trial ends by the ROS lane's judge (:class:`adaptive_guide.evaluation.judge.GoalJudge`: the
base and the ground-truth Σ_H in the goal region of config/goal_region.yaml; with the planner,
as in the ROS lane, the base has arrived when the planner reports SUCCEEDED), on the planner's
abort, or at the timeout. The metrics come from
:func:`adaptive_guide.evaluation.report.compute_report` on a
:class:`~adaptive_guide.evaluation.trace.RunTrace` recorded at ``record_rate_hz``
(ground-truth Σ_H), the contact episodes (:class:`~adaptive_guide.evaluation.contacts.ContactLog`,
with the emulator's ``pedestrian_states()``) and the target source's status texts (holds).
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import Protocol

import numpy as np
from threadpoolctl import threadpool_limits

from adaptive_guide import robot_description as rd
from adaptive_guide.evaluation.clearance import ClearanceModel
from adaptive_guide.evaluation.contacts import ContactLog
from adaptive_guide.evaluation.fault_events import FaultEventLog
from adaptive_guide.evaluation.fault_response import fault_keys
from adaptive_guide.evaluation.holds import StatusTexts
from adaptive_guide.evaluation.judge import (
    ABORTED,
    REACHED,
    TIMEOUT,
    GoalJudge,
    GoalRegion,
    load_goal_region,
)
from adaptive_guide.evaluation.report import compute_report
from adaptive_guide.evaluation.safety_log import safety_stops
from adaptive_guide.evaluation.trace import RunTrace
from adaptive_guide.experiments.comfort import comfort_figures
from adaptive_guide.experiments.config import (
    ExperimentParams,
    TrialParams,
    load_experiment_params,
)
from adaptive_guide.experiments.trajectory import predefined_targets
from adaptive_guide.geometry import Pose2D
from adaptive_guide.guidance.adaptive_pulling import AdaptivePullingParams, PullingOutput
from adaptive_guide.guidance.base_admittance import BaseAdmittanceParams
from adaptive_guide.guidance.human_guidance import GuidanceOutput, HumanGuidanceParams
from adaptive_guide.guidance.steps import (
    AdaptivePullingStep,
    ArmMount,
    BaseAdmittanceStep,
    HumanGuidanceStep,
    VirtualTorquesStep,
)
from adaptive_guide.guidance.virtual_torques import VirtualTorquesParams
from adaptive_guide.params import load_yaml

log = logging.getLogger("adaptive_guide.experiments")

CONFIG_DIR = rd.PACKAGE_ROOT / "config"


@dataclass(frozen=True)
class NodeParams:
    """The parameters of the nodes the lane stands in for (config/<node>.yaml)."""

    human_guidance: HumanGuidanceParams
    adaptive_pulling: AdaptivePullingParams
    virtual_torques: VirtualTorquesParams
    base_admittance: BaseAdmittanceParams
    legs_tracker: object  # LegsTrackerParams
    emulator: object  # EmulatorParams


def _load(cls, name: str):
    path = CONFIG_DIR / f"{name}.yaml"
    return load_yaml(cls, path, strict=False) if path.exists() else cls()


def load_node_params() -> NodeParams:
    """config/<node>.yaml of each node (its defaults where a file does not exist yet)."""
    from adaptive_guide.emulator import EmulatorParams
    from adaptive_guide.legs import LegsTrackerParams

    return NodeParams(
        human_guidance=_load(HumanGuidanceParams, "human_guidance"),
        adaptive_pulling=_load(AdaptivePullingParams, "adaptive_pulling"),
        virtual_torques=_load(VirtualTorquesParams, "virtual_torques"),
        base_admittance=_load(BaseAdmittanceParams, "base_admittance"),
        legs_tracker=_load(LegsTrackerParams, "legs_tracker"),
        emulator=_load(EmulatorParams, "emulator"),
    )


class TargetSource(Protocol):
    """Where X_B_targets come from: a predefined list, or the obstacle avoidance planner
    (nodes/obstacle_avoidance's core). The lane hands it what that node subscribes to, as it
    happens (``on_odom``, ``on_scan``, ``on_human``), and calls ``update`` every tick."""

    @property
    def uses_planner(self) -> bool:
        """The targets come from the planner: the base has arrived when it reports SUCCEEDED
        (GoalJudge's ``base_from_planner``, as the ROS lane with the planner node)."""

    @property
    def aborted(self) -> bool:
        """The planner gave up (ABORTED, or the goal was rejected): the trial ends."""

    @property
    def succeeded(self) -> bool:
        """The planner reports SUCCEEDED (the base within its goal tolerance)."""

    @property
    def text(self) -> str:
        """The planner's status text (why it aborted)."""

    @property
    def hold_published(self) -> bool | None:
        """What the last ``update`` published on /obstacle_avoidance/hold (None: nothing, as
        a cycle between the node's timer ticks or one without a pose)."""

    def bind(self, emu) -> None:
        """The trial's emulator exists (before the first tick)."""

    def on_odom(self, t_s: float, pose: Pose2D, twist: tuple[float, float, float]) -> None:
        """/odom at sim time ``t_s`` [s]: base_link in odom and its velocity in base_link."""

    def on_scan(self, now_s: float, scan) -> None:
        """A scan of the emulator (its frame, its stamp) received at sim time ``now_s``."""

    def on_human(self, now_s: float, stamp_s: float, xy: Sequence[float], frame_id: str) -> None:
        """/human_pose: Σ_H (x, y) [m] in ``frame_id`` stamped ``stamp_s``, at ``now_s``."""

    def update(self, t_s: float) -> list[Pose2D] | None:
        """New X_B_targets (odom) at sim time ``t_s`` [s], or None to keep the last ones."""

    def goal(self) -> Pose2D:
        """X_B_goal: the trial has reached it when the base and the person are in the goal
        region around it (evaluation.judge.GoalJudge)."""


class FixedTargets:
    """The validation study's predefined trajectory (paper Sec. III-B): set once, as
    nodes/human_guidance's ``targets_file``; no planner (so never aborted or succeeded)."""

    uses_planner = False
    aborted = False
    succeeded = False
    text = ""
    hold_published = None  # no planner: no /obstacle_avoidance/hold

    def __init__(self, targets: Sequence[Pose2D]):
        self.targets = list(targets)
        self._sent = False

    def bind(self, emu) -> None:
        pass

    def on_odom(self, t_s: float, pose: Pose2D, twist: tuple[float, float, float]) -> None:
        pass

    def on_scan(self, now_s: float, scan) -> None:
        pass

    def on_human(self, now_s: float, stamp_s: float, xy: Sequence[float], frame_id: str) -> None:
        pass

    def update(self, t_s: float) -> list[Pose2D] | None:
        if self._sent:
            return None
        self._sent = True
        return self.targets

    def goal(self) -> Pose2D:
        return self.targets[-1]


@dataclass
class TrialResult:
    """One trial: the report (INTERFACES.md keys and more), its trace and a few extras."""

    report: dict
    trace: RunTrace
    extras: dict = field(default_factory=dict)


def drifted_subject(subject_id: int, drift_scale: float):
    """The emulator's subject with its veering (Kallie et al. 2007: initial heading error,
    per-step bias, per-step variable error) scaled by ``drift_scale``."""
    from adaptive_guide.emulator import subject

    s = subject(subject_id)
    if drift_scale == 1.0:
        return s
    return replace(
        s,
        initial_heading_sigma_rad=s.initial_heading_sigma_rad * drift_scale,
        step_bias_rad=s.step_bias_rad * drift_scale,
        step_sigma_rad=s.step_sigma_rad * drift_scale,
    )


@dataclass(frozen=True)
class TrialMeta:
    """What a trial is (its report's identity keys) and how Σ_H is obtained."""

    scenario: str
    subject: int
    condition: str
    seed: int
    drift_scale: float = 1.0
    merge_scans: bool = False
    human_pose: str = "legs_tracker"  # or "ground_truth" (the bringup's --human-pose)


def run_trial(
    scenario: str = "open_lab",
    subject: int = 1,
    condition: str = "adaptive",
    seed: int = 0,
    *,
    targets: Sequence[Pose2D] | TargetSource | None = None,
    params: ExperimentParams | None = None,
    nodes: NodeParams | None = None,
    drift_scale: float = 1.0,
    timeout_s: float | None = None,
    scenario_obj=None,
    on_tick: Callable[[float, dict], None] | None = None,
    merge_scans: bool = False,
    human_pose: str = "legs_tracker",
    goal_region: GoalRegion | None = None,
    safety: bool = False,
    walker_subject: object | None = None,
) -> TrialResult:
    """One guided walk in-process. ``condition``: "adaptive" or "baseline" (k_y = 0, no shift).

    targets: X_B_targets in odom (default: the predefined trajectory of config/experiment.yaml)
    or a TargetSource (the obstacle avoidance planner). scenario_obj: a Scenario overriding the
    name (e.g. with an added pedestrian). goal_region: the end of the trial, as the ROS lane's
    (config/goal_region.yaml; default its "validation" radii; with the planner only the person
    radius matters: the base has arrived on SUCCEEDED). Returns the report, the trace and extras
    (``wall_time_s``, ``sim_time_s``, ``scans``). safety: the safety supervisor's core in the
    loop (:mod:`.lane_safety`, config/safety_supervisor.yaml), report.json's ``safety_stops``.
    walker_subject: an emulator ``Subject`` to walk instead of ``subject`` scaled by
    ``drift_scale`` (a parameter sweep's walker overrides).
    """
    import pybullet as p

    from adaptive_guide.legs import LegsTracker

    wall0 = time.perf_counter()
    cpu0 = time.process_time()
    params = params or load_experiment_params()
    nodes = nodes or load_node_params()
    meta = TrialMeta(scenario, subject, condition, seed, drift_scale, merge_scans, human_pose)
    source = _target_source(targets, params)
    cid = p.connect(p.DIRECT)
    try:
        emu = _make_emulator(cid, nodes, params.trial, meta, scenario_obj, walker_subject)
        source.bind(emu)  # e.g. the planner takes the lasers' mounts
        run = LaneRun(
            emu=emu,
            steps=LaneSteps(nodes, condition),
            tracker=LegsTracker(nodes.legs_tracker, warn=log.debug, info=log.debug),
            source=source,
            nodes=nodes,
            trial=params.trial,
            meta=meta,
            timeout_s=timeout_s if timeout_s is not None else params.trial.timeout_s,
            on_tick=on_tick,
            wall0=wall0,
            goal_region=goal_region or load_goal_region("validation"),
            safety=_lane_safety(nodes) if safety else None,
        )
        with threadpool_limits(1):  # sklearn's DBSCAN threads cost 7x on ~100 points
            res = _run(run)
        res.report["cpu_time_s"] = time.process_time() - cpu0
        return res
    finally:
        p.disconnect(cid)


def _lane_safety(nodes: NodeParams):
    from adaptive_guide.experiments.lane_safety import LaneSafety
    from adaptive_guide.safety import SafetySupervisorParams

    params = load_yaml(SafetySupervisorParams, CONFIG_DIR / "safety_supervisor.yaml")
    return LaneSafety(params, nodes.base_admittance.sample_time_s)


def _target_source(targets, params: ExperimentParams) -> TargetSource:
    """A TargetSource as given, or FixedTargets of a list (default: the validation study's)."""
    if targets is None:
        v = params.validation
        targets = predefined_targets(v.waypoints_m, v.corner_radius_m, v.target_spacing_m)
    return targets if hasattr(targets, "update") else FixedTargets(targets)


def _make_emulator(
    cid: int, nodes: NodeParams, tp: TrialParams, meta: TrialMeta, scenario_obj, walker=None
):
    """The trial's emulator: scenario, subject (drift scaled), seed; the impedance axes."""
    from adaptive_guide.emulator import Emulator

    emu = Emulator(
        cid,
        nodes.emulator,
        scenario=scenario_obj if scenario_obj is not None else meta.scenario,
        subject_id=meta.subject,
        seed=meta.seed,
        walker_subject=walker or drifted_subject(meta.subject, meta.drift_scale),
    )
    if tp.impedance_axes == "base":
        # U stays the initial identity basis of arm_link0: a_x along the base's x axis
        emu.controller.set_min_axis_step(1.0)  # 1 m per 1 ms cycle: never
    return emu


class LaneSteps:
    """The four nodes' per-cycle steps (:mod:`adaptive_guide.guidance.steps`) wired as the ROS
    graph wires them, each run every 1 / rate_hz of its node on the lane's tick (t_s of
    base_admittance); what a node publishes goes to its subscribers' ``on_*`` at once."""

    def __init__(self, nodes: NodeParams, condition: str):
        self.ts = nodes.base_admittance.sample_time_s  # the lane's tick: base_admittance's t_s
        self.hg = HumanGuidanceStep(nodes.human_guidance)
        self.ap = AdaptivePullingStep(replace(nodes.adaptive_pulling, mode=condition))
        self.vt = VirtualTorquesStep(nodes.virtual_torques)
        arm = ArmMount.from_urdf(rd.urdf_xml(), rd.BASE_LINK, rd.ARM_BASE_LINK)
        self.adm = BaseAdmittanceStep(nodes.base_admittance, arm)
        self.every_hg = self._every(nodes.human_guidance.rate_hz)
        self.every_ap = self._every(nodes.adaptive_pulling.rate_hz)
        self.every_vt = self._every(nodes.virtual_torques.rate_hz)
        self.odom_frame = nodes.adaptive_pulling.odom_frame
        self.base_frame = nodes.adaptive_pulling.base_frame
        self.out: GuidanceOutput | None = None  # human_guidance's last output
        self.pull: PullingOutput = self.ap.core.lost()  # adaptive_pulling's last output
        self.hand_force: tuple[float, float, float] = (0.0, 0.0, 0.0)  # ee_wrench's force [N]
        self.n_lost = 0  # adaptive_pulling cycles without a fresh Σ_H or Σ_H_des

    def _every(self, rate_hz: float) -> int:
        return max(1, round(1.0 / (rate_hz * self.ts)))

    def on_odom(self, t: float, base: Pose2D) -> None:
        """/odom (X_B) stamped ``t`` [s], to its subscribers (all nodes but base_admittance)."""
        self.hg.on_odom(t, base)
        self.ap.on_odom(t, t, base)
        self.vt.on_odom(t, base)

    def tick(self, k: int, t: float, emu) -> None:
        """Tick ``k`` at sim time ``t`` [s]: the nodes due at this tick, in data order
        (human_guidance uses the y_A_adaptive of the previous tick, as two ROS timers do)."""
        if k % self.every_hg == 0:  # human_guidance (Alg. 1)
            self.out = out = self.hg.step(t)
            if out is not None:
                e = out.ee_des_hat
                emu.set_equilibrium((e.x, e.y, out.ee_z_m), out.ee_quaternion_xyzw, frame="odom")
                self.ap.on_desired(t, out.human_des, self.odom_frame)
                self.vt.on_target(t, out.base_target, self.odom_frame)
        if k % self.every_ap == 0:  # adaptive_pulling (eqs. 13-17) on the tracker's Σ_H
            self.pull = pull = self.ap.step(t)
            self.n_lost += self.ap.missing is not None
            emu.set_stiffness(list(pull.stiffness_n_per_m))
            self.hg.on_y_adaptive(t, pull.y_adaptive_m)
            self.vt.on_alpha(t, pull.alpha_b)
        if k % self.every_vt == 0:  # virtual_torques (eqs. 18-24)
            self.adm.on_virtual_torques(t, self.vt.step(t), self.base_frame)
        # base_admittance (eq. 12), τ_ext: the hand's wrench (arm_link0 axes) at the handle
        f, m = emu.ee_wrench()
        ee_a, _ = emu.ee_pose()
        self.hand_force = f
        self.adm.on_ee_pose(ee_a, rd.ARM_BASE_LINK)
        self.adm.on_wrench(t, f, m, rd.ARM_BASE_LINK)
        v = self.adm.step(t)
        emu.set_cmd_vel(float(v[0]), float(v[1]), float(v[2]))


@dataclass
class LaneRun:
    """Everything one trial's loop needs (:func:`_run`)."""

    emu: object  # adaptive_guide.emulator.Emulator
    steps: LaneSteps
    tracker: object  # adaptive_guide.legs.LegsTracker
    source: TargetSource
    nodes: NodeParams
    trial: TrialParams
    meta: TrialMeta
    timeout_s: float
    on_tick: Callable[[float, dict], None] | None = None
    wall0: float = 0.0  # perf_counter at the trial's start
    goal_region: GoalRegion = field(default_factory=lambda: load_goal_region("validation"))
    safety: object | None = None  # lane_safety.LaneSafety, or None (no supervisor)


class ScanFeed:
    """nodes/legs_tracker in the lane: the tracker on every scan (or, ``merge_scans``, on each
    rear scan merged with the latest front one); Σ_H goes to adaptive_pulling in base_link,
    stamped with its scan, as /human_pose."""

    def __init__(self, tracker, sensors: dict, merge_scans: bool):
        self.tracker = tracker
        self.sensors = sensors  # laser frame -> its mount in base_link
        self.merge_scans = merge_scans
        self.last_front = None  # the latest front scan, merged into the next rear scan
        self.n_scans = 0
        self.safety = None  # lane_safety.LaneSafety: the scans and the tracker's outputs too

    def feed(
        self, scans: list, steps: LaneSteps, source: TargetSource, now_s: float, emu=None
    ) -> None:
        """The scans cast during the last tick; Σ_H to adaptive_pulling's step and to the
        target source (obstacle_avoidance's /human_pose), received at ``now_s`` [s]. With
        ``emu``, the tracker gets what the node reads from tf per scan: the base in odom and
        the handle (ee_link) in base_link (the scans were cast within this tick)."""
        base_in_odom, handle_xy = _moving_frames(self.tracker, emu)
        for s in scans:
            self.n_scans += 1
            if self.safety is not None:
                self.safety.on_scan(now_s, s.frame_id, s.stamp_s)
            if self.merge_scans and s.frame_id != rd.REAR_LASER:
                self.last_front = s
                continue
            res = _track_scan(
                self.tracker,
                s,
                self.sensors,
                self.last_front if self.merge_scans else None,
                base_in_odom,
                handle_xy,
            )
            xy = None
            if res.person_xy is not None:
                xy = (float(res.person_xy[0]), float(res.person_xy[1]))
                steps.ap.on_human(s.stamp_s, s.stamp_s, xy, steps.base_frame)
                source.on_human(now_s, s.stamp_s, xy, steps.base_frame)
            if self.safety is not None:
                self.safety.on_tracker(now_s, res.status.value, xy, s.stamp_s)


def _sensor_poses(emu) -> dict[str, Pose2D]:
    """The lasers' mounts in base_link (the legs tracker's sensor poses)."""
    frames = emu.static_frames()
    return {
        name: Pose2D(frames[name].x, frames[name].y, frames[name].yaw)
        for name in (rd.FRONT_LASER, rd.REAR_LASER)
    }


def _moving_frames(tracker, emu) -> tuple[Pose2D | None, np.ndarray | None]:
    """(base_link in odom, the handle in base_link) as nodes/legs_tracker looks them up in tf
    (none without emu, or when the tracker's odom_frame / handle_frame are off)."""
    if emu is None:
        return None, None
    base = Pose2D(*emu.base_pose())
    odom = base if tracker.p.odom_frame else None
    handle = None
    if tracker.p.handle_frame:
        ex, ey, _ = emu.ee_position_odom()
        handle = np.array(base.inverse().transform_point(ex, ey))
    return odom, handle


def _track_scan(tracker, scan, sensors: dict, front, base_in_odom=None, handle_xy=None) -> object:
    """The legs tracker on one scan (as nodes/legs_tracker) or, with ``front``, on the rear scan
    merged with the latest front scan (both moved into base_link; stamp = the rear scan's)."""
    if front is None:
        return tracker.process_scan(
            scan.stamp_s,
            scan.ranges,
            scan.angle_min,
            scan.angle_increment,
            scan.range_min,
            scan.range_max,
            sensors[scan.frame_id],
            source=scan.frame_id,
            base_in_odom=base_in_odom,
            handle_xy=handle_xy,
        )
    from adaptive_guide.legs import ranges_to_points

    pts, origins = [], []
    for s in (scan, front):
        sp = ranges_to_points(s.ranges, s.angle_min, s.angle_increment, s.range_min, s.range_max)
        pose = sensors[s.frame_id]
        if len(sp.points):
            pts.append(pose.apply(sp.points))
        origins.append((pose.x, pose.y))
    cloud = np.vstack(pts) if pts else np.zeros((0, 2))
    # the rear scanner's origin: the side that sees the person behind the base
    return tracker.process_points(
        scan.stamp_s, cloud, np.asarray(origins[0]), base_in_odom=base_in_odom, handle_xy=handle_xy
    )


class Recorder:
    """The trial's measurements: the RunTrace at ``record_rate_hz`` (ground-truth Σ_H); the
    clearance at ``clearance_rate_hz`` with the plan-view model of adaptive_guide.evaluation
    that the ROS lane uses (the pedestrians: the emulator's own states, each a body disc), so
    both lanes measure the same way, and its contact episodes (:class:`ContactLog`); the
    target source's status texts (the holds)."""

    def __init__(self, emu, tp: TrialParams, ts: float):
        self.emu = emu
        self.every_rec = max(1, round(1.0 / (tp.record_rate_hz * ts)))
        self.every_clr = max(1, round(1.0 / (tp.clearance_rate_hz * ts)))
        self.clearance_model = ClearanceModel(emu.scenario, person_radius_m=tp.person_radius_m)
        self.contacts = ContactLog(contact_m=tp.contact_m)
        self.status = StatusTexts()  # the obstacle avoidance's status text (holds)
        self.trace = RunTrace()
        self.clr = {"robot": math.inf, "person": math.inf}
        self.clr_robot: list[float] = []
        self.clr_person: list[float] = []
        self.tracked_err: list[float] = []  # |Σ_H tracked - ground truth| [m]
        self.n_rec = 0

    def clearance(self, k: int, t_rel: float, base: Pose2D) -> None:
        """Clearances and contacts at tick ``k`` (if due), ``t_rel`` [s] on the trace's clock."""
        if k % self.every_clr:
            return
        hp = self.emu.human_pose()
        ee_xy = self.emu.ee_position_odom()[:2]
        peds = self.emu.pedestrian_states()  # positions of this instant (social ones react)
        c = self.clearance_model.evaluate(tuple(base), ee_xy, None if hp is None else hp[:2], peds)
        vx, vy, wz = self.emu.base_velocity()  # base_link [m/s, rad/s]
        speeds = {p.name: math.hypot(p.vx, p.vy) for p in peds}
        self.contacts.add(t_rel, c, math.hypot(vx, vy), wz, speeds)
        self.clr = {"robot": min(c.base_m, c.arm_m), "person": c.person_m}
        self.clr_robot.append(self.clr["robot"])
        self.clr_person.append(self.clr["person"])

    def record(self, k: int, t_rel: float, base: Pose2D, steps: LaneSteps, h_fresh) -> bool:
        """One trace sample at tick ``k`` (if due and guidance has an output); True if taken."""
        out, pull = steps.out, steps.pull
        if k % self.every_rec or out is None:
            return False
        hp = self.emu.human_pose()
        hd = out.human_des
        self.trace.add(
            t_rel,
            tuple(base),
            None if hp is None else (hp[0], hp[1]),
            (hd.x, hd.y, hd.yaw),
            (out.ee_des_hat.x, out.ee_des_hat.y),
            float(np.linalg.norm(steps.hand_force)),
            min(self.clr["robot"], self.clr["person"]),
            p_sat=pull.p_sat if pull.valid else None,
            k_y_n_per_m=pull.stiffness_n_per_m[1],
            alpha_base=pull.alpha_b,
        )
        self.n_rec += 1
        if hp is not None and h_fresh is not None:
            self.tracked_err.append(math.hypot(hp[0] - h_fresh[0], hp[1] - h_fresh[1]))
        return True


def _settle(emu, steps: LaneSteps, tp: TrialParams) -> None:
    """The walker grasps the handle; the base holds still, the arm at its default."""
    emu.set_stiffness(list(steps.pull.stiffness_n_per_m))
    for _ in range(int(round(tp.settle_s / steps.ts))):
        emu.step(steps.ts, cmd_vel=(0.0, 0.0, 0.0))


def _run(run: LaneRun) -> TrialResult:
    """The trial's loop: per tick the target source, the nodes' steps, the measurements, then
    1 / t_s of physics (1 kHz inside), /odom, and the scans cast meanwhile to the target source
    and the legs tracker."""
    emu, st, tp, src = run.emu, run.steps, run.trial, run.source
    rec = Recorder(emu, tp, st.ts)
    feed = ScanFeed(run.tracker, _sensor_poses(emu), run.meta.merge_scans)
    feed.safety = run.safety
    ground_truth = run.meta.human_pose == "ground_truth"
    _settle(emu, st, tp)
    t0 = emu.time
    _publish_odom(emu, st, src)
    judge = goal_judge(src, run.goal_region)
    outcome, k = TIMEOUT, 0
    for k in range(int(math.ceil(run.timeout_s / st.ts))):
        t = emu.time
        base = Pose2D(*emu.base_pose())
        tg = src.update(t)  # predefined: once; the planner: at its timer's rate
        if tg is not None:
            st.hg.set_targets(tg)
            # every target ever sent (the predefined list once; the planner's bands over time)
            rec.trace.targets.extend((q.x, q.y) for q in tg)
        if src.hold_published is not None:  # /obstacle_avoidance/hold -> base_admittance
            st.adm.on_hold(t, src.hold_published)
        if src.aborted:  # the planner gave up: nothing will move
            outcome = _verdict(judge, t, emu, src) or ABORTED
            break
        if ground_truth:  # Σ_H from the emulator (the bringup's --human-pose ground_truth)
            hp = emu.human_pose()
            st.ap.on_human(t, t, None if hp is None else hp[:2], st.odom_frame)
            if hp is not None:
                src.on_human(t, t, hp[:2], st.odom_frame)
        h_fresh = st.ap.human.fresh(t)
        if run.safety is not None:
            run.safety.cycle(k, t, emu, st)
        st.tick(k, t, emu)
        rec.clearance(k, t - t0, base)
        rec.status.observe(t - t0, src.text)  # the holds (contract 2 of issue 11)
        if rec.record(k, t - t0, base, st, h_fresh) and run.on_tick is not None:
            run.on_tick(t - t0, {"base": base, "guidance": st.out, "pull": st.pull, "emu": emu})
        new_scans = emu.step(st.ts)
        _publish_odom(emu, st, src)  # /odom after each physics tick
        for s in new_scans:  # obstacle_avoidance's scan subscribers
            src.on_scan(emu.time, s)
        if not ground_truth:
            feed.feed(new_scans, st, src, emu.time, emu)
        verdict = _verdict(judge, emu.time, emu, src)
        if verdict is not None:
            outcome = verdict
            break
    return _result(run, rec, outcome, k, t0, feed.n_scans)


def goal_judge(source: TargetSource, region: GoalRegion) -> GoalJudge:
    """The run's judge as the ROS lane builds it (bringup/running.py): around the source's
    X_B_goal; with the planner the base's arrival is its SUCCEEDED (``base_from_planner``)."""
    goal = source.goal()
    return GoalJudge((goal.x, goal.y), region, base_from_planner=source.uses_planner)


def _publish_odom(emu, steps: LaneSteps, source: TargetSource) -> None:
    """/odom now: the base pose to its subscribers' steps, pose and the emulator's measured
    twist (base_link, as the emulator node publishes it) to the target source."""
    pose = Pose2D(*emu.base_pose())
    steps.on_odom(emu.time, pose)
    source.on_odom(emu.time, pose, emu.base_velocity())


def _verdict(judge: GoalJudge, t: float, emu, source: TargetSource) -> str | None:
    """The shared judge (both lanes): the outcome once the run is over (the base and the
    ground-truth Σ_H in the goal region: "reached", the base's arrival being the planner's
    SUCCEEDED when it plans; the planner aborted: "aborted"), else None."""
    bx, by, _ = emu.base_pose()
    hp = emu.human_pose()
    v = judge.step(
        t,
        (bx, by),
        None if hp is None else hp[:2],
        planner_aborted=source.aborted,
        planner_succeeded=source.succeeded,
        planner_text=source.text,
    )
    return None if v is None else v.outcome


def _result(run: LaneRun, rec: Recorder, outcome: str, k: int, t0: float, n_scans: int):
    tp, meta, st = run.trial, run.meta, run.steps
    report = compute_report(
        rec.trace,
        scenario=meta.scenario,
        subject=meta.subject,
        condition=meta.condition,
        reached=outcome == REACHED,
        contact_m=tp.contact_m,
        contacts=rec.contacts.summary(),
        status_texts=rec.status.changes,
    )
    motion_frame = getattr(run.nodes.emulator.arm, "motion_axes_frame", "arm_link0")
    cr, cp, te = rec.clr_robot, rec.clr_person, rec.tracked_err
    report.update(
        seed=int(meta.seed),
        outcome=outcome,
        human_pose_source=meta.human_pose,
        impedance_axes=tp.impedance_axes,
        motion_axes_frame=motion_frame,
        drift_scale=float(meta.drift_scale),
        min_clearance_robot_m=float(min(cr)) if cr else float("nan"),
        min_clearance_person_m=float(min(cp)) if cp else float("nan"),
        tracker_lost_pct=100.0 * st.n_lost / max(1, k + 1) * st.every_ap,
        tracker_error_mean_m=float(np.mean(te)) if te else float("nan"),
        lane="in_process",
    )
    extras = {
        "wall_time_s": time.perf_counter() - run.wall0,
        "sim_time_s": run.emu.time - t0,
        "scans": n_scans,
    }
    report["wall_time_s"] = extras["wall_time_s"]
    # ride comfort (issue 16 item 3): base speed CV, RMS jerk, α_B reversals over the walk
    report.update(comfort_figures(rec.trace.t_s, rec.trace.base, rec.trace.alpha_base))
    _fault_keys(report, run.emu.event_records, rec.trace, t0)
    if run.safety is not None:
        changes = [(t - t0, state) for t, state in run.safety.changes]
        report["safety_stops"] = safety_stops(changes, 0.0)
    return TrialResult(report=report, trace=rec.trace, extras=extras)


def _fault_keys(report: dict, records, trace, t0: float) -> None:
    """report.json's ``events`` (with the base's answer), ``fault_response`` and ``stalls``, as
    the ROS lane's reporting adds them; the trace's clock starts at ``t0`` [s] (the walk)."""
    log = FaultEventLog()
    for r in records:
        d = r.as_dict()
        d["t_s"] = d["t_s"] - t0
        log.add(d)
    report.update(fault_keys(log.events(), trace.t_s, trace.base))


def default_targets(params: ExperimentParams | None = None, short: bool = False) -> list[Pose2D]:
    """The predefined trajectory of config/experiment.yaml (``short``: the CI one)."""
    params = params or load_experiment_params()
    v = params.validation
    wp = params.short_waypoints_m if short else v.waypoints_m
    return predefined_targets(wp, v.corner_radius_m, v.target_spacing_m)


__all__ = [
    "FixedTargets",
    "LaneRun",
    "LaneSteps",
    "NodeParams",
    "Recorder",
    "ScanFeed",
    "TargetSource",
    "TrialMeta",
    "TrialResult",
    "default_targets",
    "drifted_subject",
    "goal_judge",
    "load_node_params",
    "run_trial",
]
