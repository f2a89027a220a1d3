"""The supervisor's person_stopped check (safety/person_motion.py): a person who stands while the
base goes on stops the base; the start of a walk, a base that stops with the person, and a
person who walks again do not (or release it)."""

from __future__ import annotations

import math

import pytest
from test_safety_supervisor import DT, P

from adaptive_guide.geometry import Pose2D
from adaptive_guide.safety import Level, SafetySupervisor
from adaptive_guide.safety.person_motion import SpeedWindow, StanceCue
from adaptive_guide.safety.supervisor import EE_POSE_TOPIC, HUMAN_TOPIC, ODOM_TOPIC, WRENCH_TOPIC

CONTENT = {ODOM_TOPIC, HUMAN_TOPIC, WRENCH_TOPIC, EE_POSE_TOPIC}


class Walk:
    """Base and person along odom x at settable speeds [m/s]; Σ_H reported in base_link as the
    tracker does; every other source fresh; the supervisor stepped at 50 Hz."""

    def __init__(self):
        self.sup = SafetySupervisor(P)
        self.sup.on_tracker_status(0.0, "tracking")
        self.t, self.xb, self.xp = 0.0, 0.0, -1.2
        self.vb = self.vp = 0.0
        self.out = None

    def run(self, duration_s: float):
        end = self.t + duration_s - 1e-9
        while self.t < end:
            self.t += DT
            self.xb += self.vb * DT
            self.xp += self.vp * DT
            for s in P.sources:
                if s.topic not in CONTENT:
                    self.sup.on_topic(s.topic, self.t)
            base = Pose2D(self.xb, 0.0, 0.0)
            self.sup.on_odom(self.t, base)
            self.sup.on_human(self.t, base.inverse().transform_point(self.xp, 0.0), "base_link")
            self.sup.on_wrench(self.t, (-15.0, 0.0, 0.0))
            self.sup.on_ee_pose(self.t, (0.6, 0.0, 0.36), "arm_link0")
            self.out = self.sup.step(self.t)
        return self.out

    def status(self):
        return next(c for c in self.out.checks if c.name == "person_stopped")


def walking_together(speed_mps: float = 0.4) -> Walk:
    w = Walk()
    w.run(1.0)
    w.vb = w.vp = speed_mps
    w.run(3.0)
    assert w.status().level == Level.OK and w.out.state == "ok"
    return w


def test_a_person_who_stands_stops_the_base_until_they_walk_again():
    w = walking_together()
    w.vp = 0.0  # stands; the base goes on at 0.4 m/s
    t0 = w.t
    while w.status().level != Level.STOP:
        w.run(DT)
        assert w.t - t0 < 1.0
    # the window's speed falls below 0.12 m/s once 0.7 of it is past: 0.14 s + on_s
    assert w.t - t0 <= 0.7 * P.person_speed_window_s + P.person_stopped.on_s + 2 * DT
    assert w.out.alpha_limit == pytest.approx(0.0, abs=1e-9)
    assert "person stopped walking" in w.out.state
    w.vb = 0.0  # the base stops: the check holds while the person stands ...
    w.run(P.person_stopped_patience_s - 0.1)
    assert w.status().level == Level.STOP
    w.vp = 0.4  # walks again: released after the window sees it and off_s
    t1 = w.t
    while w.status().level != Level.OK:
        w.run(DT)
        assert w.t - t1 < 1.0
    assert w.t - t1 <= 0.5 * P.person_speed_window_s + P.person_stopped.off_s + 2 * DT


def test_patience_lets_the_base_try_again_and_a_standing_person_trips_it_again():
    w = walking_together()
    w.vp = 0.0
    w.run(0.5)
    w.vb = 0.0  # the base stops, the person stands and waits for the pull
    t0 = w.t
    while w.status().level != Level.OK:
        w.run(DT)
        assert w.t - t0 < P.person_stopped_patience_s + 1.0
    assert w.t - t0 >= P.person_stopped_patience_s
    w.vb = 0.3  # the base tries; the person still stands: stopped again, still armed
    w.run(0.5)
    assert w.status().level == Level.STOP


def test_the_start_of_a_walk_is_no_stop_the_base_goes_first():
    w = Walk()
    w.run(1.0)
    w.vb = 0.4  # the base leaves; the person follows 0.5 s later
    w.run(0.5)
    w.vp = 0.4
    w.run(3.0)
    assert w.status().level == Level.OK and w.out.alpha_limit == 1.0


def test_both_stopping_together_is_no_fault():
    w = walking_together()
    w.vb = w.vp = 0.0
    w.run(3.0)
    assert w.status().level == Level.OK


def test_after_a_release_it_needs_a_walk_again_before_it_can_trip():
    w = walking_together()
    w.vp = 0.0
    w.run(0.5)
    assert w.status().level == Level.STOP
    w.vb = 0.0
    w.run(1.0)
    w.vp = w.vb = 0.4
    w.run(0.5)  # released, disarmed
    assert w.status().level == Level.OK
    w.vp = 0.0  # stops again before arm_s of walking: the stance cue is not armed yet
    w.run(0.3)
    assert w.status().level == Level.OK
    w.vp = 0.4
    w.run(P.person_walk_arm_s + 0.5)
    w.vp = 0.0
    w.run(0.5)
    assert w.status().level == Level.STOP


def test_speed_window_speed_and_its_gaps():
    sw = SpeedWindow(0.2)
    assert sw.speed(0.0) is None
    for k in range(20):
        sw.add(0.02 * k, 0.3 * 0.02 * k, 0.0)
    assert sw.speed(0.38) == pytest.approx(0.3, rel=1e-9)
    assert sw.speed(0.38 + 0.25) is None  # the newest sample is older than a window
    sw.add(0.2, 5.0, 0.0)  # not newer: ignored
    assert sw.speed(0.38) == pytest.approx(0.3, rel=1e-9)
    sw.add(-5.0, 0.0, 0.0)  # time ran back: a fresh start
    assert sw.speed(-5.0) is None


def test_no_cue_holds_what_is():
    cue = StanceCue(0.2, 0.12, 0.2, 0.2, 1.0, 2.0)
    assert cue.condition(1.0, False) is False
    assert cue.condition(1.0, True) is True
    assert not math.isnan(cue.stopped_speed_mps)


def test_walking_up_to_a_standing_base_does_not_arm_it():
    w = walking_together()
    w.vp = 0.0
    w.run(0.5)
    w.vb = 0.0
    w.run(1.0)
    w.run(P.person_stopped_patience_s + 0.5)  # the patience releases it, still armed ...
    assert w.status().level == Level.OK
    w.vp = 0.4  # ... but the person walks up to the handle while the base stands: disarmed
    w.run(1.5)
    w.vb, w.vp = 0.3, 0.05  # the base goes, the person slows at the handle until pulled
    w.run(0.5)
    assert w.status().level == Level.OK
