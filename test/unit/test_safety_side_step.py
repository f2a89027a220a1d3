"""The supervisor's person_side_step check (safety/person_motion.py SideStepCue): a person who
steps aside while holding the handle stops the base, and the walk goes on once the step is done;
a guided person who turns after the handle through a 90° corner, a track that jumps (a re-lock)
and a person at the handle do not trip it."""

from __future__ import annotations

import math

import pytest
from test_safety_supervisor import DT, P

from adaptive_guide.geometry import Pose2D
from adaptive_guide.safety import Level, SafetySupervisor
from adaptive_guide.safety.person_motion import SideStepCue, SpeedWindow
from adaptive_guide.safety.supervisor import EE_POSE_TOPIC, HUMAN_TOPIC, ODOM_TOPIC, WRENCH_TOPIC

CONTENT = {ODOM_TOPIC, HUMAN_TOPIC, WRENCH_TOPIC, EE_POSE_TOPIC}
HANDLE_BEHIND_M = 0.8  # the handle behind base_link (ee_link in the default posture) [m]
HOLD_M = 0.4  # the person walks this far behind the handle [m] (D3)
SPEED_MPS = 0.4  # the walk's speed [m/s]


class GuidedWalk:
    """A base driving along a path at SPEED_MPS x the supervisor's limit and a person who
    follows its handle: they walk toward the handle, their walking direction turning after it
    with a first-order lag ``tau_s`` (the emulated person's heading lags the pull by 0.25-0.75
    s, but the body's lateral compliance takes its velocity toward the pull sooner), their
    speed keeping HOLD_M to the handle; a side step adds a lateral velocity. Σ_H reaches the
    supervisor in base_link, stepped at 50 Hz."""

    def __init__(self, tau_s: float = 0.3):
        self.sup = SafetySupervisor(P)
        self.sup.on_tracker_status(0.0, "tracking")
        self.tau_s = tau_s
        self.t, self.s_m = 0.0, 0.0  # time [s], the base's arc length [m]
        self.base = Pose2D(0.0, 0.0, 0.0)
        self.px, self.py, self.heading = -HANDLE_BEHIND_M - HOLD_M, 0.0, 0.0
        self.path = lambda s: (s, 0.0, 0.0)  # arc length [m] -> base pose (x, y, yaw)
        self.side_mps = 0.0  # the side step's velocity, to the person's left [m/s]
        self.jump = (0.0, 0.0)  # added to the next Σ_H once [m] (a track that re-locks)
        self.out = None
        self.max_cross_mps = 0.0

    def handle(self) -> tuple[float, float]:
        return self.base.transform_point(-HANDLE_BEHIND_M, 0.0)

    def run(self, duration_s: float):
        end = self.t + duration_s - 1e-9
        while self.t < end:
            self.t += DT
            base_speed_mps = SPEED_MPS * (0.0 if self.out is None else self.out.alpha_limit)
            self.s_m += base_speed_mps * DT
            self.base = Pose2D(*self.path(self.s_m))
            hx, hy = self.handle()
            dx, dy = hx - self.px, hy - self.py
            d = math.hypot(dx, dy)
            e = math.atan2(math.sin(math.atan2(dy, dx) - self.heading),
                           math.cos(math.atan2(dy, dx) - self.heading))  # fmt: skip
            self.heading += e / self.tau_s * DT
            v = max(0.0, base_speed_mps + 2.0 * (d - HOLD_M))
            c, s = math.cos(self.heading), math.sin(self.heading)
            self.px += (v * c - self.side_mps * s) * DT
            self.py += (v * s + self.side_mps * c) * DT
            for src in P.sources:
                if src.topic not in CONTENT:
                    self.sup.on_topic(src.topic, self.t)
            self.sup.on_odom(self.t, self.base)
            jx, jy = self.jump
            self.jump = (0.0, 0.0)
            self.sup.on_human(
                self.t, self.base.inverse().transform_point(self.px + jx, self.py + jy), "base_link"
            )
            self.sup.on_wrench(self.t, (-15.0, 0.0, 0.0))
            self.out = self.sup.step(self.t)
            if self.sup.side_step.lateral_mps is not None:
                self.max_cross_mps = max(self.max_cross_mps, abs(self.sup.side_step.lateral_mps))
        return self.out

    def status(self):
        return next(c for c in self.out.checks if c.name == "person_side_step")

    def until(self, pred, limit_s: float = 5.0) -> float:
        t0 = self.t
        while not pred(self.run(DT)):
            assert self.t - t0 < limit_s, self.out.state
        return self.t - t0


def walking() -> GuidedWalk:
    w = GuidedWalk()
    w.run(4.0)
    assert w.out.state == "ok" and w.status().level == Level.OK
    return w


def corner_path(radius_m: float, straight_m: float = 3.0):
    """Straight along x for straight_m, a 90° left turn of radius_m, then straight along +y."""
    arc = 0.5 * math.pi * radius_m

    def pose(s: float) -> tuple[float, float, float]:
        if s <= straight_m:
            return (s, 0.0, 0.0)
        if s <= straight_m + arc:
            a = (s - straight_m) / radius_m
            return (straight_m + radius_m * math.sin(a), radius_m * (1.0 - math.cos(a)), a)
        return (straight_m + radius_m, radius_m + s - straight_m - arc, 0.5 * math.pi)

    return pose


@pytest.mark.parametrize("side_mps", [0.4, -0.4])
def test_a_side_step_stops_the_base_and_the_walk_goes_on_after_it(side_mps):
    w = walking()
    w.side_mps = side_mps  # the emulator's step_aside: up to 0.4 m/s to the side
    # the window (0.2 s) fills with the step's motion; the cross speed passes 0.3 m/s after
    # 0.75 x the window, then on_s (0.04 s)
    t = w.until(lambda o: o.level == Level.STOP)
    assert 0.1 < t <= 0.2 + 0.04 + 2 * DT, t
    assert w.out.state == "stop: person stepped aside"
    w.run(0.5)  # still stepping: held
    assert w.out.state == "stop: person stepped aside"
    w.side_mps = 0.0  # the step is done (the person walks after the handle again)
    # the cross speed is below 0.15 m/s within the window, then off_s (0.5 s)
    t = w.until(lambda o: o.state == "ok")
    assert 0.5 <= t <= 0.5 + 0.2 + 2 * DT, t


@pytest.mark.parametrize("radius_m", [0.3, 0.6, 1.0])
def test_a_guided_person_turning_after_the_handle_at_a_corner_is_no_side_step(radius_m):
    w = GuidedWalk()
    w.path = corner_path(radius_m)
    w.run(14.0)
    assert w.base.yaw == pytest.approx(0.5 * math.pi)  # round the corner
    assert w.out.state == "ok"
    assert all(s.level == Level.OK for s in w.out.checks)
    assert 0.05 < w.max_cross_mps < P.side_step_speed_mps, w.max_cross_mps


def test_a_track_that_jumps_is_no_side_step():
    w = walking()
    w.jump = (0.0, 0.6)  # the tracker re-locks 0.6 m to the side for one sample
    w.run(1.0)
    assert w.status().level == Level.OK


def test_the_cue_needs_a_velocity_and_a_handle_away_from_the_person():
    win = SpeedWindow(0.2)
    cue = SideStepCue(win, 0.3, 0.15)
    assert cue.cross_speed(0.0, (1.0, 0.0)) is None  # no samples
    for k in range(11):
        win.add(0.02 * k, 0.0, 0.05 * k)  # 2.5 m/s along +y
    assert cue.cross_speed(0.2, (1.0, 0.5)) is None  # a jump of the track, not a step
    win = SpeedWindow(0.2)
    cue = SideStepCue(win, 0.3, 0.15)
    for k in range(11):
        win.add(0.02 * k, 0.0, 0.008 * k)  # 0.4 m/s along +y
    assert cue.cross_speed(0.2, (1.0, 0.08)) == pytest.approx(0.4)  # handle ahead along +x
    assert cue.cross_speed(0.2, (-1.0, 0.08)) == pytest.approx(-0.4)
    assert cue.cross_speed(0.2, (0.0, 0.13)) is None  # at the handle: no direction
    assert cue.cross_speed(0.2, None) is None
    assert cue.condition(0.2, False, (1.0, 0.08)) and not cue.condition(0.2, False, None)
    assert cue.condition(0.2, True, None)  # no cue: holds what is
