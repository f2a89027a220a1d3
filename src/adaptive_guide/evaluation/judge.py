"""The end of a run, one judge for both lanes (ROS bringup and in-process), ROS-free.

- :data:`REACHED` ... :data:`COMPLETED`: the outcomes a report carries.
- :class:`GoalRegion` and :func:`load_goal_region`: the goal region's radii, from ONE file
  (config/goal_region.yaml) that scripts/bringup, the in-process lane and the lanes-agreement
  twin (experiments/compare.py) all load.
- :class:`GoalJudge`: called once per sample with the time, the base, the person (ground truth
  Σ_H) and the planner's state; returns the :class:`Verdict` once the run is over.
- :class:`StopWatch`: after a node died, does the base stop, and how fast.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

from adaptive_guide.params import load_yaml, param
from adaptive_guide.robot_description import PACKAGE_ROOT

REACHED = "reached"
ABORTED = "aborted"  # the planner gave up, or a node died
TIMEOUT = "timeout"
INTERRUPTED = "interrupted"  # Ctrl-C / SIGTERM of the bringup
FAILED = "failed"  # the graph did not come up
COMPLETED = "completed"  # a patrol (benchmark) ran until its timeout

GOAL_REGION_PATH = PACKAGE_ROOT / "config" / "goal_region.yaml"
#: which base radius of config/goal_region.yaml a run uses
REGION_KINDS = ("bringup", "validation")


@dataclass(frozen=True)
class GoalRegionParams:
    """config/goal_region.yaml (one person radius, the base radius of each kind of run)."""

    radius_person_m: float = param(1.6, lo=0.0, lo_open=True)
    radius_base_m: float = param(0.35, lo=0.0, lo_open=True)
    validation_radius_base_m: float = param(0.15, lo=0.0, lo_open=True)


@dataclass(frozen=True)
class GoalRegion:
    """The goal region: base_link within ``radius_base_m`` of X_B_goal and Σ_H within
    ``radius_person_m`` of it [m]."""

    radius_base_m: float
    radius_person_m: float


def load_goal_region(kind: str = "bringup", path: str | Path = GOAL_REGION_PATH) -> GoalRegion:
    """The goal region of a ``kind`` of run: "bringup" (scripts/bringup, the lanes-agreement
    twin) or "validation" (the validation study's trials, a tighter base radius)."""
    if kind not in REGION_KINDS:
        raise ValueError(f"goal region kind must be one of {REGION_KINDS}, got {kind!r}")
    p = load_yaml(GoalRegionParams, path)
    base = p.radius_base_m if kind == "bringup" else p.validation_radius_base_m
    return GoalRegion(radius_base_m=base, radius_person_m=p.radius_person_m)


def in_goal_region(
    base_xy: Sequence[float],
    person_xy: Sequence[float] | None,
    goal_xy: Sequence[float],
    radius_base_m: float,
    radius_person_m: float,
) -> bool:
    """Both the base and the person (Σ_H, ground truth) in the goal region: base_link within
    ``radius_base_m`` of X_B_goal and Σ_H within ``radius_person_m`` of it (the person walks
    about D2 + D3 behind the base). No person pose: not reached."""
    if person_xy is None:
        return False
    db = math.hypot(base_xy[0] - goal_xy[0], base_xy[1] - goal_xy[1])
    dh = math.hypot(person_xy[0] - goal_xy[0], person_xy[1] - goal_xy[1])
    return db <= radius_base_m and dh <= radius_person_m


class Verdict(NamedTuple):
    """How a run ended: outcome (REACHED, ABORTED, ...), why, and when [s]."""

    outcome: str
    reason: str
    t_s: float


class GoalJudge:
    """The goal / abort judgement of one run, for both lanes.

    ``base_from_planner``: the base's arrival is the planner's success (the obstacle avoidance
    planner judges its own goal tolerance, GoalStatus SUCCEEDED) instead of the distance to the
    goal; the person must be in the region all the same. Call :meth:`step` on every sample
    until it returns a :class:`Verdict` (it keeps returning that verdict afterwards).
    """

    def __init__(
        self,
        goal_xy: Sequence[float],
        region: GoalRegion,
        base_from_planner: bool = False,
        planner_name: str = "obstacle_avoidance",
    ):
        self.goal_xy = (float(goal_xy[0]), float(goal_xy[1]))
        self.region = region
        self.base_from_planner = base_from_planner
        self.planner_name = planner_name
        self.base_arrived_s: float | None = None  # first time the base criterion held
        self.verdict: Verdict | None = None

    def step(
        self,
        t_s: float,
        base_xy: Sequence[float],
        person_xy: Sequence[float] | None,
        planner_aborted: bool = False,
        planner_succeeded: bool = False,
        planner_text: str = "",
    ) -> Verdict | None:
        """One sample at time ``t_s`` [s]: base_link and Σ_H (ground truth, None when unknown)
        in the goal's frame (odom) [m], and the planner's state (aborted / rejected, succeeded
        and its status text). Returns the verdict once the run is over, else None."""
        if self.verdict is not None:
            return self.verdict
        if planner_aborted:
            reason = f"{self.planner_name} aborted: {planner_text}"
            self.verdict = Verdict(ABORTED, reason, float(t_s))
            return self.verdict
        r = self.region
        gx, gy = self.goal_xy
        if self.base_from_planner:
            base_ok, radius_base = planner_succeeded, math.inf
        else:
            radius_base = r.radius_base_m
            base_ok = math.hypot(base_xy[0] - gx, base_xy[1] - gy) <= radius_base
        if base_ok and self.base_arrived_s is None:
            self.base_arrived_s = float(t_s)
        if base_ok and in_goal_region(
            base_xy, person_xy, self.goal_xy, radius_base, r.radius_person_m
        ):
            self.verdict = Verdict(REACHED, "base and person in the goal region", float(t_s))
        return self.verdict


@dataclass
class StopWatch:
    """After a node died: does the base stop, and how long after the death (sim time)?"""

    t_death_s: float
    threshold_mps: float
    t_s: list[float] = field(default_factory=list)
    speed_mps: list[float] = field(default_factory=list)

    def add(self, t_s: float, speed_mps: float) -> None:
        if t_s >= self.t_death_s and math.isfinite(speed_mps):
            self.t_s.append(t_s)
            self.speed_mps.append(abs(speed_mps))

    def stop_time_s(self) -> float | None:
        """Time from the death until the speed stays below the threshold for good (None: it
        never did, or no sample after the death)."""
        if not self.speed_mps or self.speed_mps[-1] >= self.threshold_mps:
            return None
        i = len(self.speed_mps)
        while i > 0 and self.speed_mps[i - 1] < self.threshold_mps:
            i -= 1
        return self.t_s[i] - self.t_death_s if i < len(self.t_s) else None

    def summary(self) -> dict:
        st = self.stop_time_s()
        return {
            "t_death_s": self.t_death_s,
            "base_stopped": st is not None,
            "stop_time_s": st,
            "speed_at_death_mps": self.speed_mps[0] if self.speed_mps else None,
            "final_speed_mps": self.speed_mps[-1] if self.speed_mps else None,
            "watched_s": (self.t_s[-1] - self.t_death_s) if self.t_s else 0.0,
        }
