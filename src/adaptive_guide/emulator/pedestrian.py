"""A moving obstacle: a pedestrian with two legs walking a waypoint path at constant speed (the
``oblivious`` behaviour: it never avoids anyone, the worst case), and the record every
pedestrian reports (:class:`PedestrianState`, contract 3 of issue 11). The ``social`` behaviour
is :mod:`adaptive_guide.emulator.social_force`. ROS-free and pybullet-free.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

from adaptive_guide.emulator.gait import leg_offsets, step_length_m
from adaptive_guide.geometry import wrap_angle

#: the body disc's radius [m] used for contacts and the social force (shoulder half-width)
BODY_RADIUS_M = 0.22

XY = tuple[float, float]


class PedestrianState(NamedTuple):
    """One pedestrian now, in odom: body centre (x, y) [m], heading [rad], velocity (vx, vy)
    [m/s], the body disc's radius [m], the (left, right) leg centres at scan height [m] and
    the legs' radius [m]."""

    name: str
    x: float
    y: float
    heading_rad: float
    vx: float
    vy: float
    body_radius_m: float
    legs: tuple[XY, XY]
    leg_radius_m: float


def legs_at(
    x: float, y: float, heading: float, offsets: tuple[float, float], separation_m: float
) -> tuple[XY, XY]:
    """(left, right) leg centres [m] of a pelvis at (x, y) facing ``heading`` [rad], the legs
    ``offsets`` [m] ahead of it (gait.leg_offsets) and ``separation_m`` apart laterally."""
    ol, orr = offsets
    c, s = math.cos(heading), math.sin(heading)
    hw = 0.5 * separation_m
    return (x + c * ol - s * hw, y + s * ol + c * hw), (x + c * orr + s * hw, y + s * orr - c * hw)


def check_waits(wait_s: Sequence[float] | None, n_waypoints: int) -> tuple[float, ...]:
    """The per-waypoint pauses [s] (None: all 0); ValueError unless one finite value >= 0 per
    waypoint."""
    if wait_s is None or len(wait_s) == 0:
        return (0.0,) * n_waypoints
    waits = tuple(float(w) for w in wait_s)
    if len(waits) != n_waypoints:
        raise ValueError(f"wait_s: {len(waits)} pauses for {n_waypoints} waypoints (one each)")
    if not all(math.isfinite(w) and w >= 0.0 for w in waits):
        raise ValueError(f"wait_s: pauses must be finite and >= 0 s, got {list(waits)}")
    return waits


class PedestrianBase:
    """What every pedestrian of a scenario has (pedestrians[i] of the YAML): its waypoints
    (at least 2), desired speed [m/s], loop, start delay [s], legs (radius, separation [m],
    walk ratio, height scale for the gait), pauses ``wait_s`` (one per waypoint [s]), body
    radius [m] and name. :class:`Pedestrian` (oblivious) and the social force's
    ``SocialPedestrian`` share this constructor and differ in how they walk."""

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
        *,
        wait_s: Sequence[float] | None = None,
        body_radius_m: float = BODY_RADIUS_M,
        name: str = "pedestrian",
    ):
        if len(waypoints) < 2:
            raise ValueError("a pedestrian needs at least 2 waypoints")
        self.speed = speed_mps
        self.loop = loop
        self.delay = start_delay_s
        self.leg_radius_m = leg_radius_m
        self.sep = leg_separation_m
        self.wr = walk_ratio_m_per_spm
        self.hs = height_scale
        self.body_radius_m = body_radius_m
        self.name = name
        self.waits = check_waits(wait_s, len(waypoints))
        self._init_path(waypoints)

    def _init_path(self, waypoints: list[tuple[float, float]]) -> None:
        """The subclass's own state of its path and motion."""
        raise NotImplementedError


class Pedestrian(PedestrianBase):
    """Walks the polyline ``waypoints`` at ``speed_mps`` after ``start_delay_s``.

    At the end it stops, or turns back along the path if ``loop`` (a back-and-forth walk).
    ``wait_s`` (one per waypoint [s]): it stands that long at a waypoint each time it arrives
    there (the start waypoint: when a loop comes back to it; the start itself waits
    ``start_delay_s``). Oblivious: its position is a function of the time alone.
    """

    def _init_path(self, waypoints: list[tuple[float, float]]) -> None:
        """The polyline's arc length (its position is a function of the time alone)."""
        self.wp = [(float(x), float(y)) for x, y in waypoints]
        seg = [math.dist(a, b) for a, b in zip(self.wp, self.wp[1:], strict=False)]
        self.cum = [0.0]
        for d in seg:
            self.cum.append(self.cum[-1] + d)
        self.length = self.cum[-1]
        self.t = 0.0
        self._pauses = _PauseSchedule(self.cum, self.waits, self.loop) if any(self.waits) else None

    def _at(self, s: float) -> tuple[float, float, float]:
        s = min(max(s, 0.0), self.length)
        for i in range(len(self.wp) - 1):
            if s <= self.cum[i + 1] or i == len(self.wp) - 2:
                (x0, y0), (x1, y1) = self.wp[i], self.wp[i + 1]
                d = max(self.cum[i + 1] - self.cum[i], 1e-9)
                u = (s - self.cum[i]) / d
                return x0 + u * (x1 - x0), y0 + u * (y1 - y0), math.atan2(y1 - y0, x1 - x0)
        raise AssertionError("unreachable")

    def _walked(self, t_s: float) -> tuple[float, bool]:
        """Distance walked along the (unrolled, for a loop) path by t_s [m], and whether it
        stands in a pause then."""
        walking_s = max(0.0, t_s - self.delay)
        if self._pauses is None:
            return walking_s * self.speed, False
        return self._pauses.walked(walking_s, self.speed)

    def state(self, t_s: float) -> tuple[float, float, float, float]:
        """(x, y, heading, speed) at sim time t_s."""
        walked, paused = self._walked(t_s)
        if self.loop and self.length > 0:
            k, r = divmod(walked, self.length)
            if int(k) % 2 == 0:
                x, y, h = self._at(r)
            else:
                x, y, h = self._at(self.length - r)
                h = wrap_angle(h + math.pi)
            return x, y, h, self.speed if t_s > self.delay and not paused else 0.0
        moving = self.delay < t_s and walked < self.length and not paused
        x, y, h = self._at(walked)
        return x, y, h, self.speed if moving else 0.0

    def legs(self, t_s: float) -> tuple[tuple[float, float], tuple[float, float]]:
        """(x, y) of the left and right leg at the scan height."""
        x, y, h, v = self.state(t_s)
        walked = self._walked(t_s)[0]
        L = step_length_m(v, self.wr)
        phase = walked / L if L > 0 else 0.0
        return legs_at(x, y, h, leg_offsets(phase, L, self.hs), self.sep)

    def pedestrian_state(self, t_s: float) -> PedestrianState:
        """The :class:`PedestrianState` at sim time t_s."""
        x, y, h, v = self.state(t_s)
        return PedestrianState(
            self.name, x, y, h, v * math.cos(h), v * math.sin(h), self.body_radius_m,
            self.legs(t_s), self.leg_radius_m,
        )  # fmt: skip


class _PauseSchedule:
    """Walked distance against walking time for a path with pauses at its waypoints: the
    pedestrian arrives at arc length ``s_k`` of the (unrolled) path, stands ``w_k``, walks on.
    A loop repeats forward (arrivals at waypoints 1..n-1) and back (n-2..0) forever."""

    def __init__(self, cum: list[float], waits: tuple[float, ...], loop: bool):
        n, length = len(cum), cum[-1]
        arrivals = [(cum[i], waits[i]) for i in range(1, n)]
        if loop:
            arrivals += [(2.0 * length - cum[i], waits[i]) for i in range(n - 2, -1, -1)]
        self.loop = loop
        self.period_m = 2.0 * length
        self.s = [s for s, _ in arrivals]  # arc length of each arrival [m]
        self.w = [w for _, w in arrivals]  # its pause [s]
        self.w_before = [0.0]  # pauses before arrival k [s]
        for w in self.w:
            self.w_before.append(self.w_before[-1] + w)

    def walked(self, walking_s: float, speed_mps: float) -> tuple[float, bool]:
        if speed_mps <= 0.0:
            return 0.0, False
        base_m = 0.0
        if self.loop and self.period_m > 0.0:
            period_s = self.period_m / speed_mps + self.w_before[-1]
            k, walking_s = divmod(walking_s, period_s)
            base_m = k * self.period_m
        # arrival k happens at s_k / v + (pauses before k); it stands until that + w_k
        for k, s_k in enumerate(self.s):
            t_arrive = s_k / speed_mps + self.w_before[k]
            if walking_s < t_arrive:
                return base_m + (walking_s - self.w_before[k]) * speed_mps, False
            if walking_s < t_arrive + self.w[k]:
                return base_m + s_k, True
        return base_m + walking_s * speed_mps - self.w_before[-1] * speed_mps, not self.loop
