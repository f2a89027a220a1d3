"""The safety supervisor's stops of a run (report.json ``safety_stops``) from the changes of
/safety/state (``ok``, ``slow: <reason>``, ``stop: <reason>``, ``estop``; INTERFACES.md).
ROS-free. The state changes only when the set of active reasons changes, so each non-``ok``
state is one entry, ended by the next change."""

from __future__ import annotations

import math
from collections.abc import Sequence

OK = "ok"


def safety_stops(changes: Sequence[tuple[float, str]], t_from_s: float = -math.inf) -> list[dict]:
    """``[{"reason", "start_s", "end_s"}]`` (sim s; ``end_s`` None: still on at the end) of the
    non-ok states in ``changes`` ((t [s], state) in time order), those ending after
    ``t_from_s`` (e.g. the goal: the start-up's ``stop: no ... yet`` before it is not part of
    the walk; a state on at ``t_from_s`` starts there)."""
    out = []
    for k, (t, state) in enumerate(changes):
        end = changes[k + 1][0] if k + 1 < len(changes) else None
        if state == OK or (end is not None and end <= t_from_s):
            continue
        out.append({"reason": state, "start_s": max(t, t_from_s), "end_s": end})
    return out
