"""A node's own health for /diagnostics (issue 15 item 4), ROS-free.

Each node shell feeds :class:`NodeHealth` with the arrival time of every input message and the
errors it meets; once a second (sim time) it publishes :meth:`NodeHealth.report` as one
diagnostic_msgs/DiagnosticStatus named ``<node>: health`` (ros/health_io.py), so that
rqt_runtime_monitor-style tools see input rates, stale inputs and the last error of every node.

- A streaming input (``stale_s`` set) is *stale* when nothing arrived for ``stale_s`` seconds,
  or nothing ever did; an event input (``stale_s`` None: a goal, a latched map) is never stale.
- The rate of an input is the number of arrivals within the last ``window_s`` seconds divided by
  the time they span (arrivals - 1 over first-to-last; 0 with fewer than two).
- An error (a refused message, an exception in a callback) is held for ``error_hold_s``: the
  level is WARN while any input is stale or an error is that recent, OK otherwise. A node never
  reports ERROR here: what is a stop is the safety supervisor's to judge.
Times are in seconds of one clock (the node's rospy time); a clock that jumps back (a bag
restarting, the emulator's reset) clears the arrivals instead of reporting negative ages.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field

OK, WARN = 0, 1  # DiagnosticStatus.OK, .WARN


@dataclass
class _Input:
    stale_s: float | None
    times: deque = field(default_factory=deque)  # arrival times within the window [s]
    count: int = 0
    last_s: float | None = None


@dataclass(frozen=True)
class HealthReport:
    """One status: level (OK or WARN), a one-line message and its key/value pairs."""

    level: int
    message: str
    values: list[tuple[str, str]]
    stale: list[str]


class NodeHealth:
    """Input rates, stale inputs and the last error of one node."""

    def __init__(self, node: str, window_s: float = 5.0, error_hold_s: float = 10.0) -> None:
        """``window_s``: the rate's window [s]; ``error_hold_s``: how long an error keeps the
        level at WARN [s]."""
        if not (window_s > 0.0 and error_hold_s >= 0.0):
            raise ValueError(f"window_s {window_s} must be > 0, error_hold_s {error_hold_s} >= 0")
        self.node = node
        self.window_s = window_s
        self.error_hold_s = error_hold_s
        self.inputs: dict[str, _Input] = {}
        self.errors = 0
        self.last_error = ""
        self.last_error_s: float | None = None

    def add_input(self, name: str, stale_s: float | None = None) -> None:
        """Declare an input (a topic); ``stale_s`` [s] for a stream, None for an event input."""
        if stale_s is not None and not stale_s > 0.0:
            raise ValueError(f"{name}: stale_s must be > 0 or None, got {stale_s}")
        self.inputs.setdefault(name, _Input(stale_s))

    def arrived(self, name: str, now_s: float) -> None:
        """A message of input ``name`` arrived at ``now_s`` (an undeclared name is an event
        input from then on)."""
        if not math.isfinite(now_s):
            return
        inp = self.inputs.setdefault(name, _Input(None))
        if inp.last_s is not None and now_s < inp.last_s:
            inp.times.clear()  # the clock went back
        inp.times.append(now_s)
        inp.count += 1
        inp.last_s = now_s
        self._trim(inp, now_s)

    def error(self, text: str, now_s: float) -> None:
        """Something went wrong at ``now_s`` (the newest error is the one reported)."""
        self.errors += 1
        self.last_error = " ".join(str(text).split())[:200]  # one line, bounded
        self.last_error_s = now_s if math.isfinite(now_s) else None

    def _trim(self, inp: _Input, now_s: float) -> None:
        while inp.times and (inp.times[0] < now_s - self.window_s or inp.times[0] > now_s):
            inp.times.popleft()

    def rate_hz(self, name: str, now_s: float) -> float:
        """Arrivals per second of ``name`` over the last ``window_s`` [Hz]."""
        inp = self.inputs[name]
        self._trim(inp, now_s)
        if len(inp.times) < 2:
            return 0.0
        span = inp.times[-1] - inp.times[0]
        return (len(inp.times) - 1) / span if span > 0.0 else 0.0

    def stale(self, now_s: float) -> list[str]:
        """The streaming inputs silent for longer than their ``stale_s`` (or never heard)."""
        out = []
        for name, inp in self.inputs.items():
            if inp.stale_s is None:
                continue
            if inp.last_s is None or now_s - inp.last_s > inp.stale_s or now_s < inp.last_s:
                out.append(name)
        return out

    def report(self, now_s: float) -> HealthReport:
        stale = self.stale(now_s)
        recent = (
            self.last_error_s is not None and 0.0 <= now_s - self.last_error_s <= self.error_hold_s
        )
        values: list[tuple[str, str]] = []
        for name, inp in self.inputs.items():
            values.append((f"{name} rate_hz", f"{self.rate_hz(name, now_s):.2f}"))
            age = "never" if inp.last_s is None else f"{max(0.0, now_s - inp.last_s):.2f}"
            values.append((f"{name} age_s", age))
            values.append((f"{name} count", str(inp.count)))
        values.append(("stale_inputs", ", ".join(stale)))
        values.append(("errors", str(self.errors)))
        values.append(("last_error", self.last_error))
        err_age = "" if self.last_error_s is None else f"{max(0.0, now_s - self.last_error_s):.2f}"
        values.append(("last_error_age_s", err_age))
        parts = []
        if stale:
            parts.append("stale: " + ", ".join(stale))
        if recent:
            parts.append("error: " + self.last_error)
        level = WARN if parts else OK
        return HealthReport(level, "; ".join(parts) or "ok", values, stale)
