"""The person's stance and side steps, from the motion of Σ_H against the base's and the
handle's (safety_supervisor's ``person_stopped`` and ``person_side_step`` checks; docs/safety.md
"The person's own faults"). ROS-free.

A person who stops walking while holding the handle plants their feet: Σ_H (the legs tracker's
centre of the leg pair) stays still in odom while the base goes on. The cue is the speed of Σ_H
over a short window against the base's over the same window:

* armed once the person has walked with the base (Σ_H faster than ``walking_speed_mps``, the
  base faster than ``base_speed_mps``) for ``arm_s``, so the start of a walk, where the base
  moves first and the person follows a reaction time later, is never read as a stop, nor is a
  person who walks up to the handle after a stop and slows there until the pull builds again;
* on: armed, Σ_H slower than ``stopped_speed_mps`` and than ``stopped_ratio`` times the base's
  speed while the base is faster than ``base_speed_mps`` (the base moves away from a person who
  stands; the ratio keeps a slow walk behind a slow base from reading as a stop);
* held, once tripped, until Σ_H is faster than ``walking_speed_mps`` again (the person walks on:
  released and disarmed until the next ``arm_s`` of walking), or until the base has stood for
  ``patience_s`` (released, still armed). The patience is the resume path for a person who waits
  for the guide's pull (as the paper's person follows the handle) while the guide waits for the
  person: the base starts again at the supervisor's ramp, and if the person still stands the cue
  trips again as soon as the base is faster than ``base_speed_mps`` (a nudge every few seconds,
  never a drag).

Speeds are finite differences over ``window_s`` of the samples as they arrived (odom for the
base; Σ_H moved into odom with the latest base pose), None while the window holds less than
half its length of samples (a fresh start or a gap: the cue says nothing).

A person who steps aside while holding the handle walks across the line from their centre to
the handle: guided, the person follows the handle as a trailer follows its hitch (they walk
toward the pull, and the handle keeps ahead of them), so Σ_H's velocity points at the handle,
at corners too, where the handle swings and the person turns after it. :class:`SideStepCue`
is Σ_H's velocity over the same window, its component across the direction from Σ_H to the
handle (both in odom): on above ``on_speed_mps``, released below ``off_speed_mps`` (the step
is done: the person stands, or walks toward the handle again).
"""

from __future__ import annotations

import math
from collections import deque

from adaptive_guide.safety.checks import Hysteresis

#: a base slower than this [m/s] stands (the patience counts from then)
BASE_STILL_MPS = 0.05


class SpeedWindow:
    """Planar speed [m/s] of a point from its (t, x, y) samples over the last ``window_s``."""

    def __init__(self, window_s: float):
        self.window_s = window_s
        self.samples: deque[tuple[float, float, float]] = deque()

    def add(self, t_s: float, x_m: float, y_m: float) -> None:
        if self.samples and t_s <= self.samples[-1][0]:
            if t_s < self.samples[-1][0] - 1.0:  # time ran back (a sim restart): start again
                self.samples.clear()
            else:
                return  # not newer: nothing to learn
        self.samples.append((t_s, x_m, y_m))
        while len(self.samples) > 2 and t_s - self.samples[1][0] >= self.window_s:
            self.samples.popleft()

    def speed(self, now_s: float) -> float | None:
        """Speed over the window ending at the newest sample; None when the samples span less
        than half the window or the newest is older than a window at ``now_s`` [s]."""
        v = self.velocity(now_s)
        return None if v is None else math.hypot(*v)

    def velocity(self, now_s: float) -> tuple[float, float] | None:
        """(vx, vy) [m/s] over the window, under the same conditions as :meth:`speed`."""
        if len(self.samples) < 2:
            return None
        t0, x0, y0 = self.samples[0]
        t1, x1, y1 = self.samples[-1]
        if t1 - t0 < 0.5 * self.window_s or now_s - t1 > self.window_s:
            return None
        return (x1 - x0) / (t1 - t0), (y1 - y0) / (t1 - t0)


class StanceCue:
    """The ``person_stopped`` condition (module docstring) with its arming."""

    def __init__(
        self,
        window_s: float,
        stopped_speed_mps: float,
        walking_speed_mps: float,
        base_speed_mps: float,
        arm_s: float,
        patience_s: float,
        stopped_ratio: float = 0.5,
    ):
        self.person = SpeedWindow(window_s)
        self.base = SpeedWindow(window_s)
        self.stopped_speed_mps = stopped_speed_mps
        self.walking_speed_mps = walking_speed_mps
        self.base_speed_mps = base_speed_mps
        self.stopped_ratio = stopped_ratio
        # armed after arm_s of walking with the base; only a release or a walk alone disarms it
        self._arm = Hysteresis(arm_s, math.inf)
        # held: the base has stood (slower than BASE_STILL_MPS) for patience_s
        self._patience = Hysteresis(patience_s, 0.0)
        self.patience_out = False  # held past its patience: releasing

    @property
    def armed(self) -> bool:
        return self._arm.active

    def condition(self, now_s: float, active: bool) -> bool:
        """True while the person stands and the base would pull them along (or, ``active``,
        until they walk again)."""
        vp, vb = self.person.speed(now_s), self.base.speed(now_s)
        if not active:
            self._patience.reset()
            self.patience_out = False
        elif self.patience_out or self._patience.update(
            now_s, vb is not None and vb <= BASE_STILL_MPS
        ):
            self.patience_out = True
            return False
        walking = vp is not None and vp > self.walking_speed_mps
        if walking and active:
            self._arm.reset()  # released: armed again after arm_s of walking with the base
            return False
        with_base = walking and vb is not None and vb > self.base_speed_mps
        if walking and not with_base:
            # walks while the base does not (up to the handle after a patience release): the
            # next slowing at the handle is the wait for the pull, not a stop
            self._arm.reset()
        else:
            self._arm.update(now_s, with_base)
        if vp is None or active:
            return active  # no cue: hold what is (the sources' checks judge the silence)
        return bool(
            self.armed
            and vb is not None
            and vp < self.stopped_speed_mps
            and vp < self.stopped_ratio * vb
            and vb > self.base_speed_mps
        )


#: a person nearer the handle than this [m] has no direction to it worth judging
MIN_HANDLE_DISTANCE_M = 0.1
#: Σ_H faster than this [m/s] is no step but a jump of the track (a re-lock elsewhere)
MAX_PERSON_SPEED_MPS = 2.0


class SideStepCue:
    """The ``person_side_step`` condition (module docstring): Σ_H's speed across the direction
    from Σ_H to the handle [m/s], on above ``on_speed_mps``, held until below
    ``off_speed_mps``."""

    def __init__(self, person: SpeedWindow, on_speed_mps: float, off_speed_mps: float):
        self.person = person  # Σ_H in odom (shared with the stance cue)
        self.on_speed_mps = on_speed_mps
        self.off_speed_mps = off_speed_mps
        self.lateral_mps: float | None = None  # the last cross speed, signed (+ = to the left)

    def cross_speed(self, now_s: float, handle_xy: tuple[float, float] | None) -> float | None:
        """Σ_H's velocity across Σ_H -> handle [m/s] (+: to the left of that direction), None
        without a velocity, a handle, with the handle within MIN_HANDLE_DISTANCE_M, or Σ_H faster
        than MAX_PERSON_SPEED_MPS (the track jumped)."""
        v = self.person.velocity(now_s)
        if v is None or handle_xy is None or math.hypot(*v) > MAX_PERSON_SPEED_MPS:
            return None
        _, px, py = self.person.samples[-1]
        ex, ey = handle_xy[0] - px, handle_xy[1] - py
        d = math.hypot(ex, ey)
        if d < MIN_HANDLE_DISTANCE_M:
            return None
        return (ex * v[1] - ey * v[0]) / d

    def condition(self, now_s: float, active: bool, handle_xy: tuple[float, float] | None) -> bool:
        """True while the person walks across the handle's direction (``active``: until the
        cross speed falls below off_speed_mps); no cue holds what is."""
        self.lateral_mps = c = self.cross_speed(now_s, handle_xy)
        if c is None:
            return active
        return abs(c) > (self.off_speed_mps if active else self.on_speed_mps)
