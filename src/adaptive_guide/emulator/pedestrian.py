"""A moving obstacle: a pedestrian with two legs walking a waypoint path at constant speed.
ROS-free and pybullet-free."""

from __future__ import annotations

import math

from adaptive_guide.emulator.gait import leg_offsets, step_length_m
from adaptive_guide.geometry import wrap_angle


class Pedestrian:
    """Walks the polyline ``waypoints`` at ``speed_mps`` after ``start_delay_s``.

    At the end it stops, or turns back along the path if ``loop`` (a back-and-forth walk).
    """

    def __init__(
        self,
        waypoints: list[tuple[float, float]],
        speed_mps: float,
        loop: bool = False,
        start_delay_s: float = 0.0,
        leg_radius_m: float = 0.055,
        leg_separation_m: float = 0.2,
        walk_ratio_m_per_spm: float = 0.0062,
        height_scale: float = 0.7,
    ):
        if len(waypoints) < 2:
            raise ValueError("a pedestrian needs at least 2 waypoints")
        self.wp = [(float(x), float(y)) for x, y in waypoints]
        seg = [math.dist(a, b) for a, b in zip(self.wp, self.wp[1:], strict=False)]
        self.cum = [0.0]
        for d in seg:
            self.cum.append(self.cum[-1] + d)
        self.length = self.cum[-1]
        self.speed = speed_mps
        self.loop = loop
        self.delay = start_delay_s
        self.leg_radius_m = leg_radius_m
        self.sep = leg_separation_m
        self.wr = walk_ratio_m_per_spm
        self.hs = height_scale
        self.t = 0.0

    def _at(self, s: float) -> tuple[float, float, float]:
        s = min(max(s, 0.0), self.length)
        for i in range(len(self.wp) - 1):
            if s <= self.cum[i + 1] or i == len(self.wp) - 2:
                (x0, y0), (x1, y1) = self.wp[i], self.wp[i + 1]
                d = max(self.cum[i + 1] - self.cum[i], 1e-9)
                u = (s - self.cum[i]) / d
                return x0 + u * (x1 - x0), y0 + u * (y1 - y0), math.atan2(y1 - y0, x1 - x0)
        raise AssertionError("unreachable")

    def state(self, t_s: float) -> tuple[float, float, float, float]:
        """(x, y, heading, speed) at sim time t_s."""
        walked = max(0.0, t_s - self.delay) * self.speed
        if self.loop and self.length > 0:
            k, r = divmod(walked, self.length)
            if int(k) % 2 == 0:
                x, y, h = self._at(r)
            else:
                x, y, h = self._at(self.length - r)
                h = wrap_angle(h + math.pi)
            return x, y, h, self.speed if t_s > self.delay else 0.0
        moving = self.delay < t_s and walked < self.length
        x, y, h = self._at(walked)
        return x, y, h, self.speed if moving else 0.0

    def legs(self, t_s: float) -> tuple[tuple[float, float], tuple[float, float]]:
        """(x, y) of the left and right leg at the scan height."""
        x, y, h, v = self.state(t_s)
        walked = max(0.0, t_s - self.delay) * self.speed
        L = step_length_m(v, self.wr)
        phase = walked / L if L > 0 else 0.0
        ol, orr = leg_offsets(phase, L, self.hs)
        c, s = math.cos(h), math.sin(h)
        hw = 0.5 * self.sep
        return (x + c * ol - s * hw, y + s * ol + c * hw), (
            x + c * orr + s * hw,
            y + s * orr - c * hw,
        )
