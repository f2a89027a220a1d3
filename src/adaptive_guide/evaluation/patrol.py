"""A patrol's goals in sequence, judged per goal, ROS-free (the bringup's RunMonitor drives it).

Two modes, one driver (:class:`PatrolDriver`), called once per trace sample:

- ``loop`` (the benchmark patrol, bench/bench_graph.py): cycle through the goals, the next one
  sent (pre-empting the current) once the base is within ``switch_m`` of it; the run goes on
  until the bringup's timeout; no goal for ``stall_s`` is an abort.
- ``sequence`` (``scripts/bringup --patrol random``): each goal must be *reached*, judged by
  its own :class:`~adaptive_guide.evaluation.judge.GoalJudge` (the one of single runs: planner
  SUCCEEDED and the person in the goal region); then the next is sent. A goal the planner
  aborts, or not reached within its budget ``budgets_s[i]`` (sim), is recorded as such and the
  patrol goes on with the next one; after the last goal the outcome is ``reached`` when every
  goal was reached, else ``aborted`` naming how many were. A base that has not moved
  ``still_m`` for ``stall_s`` (a person lost for good leaves the base standing) ends the
  patrol there (``aborted``, "patrol stalled ..."): the goals after it would only time out.

Every goal gets a :class:`GoalRecord`: sent and end time (sim), outcome, the base's path length
over the leg (summed sample to sample) and the straight line from where the base was when it was
sent. An aborted status within ``status_grace_s`` of a new goal is ignored (it may still be the
previous goal's, published before the planner got the new one).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass

from adaptive_guide.evaluation.judge import ABORTED, REACHED, TIMEOUT, GoalJudge

LOOP = "loop"
SEQUENCE = "sequence"
MODES = (LOOP, SEQUENCE)

Goal = tuple[float, float, float]  # x [m], y [m], yaw [rad] in the goal frame (odom)


@dataclass
class GoalRecord:
    """One goal of a patrol (report.json ``patrol_goals``); times sim [s], lengths [m]."""

    index: int
    goal: list[float]
    sent_s: float
    end_s: float | None = None
    outcome: str | None = None  # reached | aborted | timeout; None while active
    reason: str = ""
    duration_s: float | None = None
    path_length_m: float = 0.0  # the base over this leg
    straight_m: float = 0.0  # from the base when the goal was sent to the goal
    budget_s: float | None = None

    @property
    def reached(self) -> bool:
        return self.outcome == REACHED


@dataclass
class PatrolStep:
    """What the driver wants after a sample: a goal to send, or the patrol's end."""

    send: Goal | None = None
    outcome: str | None = None
    reason: str = ""


class PatrolDriver:
    """See the module doc. ``judge_for(goal_xy)`` builds a goal's GoalJudge."""

    def __init__(
        self,
        goals: Sequence[Goal],
        judge_for: Callable[[tuple[float, float]], GoalJudge],
        mode: str = LOOP,
        switch_m: float = 1.5,
        stall_s: float = 120.0,
        budgets_s: Sequence[float] | None = None,
        status_grace_s: float = 1.0,
        still_m: float = 0.5,
    ):
        if mode not in MODES:
            raise ValueError(f"patrol mode must be one of {MODES}, got {mode!r}")
        if not goals:
            raise ValueError("a patrol needs at least one goal")
        if budgets_s is not None and len(budgets_s) != len(goals):
            raise ValueError(f"{len(budgets_s)} budgets for {len(goals)} goals")
        self.goals = [tuple(float(v) for v in g) for g in goals]
        self.judge_for = judge_for
        self.mode = mode
        self.switch_m = switch_m
        self.stall_s = stall_s
        self.budgets_s = list(budgets_s) if budgets_s is not None else None
        self.status_grace_s = status_grace_s
        self.still_m = still_m
        self._anchor: tuple[float, float, float] | None = None  # (t, x, y) of the last move
        self.index = 0  # the goal being driven to
        self.goals_reached = 0
        self.records: list[GoalRecord] = []
        self.judge: GoalJudge | None = None
        self.done = False
        self._last_xy: tuple[float, float] | None = None

    @property
    def goal(self) -> Goal:
        return self.goals[self.index]

    def _open(self, t: float, base_xy: tuple[float, float]) -> None:
        """A record (and a judge) for the current goal, sent at ``t``."""
        g = self.goal
        budget = self.budgets_s[self.index] if self.budgets_s is not None else None
        rec = GoalRecord(
            index=len(self.records),
            goal=list(g),
            sent_s=t,
            straight_m=math.hypot(g[0] - base_xy[0], g[1] - base_xy[1]),
            budget_s=budget,
        )
        self.records.append(rec)
        self.judge = self.judge_for((g[0], g[1]))

    def _close(self, t: float, outcome: str, reason: str) -> None:
        rec = self.records[-1]
        rec.end_s, rec.outcome, rec.reason = t, outcome, reason
        rec.duration_s = t - rec.sent_s
        if outcome == REACHED:
            self.goals_reached += 1

    def step(
        self,
        t_s: float,
        base_xy: Sequence[float],
        person_xy: Sequence[float] | None,
        planner_aborted: bool = False,
        planner_succeeded: bool = False,
        planner_text: str = "",
    ) -> PatrolStep:
        """One sample at ``t_s`` [s] sim: the base and the person (ground truth, None when
        unknown) [m] in the goals' frame and the planner's state for the goal last sent."""
        if self.done:
            return PatrolStep()
        xy = (float(base_xy[0]), float(base_xy[1]))
        if not self.records:
            self._open(t_s, xy)
        elif self._last_xy is not None:
            self.records[-1].path_length_m += math.hypot(
                xy[0] - self._last_xy[0], xy[1] - self._last_xy[1]
            )
        self._last_xy = xy
        if self.mode == LOOP:
            return self._loop_step(t_s, xy, person_xy)
        return self._sequence_step(t_s, xy, person_xy, planner_aborted, planner_succeeded,
                                   planner_text)  # fmt: skip

    def _next(self, t: float, xy: tuple[float, float]) -> PatrolStep:
        self.index = (self.index + 1) % len(self.goals)
        self._open(t, xy)
        return PatrolStep(send=self.goal)

    def _loop_step(self, t, xy, person) -> PatrolStep:
        rec = self.records[-1]
        gx, gy, _ = self.goal
        if math.hypot(xy[0] - gx, xy[1] - gy) <= self.switch_m:
            self._close(t, REACHED, f"base within {self.switch_m:.2f} m (loop switch)")
            return self._next(t, xy)
        if t - rec.sent_s > self.stall_s:
            self.done = True
            h = "none" if person is None else f"({person[0]:.2f}, {person[1]:.2f})"
            why = (
                f"patrol stalled: no goal for {self.stall_s:.0f} s after goal "
                f"{self.goals_reached} (base at ({xy[0]:.2f}, {xy[1]:.2f}), person at {h})"
            )
            self._close(t, ABORTED, why)
            return PatrolStep(outcome=ABORTED, reason=why)
        return PatrolStep()

    def _stalled(self, t: float, xy: tuple[float, float], person) -> PatrolStep | None:
        """Sequence mode: the base within still_m of one point for stall_s ends the patrol."""
        a = self._anchor
        if a is None or math.hypot(xy[0] - a[1], xy[1] - a[2]) > self.still_m:
            self._anchor = (t, xy[0], xy[1])
            return None
        if t - a[0] <= self.stall_s:
            return None
        self.done = True
        h = "none" if person is None else f"({person[0]:.2f}, {person[1]:.2f})"
        why = (
            f"patrol stalled at goal {len(self.records)} of {len(self.goals)}: the base moved "
            f"less than {self.still_m:.2f} m in {self.stall_s:.0f} s (at ({xy[0]:.2f}, "
            f"{xy[1]:.2f}), person at {h}); {self.goals_reached} goals reached"
        )
        self._close(t, ABORTED, why)
        return PatrolStep(outcome=ABORTED, reason=why)

    def _sequence_step(self, t, xy, person, aborted, succeeded, text) -> PatrolStep:
        rec = self.records[-1]
        stalled = self._stalled(t, xy, person)
        if stalled is not None:
            return stalled
        fresh = t - rec.sent_s < self.status_grace_s
        verdict = self.judge.step(
            t, xy, person, planner_aborted=aborted and not fresh,
            planner_succeeded=succeeded, planner_text=text,
        )  # fmt: skip
        if verdict is not None:
            self._close(t, verdict.outcome, verdict.reason)
        elif rec.budget_s is not None and t - rec.sent_s > rec.budget_s:
            self._close(t, TIMEOUT, f"not reached within its {rec.budget_s:.0f} s sim")
        else:
            return PatrolStep()
        if len(self.records) < len(self.goals):
            return self._next(t, xy)
        self.done = True
        n = len(self.goals)
        if self.goals_reached == n:
            return PatrolStep(outcome=REACHED, reason=f"patrol: all {n} goals reached")
        missed = [r.index + 1 for r in self.records if not r.reached]
        why = f"patrol: {self.goals_reached} of {n} goals reached (missed: {missed})"
        return PatrolStep(outcome=ABORTED, reason=why)

    def summary(self) -> list[dict]:
        """The goals so far (report.json ``patrol_goals``)."""
        return [{**asdict(r), "reached": r.reached} for r in self.records]
