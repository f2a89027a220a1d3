"""Real-time pacing of the simulation loop (ROS-free): how long to sleep so that sim time runs
at ``real_time_factor`` times wall time.

A loop that falls behind (a loaded machine) is re-anchored instead of sprinting to catch up, so
the sim never runs in bursts faster than asked.
"""

from __future__ import annotations

#: behind wall time by more than this [s]: re-anchor rather than catch up
RESYNC_BEHIND_S = 0.1


class RealTimePacer:
    """``real_time_factor`` > 0: sim seconds per wall second; 0: as fast as possible."""

    def __init__(self, real_time_factor: float, sim_s: float, wall_s: float):
        self.rtf = real_time_factor
        self.sim0_s, self.wall0_s = sim_s, wall_s

    def sleep_s(self, sim_s: float, wall_s: float) -> float:
        """Wall seconds to sleep now, at sim time ``sim_s`` and wall time ``wall_s`` [s]."""
        if self.rtf <= 0.0:
            return 0.0
        ahead = (sim_s - self.sim0_s) / self.rtf - (wall_s - self.wall0_s)
        if ahead < -RESYNC_BEHIND_S:
            self.sim0_s, self.wall0_s = sim_s, wall_s
        return max(ahead, 0.0)
