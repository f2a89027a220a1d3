"""Building blocks of the safety supervisor: levels, the time hysteresis of a check, a check's
reported status, and the rate-bounded α_B limit."""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum


class Level(IntEnum):
    """What a check asks of the base, ordered by severity (the worst one wins)."""

    OK = 0
    SLOW = 1  # α_B <= slow_alpha_limit
    STOP = 2  # α_B <= 0: zero virtual torque, the base decelerates to rest
    ESTOP = 3  # as STOP, released only by /e_stop false

    @classmethod
    def of_policy(cls, policy: str) -> Level:
        return {"slow": cls.SLOW, "stop": cls.STOP, "off": cls.OK}[policy]


@dataclass(frozen=True)
class CheckStatus:
    """One check's verdict this cycle (one /diagnostics status)."""

    name: str
    level: Level  # OK when the check is not active (or its policy is off)
    message: str  # the reason while active, else "ok"


class Hysteresis:
    """On once the condition has held for ``on_s``, off once it has been false for ``off_s``.

    A condition that flips back during the wait restarts it; time running back (a sim restart)
    restarts it too, so a jump never trips or releases a check by itself.
    """

    def __init__(self, on_s: float, off_s: float):
        self.on_s = on_s
        self.off_s = off_s
        self.active = False
        self._since: float | None = None  # when the condition started to differ from active

    def reset(self) -> None:
        """Off at once, the wait forgotten."""
        self.active = False
        self._since = None

    def update(self, now_s: float, condition: bool) -> bool:
        if condition == self.active:
            self._since = None
            return self.active
        if self._since is None or now_s < self._since:
            self._since = now_s
        if now_s - self._since >= (self.on_s if condition else self.off_s):
            self.active = condition
            self._since = None
        return self.active


class AlphaLimitRamp:
    """/safety/alpha_limit: moves toward its target at most ``down_per_s`` (falling) or
    ``up_per_s`` (rising) per second, so the virtual torque of eqs. 22-24 (linear in α_B)
    changes at a bounded rate both when a stop starts and when the walk resumes.

    It starts at ``initial`` (0: nothing is known at start, the safe side). A non-finite
    target counts as 0; time running back holds the value for that cycle.
    """

    def __init__(self, down_per_s: float, up_per_s: float, initial: float = 0.0):
        self.down_per_s = down_per_s
        self.up_per_s = up_per_s
        self.value = initial
        self._last_s: float | None = None

    def update(self, now_s: float, target: float) -> float:
        dt = 0.0 if self._last_s is None else max(0.0, now_s - self._last_s)
        self._last_s = now_s
        target = min(max(target, 0.0), 1.0) if math.isfinite(target) else 0.0
        if target < self.value:
            self.value = max(target, self.value - self.down_per_s * dt)
        else:
            self.value = min(target, self.value + self.up_per_s * dt)
        return self.value
