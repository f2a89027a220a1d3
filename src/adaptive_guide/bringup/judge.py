"""Re-export of :mod:`adaptive_guide.evaluation.judge` (the judge moved there).

Kept only until no file imports ``adaptive_guide.bringup.judge``; then it is deleted
(/tmp/coord/requests.md).
"""

from adaptive_guide.evaluation.judge import (
    ABORTED,
    COMPLETED,
    FAILED,
    INTERRUPTED,
    REACHED,
    TIMEOUT,
    StopWatch,
    in_goal_region,
)

__all__ = [
    "ABORTED",
    "COMPLETED",
    "FAILED",
    "INTERRUPTED",
    "REACHED",
    "TIMEOUT",
    "StopWatch",
    "in_goal_region",
]
