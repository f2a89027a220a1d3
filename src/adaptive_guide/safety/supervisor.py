"""The safety supervisor's cycle, ROS-free: inputs with their arrival times, the table of
checks, the worst level, /safety/state and the rate-bounded /safety/alpha_limit.

Checks (config/safety_supervisor.yaml; docs/safety.md):

- one per source (``sources``): a topic never seen or silent for its ``timeout_s``. A message
  the core cannot use (NaN odom, pose or wrench) does not count as arrived, so a sensor that
  sends garbage trips its source's check like a silent one (the safe side); nor does a stamped
  message whose header stamp does not advance (a frozen /odom re-sent with its old stamp);
- ``tracker_lost``: /legs_tracker/status ``lost`` or ``searching`` (or none yet);
- ``tracker_coasting``: ``coasting`` for longer than its ``on_s``;
- ``grip_released``: the hand force below ``grip_force_n`` while Σ_H is farther than
  ``grip_distance_m`` from the handle;
- ``person_stopped``: the person stands while the base moves on (:mod:`.person_motion`: Σ_H
  still in odom, the base not, armed by a second of walking; held until the person walks again);
- ``person_side_step``: the person walks across the direction to the handle (a step aside,
  :mod:`.person_motion`), held until the cross speed is low again;
- ``hand_force``: |f| above ``hand_force_limit_n`` (released below ``hand_force_release_n``);
- ``e_stop``: /e_stop true; released only by /e_stop false, never by a timeout.

Each check has a policy (slow: α_B <= ``slow_alpha_limit``; stop: α_B <= 0; off), a time
hysteresis (:class:`Hysteresis`: trips after ``on_s``, releases after ``off_s`` of its release
condition) and reports one :class:`CheckStatus` per cycle. The worst level sets the limit's
target; the limit follows it through :class:`AlphaLimitRamp`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from adaptive_guide import robot_description as rd
from adaptive_guide.geometry import Pose2D
from adaptive_guide.guidance.steps import Input
from adaptive_guide.safety.checks import AlphaLimitRamp, CheckStatus, Hysteresis, Level
from adaptive_guide.safety.params import CheckParams, SafetySupervisorParams, SourceParams
from adaptive_guide.safety.person_motion import SideStepCue, StanceCue

# the topics whose content the core reads (a source naming one of them is fed by its handler)
ODOM_TOPIC = "/odom"
HUMAN_TOPIC = "/human_pose"
WRENCH_TOPIC = "/cartesian_impedance_controller/ee_wrench"
EE_POSE_TOPIC = "/cartesian_impedance_controller/ee_pose"
TRACKER_TOPIC = "/legs_tracker/status"
E_STOP_TOPIC = "/e_stop"
TRACKER_STATES = ("searching", "tracking", "coasting", "lost")

#: (now_s, the check is active) -> the reason while its condition holds, else None
Condition = Callable[[float, bool], "str | None"]


@dataclass(frozen=True)
class SafetyOutput:
    alpha_limit: float  # /safety/alpha_limit in [0, 1]
    state: str  # /safety/state: ok | slow: <reasons> | stop: <reasons> | estop
    level: Level
    checks: tuple[CheckStatus, ...]  # /diagnostics, one per check, e_stop last


class _Check:
    """A condition with its policy and hysteresis. The reason is kept while the check is
    active, so /safety/state does not change while it releases."""

    def __init__(self, name: str, policy: str, on_s: float, off_s: float, cond: Condition):
        self.name = name
        self.level = Level.of_policy(policy)
        self.hyst = Hysteresis(on_s, off_s)
        self.cond = cond
        self.reason = ""

    def evaluate(self, now_s: float) -> CheckStatus:
        if self.level == Level.OK:
            return CheckStatus(self.name, Level.OK, "off")
        reason = self.cond(now_s, self.hyst.active)
        if reason is not None and (not self.hyst.active or reason != self.reason):
            self.reason = reason
        if not self.hyst.update(now_s, reason is not None):
            return CheckStatus(self.name, Level.OK, "ok")
        return CheckStatus(self.name, self.level, self.reason)


def _finite(values: Sequence[float]) -> bool:
    return all(math.isfinite(v) for v in values)


class SafetySupervisor:
    """Call the ``on_*`` methods as inputs arrive (each returns None, or why it ignored the
    input: the node logs it) and :meth:`step` every 1 / rate_hz."""

    def __init__(self, params: SafetySupervisorParams):
        self.p = params
        self.ramp = AlphaLimitRamp(params.ramp_down_per_s, params.ramp_up_per_s, initial=0.0)
        self.seen: dict[str, float] = {}  # topic -> when a usable message last arrived
        self.stamps: dict[str, float] = {}  # topic -> the newest header stamp [s] seen
        self.e_stop = False
        self.tracker: str | None = None
        to = params.input_timeout_s
        self.force = Input(to)  # |f| at the hand [N]
        self.odom = Input(to)  # X_B (odom)
        self.human = Input(to)  # Σ_H in base_link [m]
        self.handle = Input(to)  # the handle in base_link [m]
        self.stance = StanceCue(
            params.person_speed_window_s,
            params.person_stopped_speed_mps,
            params.person_walking_speed_mps,
            params.person_stopped_base_speed_mps,
            params.person_walk_arm_s,
            params.person_stopped_patience_s,
            params.person_stopped_ratio,
        )
        self.side_step = SideStepCue(
            self.stance.person, params.side_step_speed_mps, params.side_step_release_mps
        )
        self.checks = [self._source_check(s) for s in params.sources]
        self.checks += [
            self._check("tracker_lost", params.tracker_lost, self._tracker_lost),
            self._check("tracker_coasting", params.tracker_coasting, self._coasting),
            self._check("grip_released", params.grip_released, self._grip_released),
            self._check("person_stopped", params.person_stopped, self._person_stopped),
            self._check("person_side_step", params.person_side_step, self._person_side_step),
            self._check("hand_force", params.hand_force, self._hand_force),
        ]

    # --- inputs -----------------------------------------------------------------------
    def on_topic(self, topic: str, now_s: float, stamp_s: float = 0.0) -> bool:
        """A message arrived on ``topic``: alive (True), unless its header stamp [s] (0: none)
        is not newer than the newest seen, which is how a frozen sensor re-sending its last
        message looks (two messages of one instant, e.g. Σ_H from both lasers, are fine: the
        next newer one refreshes). A stamp older by more than 1 s is a restart (sim time
        reset): accepted."""
        if stamp_s > 0.0:
            last = self.stamps.get(topic, -math.inf)
            if last - 1.0 <= stamp_s <= last:
                return False
            self.stamps[topic] = stamp_s
        self.seen[topic] = now_s
        return True

    def on_e_stop(self, now_s: float, engaged: bool) -> None:
        self.e_stop = bool(engaged)
        self.seen[E_STOP_TOPIC] = now_s

    def on_tracker_status(self, now_s: float, status: str) -> str | None:
        self.tracker = status
        self.seen[TRACKER_TOPIC] = now_s
        if status not in TRACKER_STATES:
            return f"unknown tracker status {status!r}: counts as lost"
        return None

    def on_wrench(self, now_s: float, force: Sequence[float], stamp_s: float = 0.0) -> str | None:
        """The hand's force [N] (any frame: only its norm is used)."""
        if not _finite(force):
            return "non-finite ee_wrench ignored (counts as silence)"
        if self.on_topic(WRENCH_TOPIC, now_s, stamp_s):
            self.force.set(math.sqrt(sum(f * f for f in force)), now_s)
        return None

    def on_odom(self, now_s: float, pose: Pose2D | None, stamp_s: float = 0.0) -> str | None:
        if pose is None or not _finite(pose):
            return "non-finite /odom ignored (counts as silence)"
        if self.on_topic(ODOM_TOPIC, now_s, stamp_s):
            self.odom.set(pose, now_s)
            self.stance.base.add(now_s, pose.x, pose.y)
        return None

    def on_human(
        self, now_s: float, xy: Sequence[float] | None, frame_id: str, stamp_s: float = 0.0
    ) -> str | None:
        """Σ_H [m] in base_link (or no frame), or in odom (moved with the latest /odom)."""
        if xy is None or not _finite(xy):
            return "non-finite /human_pose ignored (counts as silence)"
        if not self.on_topic(HUMAN_TOPIC, now_s, stamp_s):
            return None  # not newer: the source's check judges the silence
        base = self.odom.fresh(now_s)
        if frame_id in (self.p.base_frame, ""):
            self.human.set((xy[0], xy[1]), now_s)
            if base is not None:  # the stance cue needs Σ_H in odom
                self.stance.person.add(now_s, *base.transform_point(xy[0], xy[1]))
        elif frame_id == self.p.odom_frame:
            if base is None:
                return "/human_pose in odom without a fresh /odom: grip check skipped"
            self.human.set(base.inverse().transform_point(xy[0], xy[1]), now_s)
            self.stance.person.add(now_s, xy[0], xy[1])
        else:
            return f"/human_pose in {frame_id!r}: grip check skipped"
        return None

    def on_ee_pose(self, now_s: float, xyz: Sequence[float] | None, frame_id: str) -> str | None:
        """The measured handle in the arm base frame (or base_link)."""
        if xyz is None or not _finite(xyz):
            return "non-finite ee_pose ignored (counts as silence)"
        self.seen[EE_POSE_TOPIC] = now_s
        if frame_id in (self.p.arm_frame, ""):
            self.handle.set(rd.ARM_BASE_IN_BASE.transform_point(xyz[0], xyz[1]), now_s)
        elif frame_id == self.p.base_frame:
            self.handle.set((xyz[0], xyz[1]), now_s)
        else:
            return f"ee_pose in {frame_id!r}: the nominal handle is used"
        return None

    # --- checks -----------------------------------------------------------------------
    def _check(self, name: str, cp: CheckParams, cond: Condition) -> _Check:
        return _Check(name, cp.policy, cp.on_s, cp.off_s, cond)

    def _source_check(self, s: SourceParams) -> _Check:
        clock_timeout_s = max(s.timeout_s, self.p.clock_timeout_s)

        def silent(now_s: float, _active: bool) -> str | None:
            t = self.seen.get(s.topic)
            if t is None:
                return f"no {s.name} yet"
            # against the newest arrival of the sources (never ahead of the clock), and the clock
            newest = min(max(self.seen.get(x.topic, -math.inf) for x in self.p.sources), now_s)
            if newest - t > s.timeout_s or now_s - t > clock_timeout_s:
                return f"{s.name} silent"
            if t - now_s > s.timeout_s:  # the clock went back (a restart)
                return f"{s.name} silent"
            return None

        return _Check(s.name, s.policy, 0.0, s.off_s, silent)  # the timeout is its on-delay

    def _tracker_lost(self, _now_s: float, _active: bool) -> str | None:
        if self.tracker is None:
            return "no tracker status"
        if self.tracker in ("tracking", "coasting"):
            return None
        return f"tracker {self.tracker}"

    def _coasting(self, _now_s: float, _active: bool) -> str | None:
        return "tracker coasting too long" if self.tracker == "coasting" else None

    def _grip_released(self, now_s: float, _active: bool) -> str | None:
        f, h = self.force.fresh(now_s), self.human.fresh(now_s)
        if f is None or h is None:  # silence is the sources' checks' business
            return None
        hx, hy = self._handle_in_base(now_s)
        away = math.hypot(h[0] - hx, h[1] - hy) > self.p.grip_distance_m
        return "grip released" if f < self.p.grip_force_n and away else None

    def _person_stopped(self, now_s: float, active: bool) -> str | None:
        return "person stopped walking" if self.stance.condition(now_s, active) else None

    def _handle_in_base(self, now_s: float) -> Sequence[float]:
        """The measured handle in base_link [m], or the nominal one without a fresh ee_pose."""
        return self.handle.fresh(now_s) or self.p.nominal_handle_in_base_m

    def _person_side_step(self, now_s: float, active: bool) -> str | None:
        base = self.odom.fresh(now_s)
        handle_xy = None
        if base is not None:  # the handle in odom, as Σ_H's window is
            handle_xy = base.transform_point(*self._handle_in_base(now_s))
        stepping = self.side_step.condition(now_s, active, handle_xy)
        return "person stepped aside" if stepping else None

    def _hand_force(self, now_s: float, active: bool) -> str | None:
        f = self.force.fresh(now_s)
        bound = self.p.hand_force_release_n if active else self.p.hand_force_limit_n
        if f is None or f <= bound:
            return None
        return f"hand force over {self.p.hand_force_limit_n:g} N"

    # --- cycle ------------------------------------------------------------------------
    def step(self, now_s: float) -> SafetyOutput:
        statuses = [c.evaluate(now_s) for c in self.checks]
        statuses.append(
            CheckStatus("e_stop", Level.ESTOP, "e_stop engaged")
            if self.e_stop
            else CheckStatus("e_stop", Level.OK, "ok")
        )
        level = max(s.level for s in statuses)
        target = {Level.OK: 1.0, Level.SLOW: self.p.slow_alpha_limit}.get(level, 0.0)
        limit = self.ramp.update(now_s, target)
        if level == Level.ESTOP:
            state = "estop"
        elif level == Level.OK:
            state = "ok"
        else:
            reasons = "; ".join(s.message for s in statuses if s.level == level)
            state = f"{level.name.lower()}: {reasons}"
        return SafetyOutput(limit, state, level, tuple(statuses))
