"""The last line against people: a time-to-collision guard that does not trust the optimiser.

ROS-free. Issue 11 item 3: the TEB (and the planner's yielding) should keep the guided system
clear of moving people; this guard checks, every control cycle, the *current* motion of the
three parts of the guided system against every predicted person and holds the base when a
collision is closer in time than ``ttc_threshold_s``.

Model (all in the planner's global frame, constant velocity over the horizon):

- parts: the base as ``base_circles`` discs along base_link's x covering the (padded)
  rectangle (the TEB's circle model, footprint.GuidedFootprint.base_circles), each moving with
  the rigid-body velocity of its centre ``v + wz x r`` at this instant (a rotation is
  linearised: over the guard's horizon of a few seconds the base turns little); the arm as a
  disc of ``arm_radius_m`` around the handle point (where the arm meets the person: the part
  that sticks out behind the base), moving with the handle's velocity; the guided person as a
  disc of ``person_radius_m`` moving with the person's velocity.
- people: :class:`~.people.PredictedPerson` at constant velocity, its disc inflated by its
  uncertainty (``radius_m + n_sigma * sigma(t)``, sigma growing linearly with the prediction
  time up to ``sigma_max_m``, then constant: exactly :meth:`PredictedPerson.at`). Static
  people (``static=True``) are ignored: they are costmap obstacles the planner plans around.

Time to collision, **closed form** (no sampling, so no time resolution: exact to rounding):
with the relative position ``d(t) = d0 + dv t`` of the two centres and the sum of the radii
``R(t) = R0 + k t`` (k: the person's radius growth [m/s]), the discs touch when
``|d(t)|^2 - R(t)^2 = a t^2 + 2 b t + c <= 0`` with ``a = dv.dv - k^2``, ``b = d0.dv - R0 k``,
``c = d0.d0 - R0^2``; the TTC is its smallest root >= 0 (``c / (-b + sqrt(b^2 - a c))``, the
stable form), 0 when the discs already overlap (c <= 0), inf when they never touch within
``horizon_s``. Where the uncertainty stops growing (sigma_max_m, at t_cap) a second such
quadratic with k = 0 from t_cap on gives the root after it. A pedestrian walking away
(b >= 0, a >= 0) or parallel with a gap (dv = 0, the gap larger than the growth over the
horizon) gives inf.

Decision (a state machine with hysteresis; call :meth:`TtcGuard.update` every cycle). Three
predictions of the same people against the parts, each closed form:

- *go on*: the parts at their current velocities, the people's discs inflated (the TTC above);
- *stop*: the parts where a stop at ``brake_decel_mps2`` leaves them (each moved by its velocity
  times half the base's stopping time), at rest, the discs inflated: does holding keep every
  part out of the people's predicted paths?
- *pass*: the current motion against the people's bodies alone (``radius_m``, no uncertainty)
  plus ``pass_margin_m``: does going on pass them?

Stop when the go-on TTC is below ``ttc_threshold_s``, except when a stop would leave a part in
a person's path (the stop prediction touches within ``horizon_s``) and going on passes (the
pass prediction never touches): a hold would then freeze, say, the guided person on an
oncoming pedestrian's line while the base has already stepped aside (people_headon_hall_4m,
ROS lane), and going on lets the person follow the sidestep out of the way. Also stop, earlier
(*passive*), when a pedestrian crossing the base's heading at ``passive_min_angle_rad`` or more
would walk into the stopped system within ``passive_ttc_s`` and going on does not pass either
(both the go-on and the pass predictions touch within ``horizon_s``):
no motion of the guided system (1.9 m from the base's front to the person's back, at <= 0.5
m/s, the person following the base's own path) clears a crosser's lane in that time, so the
system is at rest, not moving into him, when he arrives (passive motion safety: if a contact
cannot be avoided, the robot is standing; crossing_pedestrian's looping walker). Once stopped,
release only after the TTC stayed above ``ttc_threshold_s + release_margin_s`` (and, after a
passive stop, no crosser would walk into the standing system within ``passive_ttc_s``) for
``release_time_s``. Non-finite inputs (a pose, a velocity, a person's numbers, the time) take
the safe side: stop, with the reason in the text; never an exception.

The stop is a hold: the planner publishes a hold (the robot's pose as the only target, status
text ``hold: ttc 1.1 s to person 3 (arm)``, /obstacle_avoidance/hold true); the human guidance
holds its target and base_admittance ramps the base to rest at its ``hold_deceleration``
(config/base_admittance.yaml: 1 m/s^2, ``brake_decel_mps2`` here), ignoring the guided person's
push, so from 0.8 m/s the base stops in 0.8 s over 0.32 m and the person on the handle is not
yanked. The threshold (1.5 s) is above that stopping time.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from adaptive_guide.geometry import Pose2D, rot2
from adaptive_guide.navigation.people import PredictedPerson
from adaptive_guide.params import param

#: part names in a GuardDecision (contract 5)
PART_BASE, PART_ARM, PART_PERSON = "base", "arm", "person"


@dataclass(frozen=True)
class GuardParams:
    """config/obstacle_avoidance.yaml ``guard:`` (SI units)."""

    enabled: bool = True
    ttc_threshold_s: float = param(1.5, lo=0.0, hi=10.0)  # stop below this time to collision [s]
    # release only when the TTC stayed above threshold + margin [s] ...
    release_margin_s: float = param(0.5, lo=0.0, hi=10.0)
    release_time_s: float = param(1.0, lo=0.0, hi=30.0)  # ... for this long [s]
    # collisions later than this are not looked at (TTC inf) [s]; >= threshold + margin
    horizon_s: float = param(4.0, lo=0.1, hi=30.0)
    clearance_margin_m: float = param(0.05, lo=0.0, hi=1.0)  # added to every pair of radii [m]
    base_circles: int = param(3, lo=1, hi=20)  # discs covering the base rectangle
    # the stop prediction: the base decelerates at this (base_admittance max_acceleration) [m/s^2]
    brake_decel_mps2: float = param(1.0, lo=0.01, hi=10.0)
    # the pass prediction: bodies without uncertainty, plus this margin [m]
    pass_margin_m: float = param(0.1, lo=0.0, hi=1.0)
    # passive stop: a crosser (at >= passive_min_angle_rad to the base's heading) walks into
    # the stopped system within passive_ttc_s [s] and going on does not pass (0: off)
    passive_ttc_s: float = param(3.0, lo=0.0, hi=30.0)
    passive_min_angle_rad: float = param(1.0, lo=0.0, hi=math.pi / 2)

    def __post_init__(self) -> None:
        if self.horizon_s < self.ttc_threshold_s + self.release_margin_s:
            raise ValueError(
                f"guard: horizon_s {self.horizon_s} is below ttc_threshold_s + release_margin_s "
                f"({self.ttc_threshold_s + self.release_margin_s}): it could never release"
            )


@dataclass(frozen=True)
class GuardDecision:
    """One cycle's verdict (contract 5)."""

    stop: bool  # hold the base (the planner then publishes a hold)
    ttc_s: float  # smallest time to collision over people and parts [s] (inf: none; nan: bad input)
    person_id: int | None
    part: str | None  # "base", "arm" or "person"
    text: str  # "hold: ttc 1.1 s to person 3 (arm)" when stop, else ""
    # why: "ttc" (go-on TTC below the threshold), "passive" (a crosser would walk into the
    # stopped system), "passing" (no stop: a stop would leave a part in a person's path and
    # going on passes), "" (nothing, or releasing)
    mode: str = ""
    ttc_stop_s: float = math.inf  # the stop prediction's TTC [s] (inf: holding keeps clear)


def _first_touch(d0: np.ndarray, dv: np.ndarray, r0: np.ndarray, k: np.ndarray) -> np.ndarray:
    """Smallest t >= 0 with |d0 + dv t| <= r0 + k t (0: touching now; inf: never)."""
    a = np.einsum("...i,...i->...", dv, dv) - k * k
    b = np.einsum("...i,...i->...", d0, dv) - r0 * k
    c = np.einsum("...i,...i->...", d0, d0) - r0 * r0
    disc = b * b - a * c
    hits = (disc >= 0.0) & ((b < 0.0) | (a < 0.0))
    denom = -b + np.sqrt(np.where(hits, disc, 0.0))
    ok = hits & (denom > 0.0)
    t = np.where(ok, c / np.where(ok, denom, 1.0), np.inf)  # the stable form of the root
    return np.where(c <= 0.0, 0.0, t)


def time_to_collision(
    d0: np.ndarray,
    dv: np.ndarray,
    r0: np.ndarray,
    k: np.ndarray,
    horizon_s: float,
    cap_s: np.ndarray | float = math.inf,
) -> np.ndarray:
    """Closed-form time [s] until discs touch (see the module doc), broadcast over pairs.

    d0 (..., 2) relative position [m], dv (..., 2) relative velocity [m/s], r0 (...) sum of the
    radii now [m], k (...) growth of that sum [m/s] until ``cap_s`` (...) [s] from now (the
    uncertainty's sigma_max_m), constant after it. 0: already overlapping; inf: not within
    ``horizon_s``.
    """
    cap = np.broadcast_to(np.asarray(cap_s, float), np.shape(r0))
    t1 = _first_touch(d0, dv, r0, k)
    # after the cap: constant radii, from the relative position at the cap time
    tc = np.where(np.isfinite(cap), cap, 0.0)
    t2 = tc + _first_touch(d0 + dv * tc[..., None], dv, r0 + k * tc, np.zeros_like(r0))
    t = np.where((t1 <= cap) | ~np.isfinite(cap), t1, t2)
    return np.where(t <= horizon_s, t, np.inf)


def _finite(*values: float) -> bool:
    return all(math.isfinite(v) for v in values)


def _growth(q: PredictedPerson, dt0_s: float) -> tuple[float, float]:
    """(growth of the person's predicted radius [m/s], time from now until it stops growing at
    sigma_max_m [s]) ``dt0_s`` after the estimate (as PredictedPerson.at inflates it)."""
    g = q.n_sigma * q.sigma_growth_mps
    if g <= 0.0:
        return 0.0, math.inf
    sigma_now = q.sigma0_m + q.sigma_growth_mps * max(dt0_s, 0.0)
    if sigma_now >= q.sigma_max_m:
        return 0.0, math.inf
    if not math.isfinite(q.sigma_max_m):
        return g, math.inf
    return g, (q.sigma_max_m - sigma_now) / q.sigma_growth_mps


def _person_finite(p: PredictedPerson) -> bool:
    return _finite(
        p.x, p.y, p.vx, p.vy, p.radius_m, p.stamp_s, p.sigma0_m, p.sigma_growth_mps, p.n_sigma
    ) and not math.isnan(p.sigma_max_m)  # inf: no cap


class TtcGuard:
    """The guard's state machine (see the module doc). Radii are the padded ones [m]."""

    def __init__(
        self,
        params: GuardParams,
        base_half_length_m: float,
        base_half_width_m: float,
        arm_radius_m: float,
        person_radius_m: float,
    ):
        self.p = params
        n = params.base_circles
        step = 2.0 * base_half_length_m / n
        #: base circle centres along base_link's x [m] and their radius [m] (as the TEB's)
        self.circle_x_m = -base_half_length_m + step * (np.arange(n) + 0.5)
        self.circle_r_m = math.hypot(step / 2.0, base_half_width_m)
        self.arm_radius_m = arm_radius_m
        self.person_radius_m = person_radius_m
        self.parts = [PART_BASE] * n + [PART_ARM, PART_PERSON]
        self._radii = np.array([self.circle_r_m] * n + [arm_radius_m, person_radius_m])
        self._holding = False
        self._clear_since_s: float | None = None
        self.last: GuardDecision = GuardDecision(False, math.inf, None, None, "")

    @property
    def holding(self) -> bool:
        return self._holding

    def reset(self) -> None:
        """Forget the hold (a new goal, the guard switched off)."""
        self._holding = False
        self._clear_since_s = None

    def part_states(
        self,
        base: Pose2D,
        base_vel: tuple[float, float, float],
        handle_xy: tuple[float, float],
        handle_vel: tuple[float, float],
        person_xy: tuple[float, float],
        person_vel: tuple[float, float],
    ) -> tuple[np.ndarray, np.ndarray]:
        """Centres (P, 2) [m] and velocities (P, 2) [m/s] of the parts, in self.parts' order."""
        cx, cy = rot2(self.circle_x_m, np.zeros_like(self.circle_x_m), base.yaw)
        vx, vy, wz = base_vel
        # rigid-body velocity of each circle centre: v + wz x r (r = the centre's offset)
        centres = np.column_stack([base.x + cx, base.y + cy])
        vels = np.column_stack([vx - wz * cy, vy + wz * cx])
        pos = np.vstack([centres, [handle_xy, person_xy]])
        vel = np.vstack([vels, [handle_vel, person_vel]])
        return pos, vel

    def _bad_input(self, what: str) -> GuardDecision:
        self._holding = True
        self._clear_since_s = None
        self.last = GuardDecision(
            True, math.nan, None, None, f"hold: guard input not finite ({what})"
        )
        return self.last

    def update(
        self,
        now_s: float,
        people: Sequence[PredictedPerson],
        base: Pose2D,
        base_vel: tuple[float, float, float],
        handle_xy: tuple[float, float],
        handle_vel: tuple[float, float],
        person_xy: tuple[float, float],
        person_vel: tuple[float, float],
    ) -> GuardDecision:
        """One cycle at ``now_s`` [s]: the smallest TTC and the (hysteretic) stop decision."""
        if not self.p.enabled:
            self.reset()
            self.last = GuardDecision(False, math.inf, None, None, "")
            return self.last
        checks = (
            ("time", (now_s,)),
            ("base pose", tuple(base)),
            ("base velocity", tuple(base_vel)),
            ("handle", (*handle_xy, *handle_vel)),
            ("guided person", (*person_xy, *person_vel)),
        )
        for what, vals in checks:
            if not _finite(*vals):
                return self._bad_input(what)
        moving = [q for q in people if not q.static]
        for q in moving:
            if not _person_finite(q):
                return self._bad_input(f"person {q.id}")
        pos, vel = self.part_states(base, base_vel, handle_xy, handle_vel, person_xy, person_vel)
        ttc, pid, part = self._closest(now_s, moving, pos, vel)
        # the stop prediction: where a stop at brake_decel_mps2 leaves the parts (each moves by
        # its velocity times half the stopping time), at rest
        t_brake = math.hypot(base_vel[0], base_vel[1]) / self.p.brake_decel_mps2
        rest = np.zeros_like(vel)
        ttc_stop, stop_pid, stop_part = self._closest(
            now_s, moving, pos + vel * (0.5 * t_brake), rest
        )
        ttc_pass = math.inf
        if math.isfinite(ttc_stop):  # only then does the pass prediction matter
            ttc_pass, _, _ = self._closest(now_s, moving, pos, vel, nominal=True)
        crosser = next((q for q in moving if q.id == stop_pid), None)
        passive = (  # a crosser walks into the stopped system and going on collides too
            crosser is not None
            and ttc_stop < self.p.passive_ttc_s
            and math.isfinite(ttc)
            and math.isfinite(ttc_pass)
            and self._crossing(crosser, base.yaw)
        )
        return self._decide(
            now_s, ttc, pid, part, ttc_stop, ttc_pass, (stop_pid, stop_part) if passive else None
        )

    def _crossing(self, q: PredictedPerson, yaw_rad: float) -> bool:
        """Does person ``q`` walk across the base's heading (at >= passive_min_angle_rad)?"""
        speed = math.hypot(q.vx, q.vy)
        if speed < 1e-6:
            return False
        cross = abs(math.cos(yaw_rad) * q.vy - math.sin(yaw_rad) * q.vx) / speed  # |sin angle|
        return cross >= math.sin(self.p.passive_min_angle_rad) - 1e-12

    def _closest(
        self,
        now_s: float,
        people: Sequence[PredictedPerson],
        pos: np.ndarray,
        vel: np.ndarray,
        nominal: bool = False,
    ) -> tuple[float, int | None, str | None]:
        """(smallest TTC [s], person id, part) over people x parts (inf, None, None: none).
        ``nominal``: the people's bodies without their uncertainty, plus pass_margin_m."""
        if not people:
            return math.inf, None, None
        now = np.array([q.at(now_s - q.stamp_s) for q in people])  # (N, 3) x, y, r at now
        qv = np.array([(q.vx, q.vy) for q in people])
        d0 = now[:, None, :2] - pos[None, :, :]  # (N, P, 2)
        dv = qv[:, None, :] - vel[None, :, :]
        if nominal:
            body = np.array([q.radius_m for q in people])[:, None]
            r0 = body + self._radii[None, :] + self.p.clearance_margin_m + self.p.pass_margin_m
            t = time_to_collision(d0, dv, r0, np.zeros_like(r0), self.p.horizon_s)
        else:
            growth, cap = np.array([_growth(q, now_s - q.stamp_s) for q in people]).T
            r0 = now[:, 2:3] + self._radii[None, :] + self.p.clearance_margin_m
            k = np.broadcast_to(growth[:, None], r0.shape)
            cap_s = np.broadcast_to(cap[:, None], r0.shape)
            t = time_to_collision(d0, dv, r0, k, self.p.horizon_s, cap_s)
        i, j = np.unravel_index(int(np.argmin(t)), t.shape)
        if not math.isfinite(t[i, j]):
            return math.inf, None, None
        return float(t[i, j]), people[i].id, self.parts[j]

    def _decide(
        self,
        now_s: float,
        ttc: float,
        pid: int | None,
        part: str | None,
        ttc_stop: float = math.inf,
        ttc_pass: float = math.inf,
        crosser: tuple[int, str] | None = None,
    ) -> GuardDecision:
        """The hysteretic decision from the go-on TTC ``ttc`` [s] (to ``pid``'s ``part``), the
        stop prediction's ``ttc_stop`` [s], the pass prediction's ``ttc_pass`` [s] and the
        crosser who would walk into the stopped system with the part he would touch
        (``crosser``: a passive stop; None: no such person); see the module doc."""
        p = self.p
        # going on passes where a stop would leave a part in a person's path: do not freeze
        passing = math.isfinite(ttc_stop) and not math.isfinite(ttc_pass)
        mode = ""
        if ttc < p.ttc_threshold_s and not passing:
            self._holding = True
            self._clear_since_s = None
            mode = "ttc"
        elif crosser is not None:
            self._holding = True
            self._clear_since_s = None
            mode = "passive"
        elif self._holding:
            if ttc <= p.ttc_threshold_s + p.release_margin_s and not passing:
                self._clear_since_s = None
            elif self._clear_since_s is None or now_s < self._clear_since_s:
                self._clear_since_s = now_s
            if self._clear_since_s is not None and now_s - self._clear_since_s >= p.release_time_s:
                self.reset()
        elif passing and ttc < p.ttc_threshold_s:
            mode = "passing"
        if mode == "passive":  # the decision names the crosser and the part he would touch
            pid, part = crosser
        text = ""
        if self._holding:  # contract 2: "hold: " + the reason
            if mode == "passive":
                text = f"hold: person {pid} crossing, {ttc_stop:.1f} s to the stopped {part}"
            elif pid is not None and ttc <= p.ttc_threshold_s + p.release_margin_s:
                text = f"hold: ttc {ttc:.1f} s to person {pid} ({part})"
            elif pid is not None:  # clear for less than release_time_s yet
                text = f"hold: ttc guard releasing (ttc {ttc:.1f} s to person {pid})"
            else:
                text = "hold: ttc guard releasing (no person on a collision course)"
        self.last = GuardDecision(self._holding, ttc, pid, part, text, mode, ttc_stop)
        return self.last
