"""People around the guided system: tracked from laser points, predicted over the horizon.

ROS-free. :class:`PredictedPerson` is what the planner (TEB), the time-to-collision guard and
the node's /obstacle_avoidance/people publisher share: a person's position and velocity at a
stamp, and a prediction at constant velocity whose uncertainty grows with the prediction time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class PredictedPerson:
    """One tracked person (never the guided one), in the planner's global frame."""

    id: int
    x: float  # [m] at stamp_s
    y: float  # [m]
    vx: float  # [m/s] filtered velocity
    vy: float  # [m/s]
    radius_m: float  # body radius incl. the tracker's padding [m]
    stamp_s: float  # time of the estimate [s]
    sigma0_m: float = 0.0  # position standard deviation at stamp_s [m]
    sigma_growth_mps: float = 0.0  # the standard deviation grows by this per second ahead [m/s]
    n_sigma: float = 0.0  # the predicted disc is radius_m + n_sigma * sigma(t)
    static: bool = False  # stood still for the patience time: an obstacle, no longer predicted

    def sigma_m(self, dt_s: float) -> float:
        """Position standard deviation [m] ``dt_s`` [s] after stamp_s (0 before it)."""
        return self.sigma0_m + self.sigma_growth_mps * max(dt_s, 0.0)

    def at(self, dt_s: float) -> tuple[float, float, float]:
        """(x [m], y [m], radius [m]) predicted ``dt_s`` [s] after stamp_s at constant
        velocity; the radius is inflated by n_sigma standard deviations."""
        dt = max(dt_s, 0.0)
        r = self.radius_m + self.n_sigma * self.sigma_m(dt)
        return self.x + self.vx * dt, self.y + self.vy * dt, r

    @property
    def speed_mps(self) -> float:
        return math.hypot(self.vx, self.vy)
