"""Publication schedule on sim time: each output has a period; ``due(t)`` lists the outputs
whose time has come. ROS-free."""

from __future__ import annotations

import math


class Schedule:
    """Outputs at fixed rates [Hz] on sim time, first due at t = 0."""

    def __init__(self, rates_hz: dict[str, float]):
        self.period = {k: 1.0 / r for k, r in rates_hz.items()}
        self.next = dict.fromkeys(rates_hz, 0.0)

    def due(self, t_s: float) -> list[str]:
        """Names due at t_s; each is then rescheduled to its next multiple of the period."""
        out = []
        for k, t_next in self.next.items():
            if t_s + 1e-9 >= t_next:
                out.append(k)
                per = self.period[k]
                self.next[k] = (math.floor(t_s / per + 1e-6) + 1) * per
        return out

    def next_time(self) -> float:
        return min(self.next.values())
