"""The robot's holds of a run (report.json ``holds``, ``hold_time_s``; issue 11), ROS-free.

When the robot holds or yields because of a person, the obstacle avoidance's status text (the
planner's StepResult.text, the node core's StatusReport.text, /obstacle_avoidance/status's
GoalStatus.text) starts with :data:`HOLD_PREFIX` followed by the reason (contract 2 of issue 11:
``hold: yielding to person 3``, ``hold: ttc 1.1 s to person 3 (arm)``); any other text is not a
hold. A hold episode runs from the first hold text after a text that is not one to the next text
that is not one, whatever reasons follow each other in between. :class:`StatusTexts` keeps the
changes of the text (both lanes), :func:`hold_episodes` turns them into episodes.
"""

from __future__ import annotations

from collections.abc import Sequence

HOLD_PREFIX = "hold: "


def is_hold(text: str) -> bool:
    """Does this status text say the robot holds because of a person?"""
    return text.startswith(HOLD_PREFIX)


class StatusTexts:
    """The changes of the obstacle avoidance's status text: (t [s], text), bounded."""

    def __init__(self, max_changes: int = 100000):
        self.changes: list[tuple[float, str]] = []
        self.max_changes = max_changes

    def observe(self, t_s: float, text: str) -> None:
        """The status text at ``t_s`` [s] (every status message, or every cycle)."""
        if self.changes and self.changes[-1][1] == text:
            return
        if len(self.changes) < self.max_changes:
            self.changes.append((float(t_s), text))


def hold_episodes(changes: Sequence[tuple[float, str]], t_end_s: float | None = None) -> list[dict]:
    """``[{"reason", "start_s", "end_s"}]`` (``reason``: the first hold text's reason) of the
    hold episodes in ``changes`` ((t [s], text) in time order) up to ``t_end_s`` [s] (the end
    of the walk: a hold still on then ends there; changes after it are not part of the walk;
    None: the last change)."""
    out: list[dict] = []
    cur: dict | None = None
    end_of_run = t_end_s if t_end_s is not None else (changes[-1][0] if changes else 0.0)
    for t, text in changes:
        if t > end_of_run:
            break
        if is_hold(text) and cur is None:
            cur = {"reason": text[len(HOLD_PREFIX) :], "start_s": t, "end_s": None}
        elif not is_hold(text) and cur is not None:
            cur["end_s"] = t
            out.append(cur)
            cur = None
    if cur is not None:
        cur["end_s"] = end_of_run
        out.append(cur)
    return out


def hold_figures(changes: Sequence[tuple[float, str]], t_end_s: float | None = None) -> dict:
    """The report's ``holds`` (count), ``hold_time_s`` (their total duration [s]) and
    ``hold_episodes`` of :func:`hold_episodes`."""
    eps = hold_episodes(changes, t_end_s)
    return {
        "holds": len(eps),
        "hold_time_s": float(sum(e["end_s"] - e["start_s"] for e in eps)),
        "hold_episodes": eps,
    }
