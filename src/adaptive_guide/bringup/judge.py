"""Outcome of a run (reached / aborted / timeout) and the safe-stop check, ROS-free."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

REACHED = "reached"
ABORTED = "aborted"  # the planner gave up, or a node died
TIMEOUT = "timeout"
INTERRUPTED = "interrupted"  # Ctrl-C / SIGTERM of the bringup
FAILED = "failed"  # the graph did not come up
COMPLETED = "completed"  # a patrol (benchmark) ran until its timeout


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
