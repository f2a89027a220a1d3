"""Agreement of the two lanes: a trial through the full ROS graph (scripts/bringup) and the
same trial in-process (:func:`~adaptive_guide.experiments.lane.run_trial`).

The lanes share every core, the emulator, the end of a run (evaluation.judge.GoalJudge with
config/goal_region.yaml) and compute_report; they differ in timing only (ROS
timers, message delays, one-tick hops between nodes, the tracker node's scan handling), so the
figures agree within :data:`TOLERANCES`, not bit for bit. Use::

    from adaptive_guide.experiments.compare import in_process_twin, compare_reports
    twin = in_process_twin(ros_report, targets_xy)     # same scenario, subject, condition, seed
    ros_report["departure_duration_s"] = departure_duration_s(*ros_trace_csv(run / "trace.csv"))
    checks = compare_reports(twin, ros_report)
    assert all(c.ok for c in checks), [c for c in checks if not c.ok]
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

#: figure -> (absolute tolerance, relative tolerance); a figure agrees if |a - b| <= abs + rel *
#: max(|a|, |b|). Chosen from the lanes' timing differences: the ROS graph's hops add ~20-40 ms
#: of loop delay, which moves the lateral deviations by a few mm and the time to goal by a few %.
TOLERANCES: dict[str, tuple[float, float]] = {
    "duration_s": (1.0, 0.10),
    "departure_duration_s": (1.0, 0.10),
    "mean_abs_py_m": (0.015, 0.25),
    "outside_footprint_walking_pct": (3.0, 0.25),
    "mean_hand_force_n": (3.0, 0.25),
    "min_clearance_m": (0.05, 0.10),
}
#: ``max_abs_py_m`` is not compared: a single extreme, at the end of the turn, where the two
#: lanes' walkers part. With the impedance axes measured in odom the lateral spring is the
#: compliant k_ŷ (~10 N/m below 5 cm of deviation), so the ms-scale timing differences of the
#: ROS hops change which way the person swings out of the turn (open_lab, subject 1, seed 1:
#: max 0.12 m in-process, 0.04 m through ROS, means 0.048 and 0.024 m, within tolerance).
#: ``max_hand_force_n`` is not compared: a single peak, set by the start-up transient, which
#: the bringup's trace may or may not include (it starts at the goal message); the mean is.
#: ``duration_s`` is compared: both lanes count from rest at the goal (with a predefined
#: trajectory human_guidance holds until the goal message, its ~start_on_goal), so the ROS
#: trace cannot start when the walk is already under way and miss its first figures.

#: figures that must be equal
EXACT = ("reached", "collisions", "scenario", "subject", "condition")


@dataclass(frozen=True)
class Check:
    figure: str
    in_process: object
    ros: object
    ok: bool
    tolerance: str


def compare_reports(
    in_process: Mapping, ros: Mapping, tolerances: Mapping[str, tuple[float, float]] = TOLERANCES
) -> list[Check]:
    """One Check per figure present in both reports."""
    out = []
    for k in EXACT:
        if k in in_process and k in ros:
            out.append(Check(k, in_process[k], ros[k], in_process[k] == ros[k], "equal"))
    for k, (ab, rel) in tolerances.items():
        a, b = in_process.get(k), ros.get(k)
        if a is None or b is None:
            continue
        tol = ab + rel * max(abs(a), abs(b))
        out.append(Check(k, a, b, abs(a - b) <= tol, f"<= {ab:g} + {rel:g} * max"))
    return out


def departure_duration_s(
    t_s: Sequence[float], base_xy: Sequence[Sequence[float]], departed_m: float = 0.1
) -> float:
    """Time [s] from the first sample at which the base is ``departed_m`` from its first
    sample to the last sample."""
    import numpy as np

    t = np.asarray(t_s, float)
    xy = np.asarray(base_xy, float).reshape(-1, 2)
    if len(t) < 2:
        return 0.0
    d = np.hypot(*(xy - xy[0]).T)
    moved = np.nonzero(d >= departed_m)[0]
    return float(t[-1] - t[moved[0]]) if moved.size else 0.0


def ros_trace_csv(path) -> tuple[list[float], list[tuple[float, float]]]:
    """(t_s, base xy) of a bringup run folder's trace.csv."""
    import csv

    t, xy = [], []
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            t.append(float(row["t_s"]))
            xy.append((float(row["base_x_m"]), float(row["base_y_m"])))
    return t, xy


def _targets_with_yaw(targets_xy: Sequence[Sequence[float]]) -> list:
    """X_B_targets (x, y) [m] as poses, each yawed towards the next one (the last keeps the
    previous yaw), as human_guidance reads a targets file without yaws."""
    import math

    from adaptive_guide.geometry import Pose2D

    pts = [tuple(map(float, p[:2])) for p in targets_xy]
    out = []
    for i, (x, y) in enumerate(pts):
        j = min(i + 1, len(pts) - 1)
        k = i if j != i else i - 1
        yaw = math.atan2(pts[j][1] - pts[k][1], pts[j][0] - pts[k][0]) if len(pts) > 1 else 0
        out.append(Pose2D(x, y, yaw))
    return out


def in_process_twin(
    ros_report: Mapping,
    targets_xy: Sequence[Sequence[float]] | None = None,
    seed: int | None = None,
    human_pose: str = "ground_truth",
    timeout_s: float = 180.0,
) -> dict:
    """The in-process trial matching a bringup report (scenario, subject, condition, seed) on
    the same X_B_targets (x, y in odom; the predefined trajectory of config/experiment.yaml
    when None), with the bringup's end condition (the one judge, evaluation.judge.GoalJudge,
    with the "bringup" goal region of config/goal_region.yaml: base and person in it) and Σ_H
    source. Returns its report."""
    from adaptive_guide.evaluation.judge import load_goal_region
    from adaptive_guide.experiments.lane import run_trial

    targets = None if targets_xy is None else _targets_with_yaw(targets_xy)
    s = ros_report.get("seed", 0) if seed is None else seed
    res = run_trial(
        ros_report["scenario"],
        int(ros_report["subject"]),
        ros_report["condition"],
        int(s or 0),
        targets=targets,
        human_pose=human_pose,
        timeout_s=timeout_s,
        goal_region=load_goal_region("bringup"),
    )
    rep = dict(res.report)
    rep["departure_duration_s"] = departure_duration_s(
        res.trace.t_s, [b[:2] for b in res.trace.base]
    )
    return rep
