"""The in-process lane: one trial of the guided walk without a roscore.

:func:`run_trial` steps the PyBullet :class:`~adaptive_guide.emulator.Emulator` and the same
ROS-free cores that the nodes wrap, at the nodes' rates (config/<node>.yaml):

- every scan (25 Hz per scanner): ``legs_tracker`` core on the emulator's scan -> Σ_H in
  base_link, moved into odom with the base pose at the scan's stamp (as nodes/adaptive_pulling
  does with /odom);
- every 1 / rate_hz of the guidance nodes (50 Hz): ``human_guidance`` (Alg. 1) with the last
  y_A_adaptive -> X_B_target, X̂_EE_des, X_H_des; X̂_EE_des -> the emulator controller's
  equilibrium (set_equilibrium, odom); ``adaptive_pulling`` (eqs. 13-17) on the tracker's Σ_H
  and X_H_des -> k_x, k_ŷ, k_z (set_stiffness), α_B, y_A_adaptive; ``virtual_torques``
  (eqs. 18-24) -> τ_B^vir;
- every t_s of ``base_admittance`` (100 Hz): eq. 12 with τ_B^ext from the emulator's
  ee_wrench (arm_link0 axes, acting at the measured handle) -> the emulator's cmd_vel;
- the emulator's physics runs at 1 kHz in between.

Within one 50 Hz tick the chain runs in the nodes' data order, human_guidance using the
y_A_adaptive of the previous tick (the loop human_guidance -> adaptive_pulling ->
human_guidance has one tick of delay, as two timers on ROS have).

The metrics come from :func:`adaptive_guide.metrics.compute_report` on a
:class:`~adaptive_guide.metrics.RunTrace` recorded at ``record_rate_hz`` (ground-truth Σ_H).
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
from adaptive_guide.bringup.clearance import ClearanceModel
from adaptive_guide.experiments.config import ExperimentParams, load_experiment_params
from adaptive_guide.experiments.trajectory import predefined_targets
from adaptive_guide.guidance.adaptive_pulling import AdaptivePulling, AdaptivePullingParams
from adaptive_guide.guidance.base_admittance import (
    BaseAdmittance,
    BaseAdmittanceParams,
    urdf_fixed_transform,
    wrench_to_base,
)
from adaptive_guide.guidance.history import Pose2D, StampedPoseBuffer
from adaptive_guide.guidance.human_guidance import HumanGuidance, HumanGuidanceParams
from adaptive_guide.guidance.virtual_torques import (
    VirtualTorquesParams,
    target_in_base,
    virtual_torques,
)
from adaptive_guide.metrics import RunTrace, compute_report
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
    """Where X_B_targets come from: a predefined list, or the obstacle avoidance planner."""

    def update(self, t_s: float, base: Pose2D, scans: list) -> list[Pose2D] | None:
        """New X_B_targets (odom), or None to keep the last ones."""

    def goal(self) -> Pose2D:
        """X_B_goal: the trial has reached it when the base is within the goal tolerance."""


class FixedTargets:
    """The validation study's predefined trajectory (paper Sec. III-B): set once."""

    def __init__(self, targets: Sequence[Pose2D]):
        self.targets = list(targets)
        self._sent = False

    def update(self, t_s: float, base: Pose2D, scans: list) -> list[Pose2D] | None:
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
) -> TrialResult:
    """One guided walk in-process. ``condition``: "adaptive" or "baseline" (k_y = 0, no shift).

    targets: X_B_targets in odom (default: the predefined trajectory of config/experiment.yaml)
    or a TargetSource (the obstacle avoidance planner). scenario_obj: a Scenario overriding the
    name (e.g. with an added pedestrian). Returns the report, the trace and extras
    (``wall_time_s``, ``targets``, ``tracker_lost_pct``, ...).
    """
    import pybullet as p

    from adaptive_guide.emulator import Emulator
    from adaptive_guide.legs import LegsTracker

    wall0 = time.perf_counter()
    cpu0 = time.process_time()
    params = params or load_experiment_params()
    nodes = nodes or load_node_params()
    tp = params.trial
    if targets is None:
        v = params.validation
        targets = predefined_targets(v.waypoints_m, v.corner_radius_m, v.target_spacing_m)
    source: TargetSource = (
        targets if hasattr(targets, "update") else FixedTargets(targets)  # type: ignore[arg-type]
    )
    ap_params = replace(nodes.adaptive_pulling, mode=condition)
    hg = HumanGuidance(nodes.human_guidance)
    ap = AdaptivePulling(ap_params)
    adm = BaseAdmittance(nodes.base_admittance)
    tracker = LegsTracker(nodes.legs_tracker, warn=log.debug, info=log.debug)

    cid = p.connect(p.DIRECT)
    try:
        emu = Emulator(
            cid,
            nodes.emulator,
            scenario=scenario_obj if scenario_obj is not None else scenario,
            subject_id=subject,
            seed=seed,
            walker_subject=drifted_subject(subject, drift_scale),
        )
        if tp.impedance_axes == "base":
            # U stays the initial identity basis of arm_link0: a_x along the base's x axis
            emu.controller.set_min_axis_step(1.0)  # 1 m per 1 ms cycle: never
        if hasattr(source, "bind"):  # e.g. the planner takes the lasers' mounts
            source.bind(emu)
        with threadpool_limits(1):  # sklearn's DBSCAN threads cost 7x on ~100 points
            res = _run(
                emu,
                hg,
                ap,
                adm,
                tracker,
                source,
                nodes,
                tp,
                dict(
                    scenario=scenario,
                    subject=subject,
                    condition=condition,
                    seed=seed,
                    drift_scale=drift_scale,
                    merge_scans=merge_scans,
                    human_pose=human_pose,
                ),
                timeout_s if timeout_s is not None else tp.timeout_s,
                on_tick,
                wall0,
            )
        res.report["cpu_time_s"] = time.process_time() - cpu0
        return res
    finally:
        p.disconnect(cid)


def _track_scan(tracker, scan, sensors: dict, front) -> object:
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
        )
    from adaptive_guide.legs import ranges_to_points

    pts, origins = [], []
    for s in (scan, front):
        sp = ranges_to_points(s.ranges, s.angle_min, s.angle_increment, s.range_min, s.range_max)
        pose = sensors[s.frame_id]
        if len(sp.points):
            pts.append(pose.apply(sp.points))
        origins.append((pose.x_m, pose.y_m))
    cloud = np.vstack(pts) if pts else np.zeros((0, 2))
    # the rear scanner's origin: the side that sees the person behind the base
    return tracker.process_points(scan.stamp_s, cloud, np.asarray(origins[0]))


def _run(emu, hg, ap, adm, tracker, source, nodes, tp, meta, timeout_s, on_tick, wall0):
    from adaptive_guide.legs import Pose2D as SensorPose

    vt_p = nodes.virtual_torques
    merge_scans = meta["merge_scans"]
    ts = nodes.base_admittance.sample_time_s  # the lane's tick: base_admittance's period
    every_hg = max(1, round(1.0 / (nodes.human_guidance.rate_hz * ts)))
    every_ap = max(1, round(1.0 / (nodes.adaptive_pulling.rate_hz * ts)))
    every_vt = max(1, round(1.0 / (vt_p.rate_hz * ts)))
    every_rec = max(1, round(1.0 / (tp.record_rate_hz * ts)))
    every_clr = max(1, round(1.0 / (tp.clearance_rate_hz * ts)))
    human_timeout = nodes.adaptive_pulling.human_timeout_s

    r_arm, o_arm = urdf_fixed_transform(rd.urdf_xml(), rd.BASE_LINK, rd.ARM_BASE_LINK)
    frames = emu.static_frames()
    sensors = {
        rd.FRONT_LASER: SensorPose(
            frames[rd.FRONT_LASER].x, frames[rd.FRONT_LASER].y, frames[rd.FRONT_LASER].yaw
        ),
        rd.REAR_LASER: SensorPose(
            frames[rd.REAR_LASER].x, frames[rd.REAR_LASER].y, frames[rd.REAR_LASER].yaw
        ),
    }
    # the bringup's plan-view clearance model, so both lanes measure clearance the same way
    clearance = ClearanceModel(emu.scenario, person_radius_m=tp.person_radius_m)
    last_front = None  # the latest front scan, merged into the next rear scan (tracker input)

    # settle: the walker grasps the handle; the base holds still, the arm at its default
    pull = ap.lost()
    emu.set_stiffness(list(pull.stiffness_n_per_m))
    n_settle = int(round(tp.settle_s / ts))
    for _ in range(n_settle):
        emu.step(ts, cmd_vel=(0.0, 0.0, 0.0))
    t0 = emu.time

    odom_buf = StampedPoseBuffer(max_age_s=2.0)
    odom_buf.add(emu.time, Pose2D(*emu.base_pose()))
    human_odom: tuple[float, float] | None = None
    human_stamp = -math.inf
    trace = RunTrace()
    out = None
    tau_vir = (0.0, 0.0, 0.0)
    goal = None
    reached = False
    outcome = "timeout"
    ground_truth = meta["human_pose"] == "ground_truth"
    clr = {"robot": math.inf, "person": math.inf}
    n_lost = n_rec = n_scans = 0
    tracked_err: list[float] = []
    clr_robot: list[float] = []
    clr_person: list[float] = []
    max_steps = int(math.ceil(timeout_s / ts))
    new_scans: list = []
    for k in range(max_steps):
        t = emu.time
        base = Pose2D(*emu.base_pose())
        # X_B_targets (predefined: once; planner: at its own rate)
        tg = source.update(t - t0, base, new_scans)
        if tg is not None:
            hg.set_targets(tg)
            # every target ever sent (the predefined list once; the planner's bands over time)
            trace.targets.extend((q.x, q.y) for q in tg)
            goal = source.goal()
        if getattr(source, "aborted", False):  # the planner gave up: nothing will move
            outcome = "aborted"
            break
        if ground_truth:  # Σ_H from the emulator (the bringup's --human-pose ground_truth)
            hp = emu.human_pose()
            human_odom, human_stamp = (None, -math.inf) if hp is None else (hp[:2], t)
        h_fresh = human_odom if (t - human_stamp) <= human_timeout else None
        if k % every_hg == 0:  # human_guidance (Alg. 1)
            out = hg.update(base, pull.y_adaptive_m)
            if out is not None:
                e = out.ee_des_hat
                emu.set_equilibrium((e.x, e.y, out.ee_z_m), out.ee_quaternion_xyzw, frame="odom")
        if k % every_ap == 0:  # adaptive_pulling (eqs. 13-17) on the tracker's Σ_H
            if out is None or h_fresh is None:
                pull = ap.lost()
                n_lost += 1
            else:
                hd = out.human_des
                pull = ap.update(h_fresh, (hd.x, hd.y), hd.yaw)
            emu.set_stiffness(list(pull.stiffness_n_per_m))
        if k % every_vt == 0:  # virtual_torques (eqs. 18-24)
            if out is None:
                tau_vir = (0.0, 0.0, 0.0)
            else:
                tx, ty = target_in_base(base, out.base_target)
                tau_vir = virtual_torques(tx, ty, pull.alpha_b, vt_p)
        # base_admittance (eq. 12), τ_ext: the hand's wrench at the handle into base_link
        f, m = emu.ee_wrench()
        ee_a, _ = emu.ee_pose()
        point = r_arm @ np.asarray(ee_a) + o_arm
        tau_ext = wrench_to_base(f, m, r_arm, point)
        v = adm.step(tau_vir, tau_ext)
        emu.set_cmd_vel(float(v[0]), float(v[1]), float(v[2]))
        if k % every_clr == 0:
            hp = emu.human_pose()
            ee_xy = emu.ee_position_odom()[:2]
            c = clearance.evaluate(t, tuple(base), ee_xy, None if hp is None else hp[:2])
            clr = {"robot": min(c.base_m, c.arm_m), "person": c.person_m}
            clr_robot.append(clr["robot"])
            clr_person.append(clr["person"])
        if k % every_rec == 0 and out is not None:
            hp = emu.human_pose()
            hd = out.human_des
            trace.add(
                t - t0,
                tuple(base),
                None if hp is None else (hp[0], hp[1]),
                (hd.x, hd.y, hd.yaw),
                (out.ee_des_hat.x, out.ee_des_hat.y),
                float(np.linalg.norm(f)),
                min(clr["robot"], clr["person"]),
                p_sat=pull.p_sat if pull.valid else None,
                k_y_n_per_m=pull.stiffness_n_per_m[1],
                alpha_base=pull.alpha_b,
            )
            n_rec += 1
            if hp is not None and h_fresh is not None:
                tracked_err.append(math.hypot(hp[0] - h_fresh[0], hp[1] - h_fresh[1]))
            if on_tick is not None:
                on_tick(t - t0, {"base": base, "guidance": out, "pull": pull, "emu": emu})
        # physics (1 kHz) for one tick; the legs tracker on every scan cast meanwhile
        new_scans = emu.step(ts)
        odom_buf.add(emu.time, Pose2D(*emu.base_pose()))
        for s in [] if ground_truth else new_scans:
            n_scans += 1
            if merge_scans and s.frame_id != rd.REAR_LASER:
                last_front = s
                continue
            res = _track_scan(tracker, s, sensors, last_front if merge_scans else None)
            if res.person_xy is not None:
                b = odom_buf.at(s.stamp_s, tolerance_s=0.2)
                if b is not None:
                    c, sn = math.cos(b.yaw), math.sin(b.yaw)
                    hx, hy = float(res.person_xy[0]), float(res.person_xy[1])
                    human_odom = (b.x + c * hx - sn * hy, b.y + sn * hx + c * hy)
                    human_stamp = s.stamp_s
        if goal is not None:
            bx, by, _ = emu.base_pose()
            if math.hypot(bx - goal.x, by - goal.y) <= tp.goal_tolerance_m:
                reached = True
                outcome = "reached"
                break
    report = compute_report(
        trace,
        scenario=meta["scenario"],
        subject=meta["subject"],
        condition=meta["condition"],
        reached=reached,
        contact_m=tp.contact_m,
    )
    report["seed"] = int(meta["seed"])
    report["outcome"] = outcome
    report["human_pose_source"] = meta["human_pose"]
    report["impedance_axes"] = tp.impedance_axes
    report["motion_axes_frame"] = getattr(nodes.emulator.arm, "motion_axes_frame", "arm_link0")
    report["drift_scale"] = float(meta["drift_scale"])
    report["min_clearance_robot_m"] = float(min(clr_robot)) if clr_robot else float("nan")
    report["min_clearance_person_m"] = float(min(clr_person)) if clr_person else float("nan")
    report["tracker_lost_pct"] = 100.0 * n_lost / max(1, k + 1) * every_ap
    report["tracker_error_mean_m"] = float(np.mean(tracked_err)) if tracked_err else float("nan")
    report["lane"] = "in_process"
    extras = {
        "wall_time_s": time.perf_counter() - wall0,
        "sim_time_s": emu.time - t0,
        "scans": n_scans,
    }
    report["wall_time_s"] = extras["wall_time_s"]
    return TrialResult(report=report, trace=trace, extras=extras)


def default_targets(params: ExperimentParams | None = None, short: bool = False) -> list[Pose2D]:
    """The predefined trajectory of config/experiment.yaml (``short``: the CI one)."""
    params = params or load_experiment_params()
    v = params.validation
    wp = params.short_waypoints_m if short else v.waypoints_m
    return predefined_targets(wp, v.corner_radius_m, v.target_spacing_m)


__all__ = [
    "FixedTargets",
    "NodeParams",
    "TargetSource",
    "TrialResult",
    "default_targets",
    "drifted_subject",
    "load_node_params",
    "run_trial",
]
