"""The safety supervisor's core: each check trips, holds and releases as configured, the
state and the limit follow the worst check, bad inputs count as the safe side."""

from __future__ import annotations

import math

import pytest

from adaptive_guide.geometry import Pose2D
from adaptive_guide.params import load_yaml
from adaptive_guide.robot_description import PACKAGE_ROOT
from adaptive_guide.safety import Level, SafetySupervisor, SafetySupervisorParams
from adaptive_guide.safety.supervisor import (
    EE_POSE_TOPIC,
    HUMAN_TOPIC,
    ODOM_TOPIC,
    WRENCH_TOPIC,
)

P = load_yaml(SafetySupervisorParams, PACKAGE_ROOT / "config" / "safety_supervisor.yaml")
CONTENT = {ODOM_TOPIC, HUMAN_TOPIC, WRENCH_TOPIC, EE_POSE_TOPIC}
DT = 0.02  # the supervisor's period at 50 Hz


def timeout_of(name: str) -> float:
    """The shipped timeout_s of a source [s]."""
    return next(s.timeout_s for s in P.sources if s.name == name)


def ramp_steps_s(drop: float) -> float:
    """Time [s] for the limit to fall by ``drop`` at ramp_down_per_s, in whole periods."""
    return math.ceil(drop / (P.ramp_down_per_s * DT) - 1e-9) * DT


class World:
    """Every source at 50 Hz with settable content, the supervisor stepped after each feed."""

    def __init__(self, params: SafetySupervisorParams = P):
        self.sup = SafetySupervisor(params)
        self.t = 0.0
        self.silent: set[str] = set()  # topics not fed
        self.force = (0.0, 0.0, -15.0)  # the hand's pull [N]
        self.human = (-1.2, 0.0)  # Σ_H in base_link: 0.40 m behind the handle
        self.odom = Pose2D(1.0, 2.0, 0.5)
        self.sup.on_tracker_status(0.0, "tracking")
        self.out = None

    def run(self, duration_s: float):
        end = self.t + duration_s - 1e-9
        while self.t < end:
            self.t += DT
            for s in self.sup.p.sources:
                if s.topic not in self.silent and s.topic not in CONTENT:
                    self.sup.on_topic(s.topic, self.t)
            if ODOM_TOPIC not in self.silent:
                self.sup.on_odom(self.t, self.odom)
            if HUMAN_TOPIC not in self.silent:
                self.sup.on_human(self.t, self.human, "base_link")
            if WRENCH_TOPIC not in self.silent:
                self.sup.on_wrench(self.t, self.force)
            self.sup.on_ee_pose(self.t, (0.60, 0.0, 0.36), "arm_link0")  # handle at x = -0.80
            self.out = self.sup.step(self.t)
        return self.out

    def until(self, pred, max_s: float = 10.0) -> float:
        """Seconds until pred(out) holds (fails after max_s)."""
        t0 = self.t
        while not pred(self.run(DT)):
            assert self.t - t0 < max_s, f"not within {max_s} s: {self.out.state}"
        return self.t - t0


def walking() -> World:
    w = World()
    out = w.run(3.0)
    assert out.state == "ok" and out.alpha_limit == 1.0
    return w


def test_nothing_known_at_start_is_a_stop_with_every_reason():
    sup = SafetySupervisor(P)
    out = sup.step(0.0)
    assert out.alpha_limit == 0.0 and out.level == Level.STOP
    assert out.state.startswith("stop: no scan_front yet; no scan_rear yet; no odom yet")
    assert "no tracker status" in out.state


def test_all_fresh_walks_after_the_ramp_up():
    w = World()
    w.run(0.1)
    assert w.out.state == "ok"
    # the limit starts at 0 and climbs at ramp_up_per_s = 0.5 /s
    assert w.out.alpha_limit == pytest.approx(0.5 * 0.08, abs=1e-9)
    assert w.until(lambda o: o.alpha_limit == 1.0) == pytest.approx(1.92, abs=0.03)


def test_diagnostics_have_one_status_per_check():
    out = walking().out
    names = [c.name for c in out.checks]
    expected = [s.name for s in P.sources]
    expected += ["tracker_lost", "tracker_coasting", "grip_released", "person_stopped"]
    expected += ["person_side_step", "hand_force", "e_stop"]
    assert names == expected
    assert all(c.level == Level.OK and c.message == "ok" for c in out.checks)


def test_e_stop_stops_at_once_and_only_false_releases_it():
    w = walking()
    w.sup.on_e_stop(w.t, True)
    w.run(DT)
    assert w.out.state == "estop" and w.out.level == Level.ESTOP
    # the limit falls at ramp_down_per_s (50 /s: 1 -> 0 in one cycle; base_admittance's brake
    # bounds the deceleration)
    assert P.ramp_down_per_s * DT >= 1.0
    assert w.out.alpha_limit == 0.0
    w.run(60.0)  # no timeout releases it
    assert w.out.state == "estop" and w.out.alpha_limit == 0.0
    assert [c.message for c in w.out.checks if c.name == "e_stop"] == ["e_stop engaged"]
    w.sup.on_e_stop(w.t, False)
    w.run(DT)
    assert w.out.state == "ok" and w.out.alpha_limit == pytest.approx(0.01)
    assert w.until(lambda o: o.alpha_limit == 1.0) == pytest.approx(1.98, abs=0.03)


def test_a_silent_source_stops_after_its_timeout_and_releases_after_off_s():
    w = walking()
    w.silent = {"/scan_front"}
    t_stop = w.until(lambda o: o.level == Level.STOP)
    assert t_stop == pytest.approx(timeout_of("scan_front"), abs=2 * DT + 1e-9)  # 0.12 s
    assert w.out.state == "stop: scan_front silent"
    st = {c.name: c for c in w.out.checks}
    assert st["scan_front"].level == Level.STOP and st["scan_rear"].level == Level.OK
    assert w.until(lambda o: o.alpha_limit == 0.0) <= ramp_steps_s(1.0) + DT
    w.silent = set()
    assert w.until(lambda o: o.state == "ok") == pytest.approx(0.3, abs=2 * DT + 1e-9)  # off_s


def test_a_supervisor_lagging_the_clock_is_not_a_dropout_until_the_clock_timeout():
    """Every stream late at once (the supervisor's callbacks behind the clock on a loaded
    machine): no stop within clock_timeout_s; then, with nothing at all arriving, a stop."""
    w = walking()
    t_last = w.t
    w.silent = {s.topic for s in P.sources}
    t_stop = w.until(lambda o: o.level == Level.STOP)
    assert t_stop == pytest.approx(P.clock_timeout_s, abs=2 * DT + 1e-9)
    assert t_stop > max(timeout_of("scan_front"), timeout_of("odom")) + 0.2
    assert w.t - t_last > P.clock_timeout_s - 1e-9
    # the streams come back (their queued messages): ok again after off_s
    w.silent = set()
    assert w.until(lambda o: o.state == "ok", max_s=3.0) < 0.5


@pytest.mark.parametrize("topic", ["/base/virtual_torques", "/cmd_vel", "/human_pose"])
def test_a_node_gone_silent_is_named(topic):
    w = walking()
    w.silent = {topic}
    w.until(lambda o: o.level == Level.STOP, 1.0)
    name = next(s.name for s in P.sources if s.topic == topic)
    assert w.out.state == f"stop: {name} silent"


def test_garbage_counts_as_silence():
    w = walking()
    w.odom = Pose2D(math.nan, 0.0, 0.0)
    t = w.until(lambda o: o.level == Level.STOP, 1.0)
    assert t == pytest.approx(timeout_of("odom"), abs=2 * DT + 1e-9)
    assert w.out.state == "stop: odom silent"
    assert w.sup.on_odom(w.t, w.odom) is not None  # a reason to log
    assert w.sup.on_wrench(w.t, (math.inf, 0.0, 0.0)) is not None
    assert w.sup.on_human(w.t, (math.nan, 0.0), "base_link") is not None


def test_tracker_lost_stops_at_once_coasting_slows_after_on_s():
    w = walking()
    w.sup.on_tracker_status(w.t, "lost")
    w.run(DT)
    assert w.out.state == "stop: tracker lost"
    w.sup.on_tracker_status(w.t, "tracking")
    assert w.until(lambda o: o.state == "ok") == pytest.approx(0.5, abs=2 * DT + 1e-9)
    w.run(3.0)
    w.sup.on_tracker_status(w.t, "coasting")
    assert w.until(lambda o: o.level == Level.SLOW) == pytest.approx(1.0, abs=2 * DT + 1e-9)
    assert w.out.state == "slow: tracker coasting too long"
    assert w.until(lambda o: o.alpha_limit == pytest.approx(P.slow_alpha_limit)) <= 0.1
    w.run(5.0)
    assert w.out.alpha_limit == pytest.approx(0.3)  # holds the slow limit, no further
    w.sup.on_tracker_status(w.t, "searching")
    w.run(DT)
    assert w.out.state == "stop: tracker searching"  # the worst level's reasons only
    assert w.sup.on_tracker_status(w.t, "confused") is not None
    w.run(DT)
    assert w.out.state == "stop: tracker confused"


def test_grip_released_needs_both_a_slack_hand_and_the_person_away():
    w = walking()
    w.force = (0.3, 0.2, 0.0)  # hand slack, person still at 0.40 m from the handle
    w.run(1.0)
    assert w.out.state == "ok"
    w.force, w.human = (0.0, 0.0, -15.0), (-2.0, 0.3)  # pulled hard, far: no
    w.run(1.0)
    assert w.out.state == "ok"
    w.force = (0.3, 0.2, 0.0)  # slack and 1.24 m from the handle: let go
    assert w.until(lambda o: o.level == Level.STOP) == pytest.approx(0.2, abs=2 * DT + 1e-9)
    assert w.out.state == "stop: grip released"
    w.human = (-1.1, 0.1)  # back at the handle (regrasp walks up to it)
    assert w.until(lambda o: o.state == "ok") == pytest.approx(0.5, abs=2 * DT + 1e-9)


def test_grip_uses_the_measured_handle_and_a_person_in_odom():
    w = walking()
    w.force = (0.0, 0.0, 0.0)
    # Σ_H given in odom, 0.9 m behind the handle at x = -0.80 in base_link
    x, y = w.odom.transform_point(-1.7, 0.0)
    assert w.sup.on_human(w.t, (x, y), "odom") is None
    w.silent = {HUMAN_TOPIC}  # keep that odom position (the check's input_timeout_s: 0.5 s)
    w.run(0.3)
    st = {c.name: c for c in w.out.checks}
    assert st["grip_released"].level == Level.STOP  # (human_pose is silent by now as well)
    assert w.sup.on_human(w.t, (0.0, 0.0), "map") is not None


def test_hand_force_slows_with_value_and_time_hysteresis():
    w = walking()
    w.force = (-128.0, 0.0, 40.0)  # |f| = 134 N > 120 N
    w.run(DT)
    assert w.out.state == "slow: hand force over 120 N"
    t = w.until(lambda o: o.alpha_limit == pytest.approx(0.3))
    assert t == pytest.approx(ramp_steps_s(1.0 - 0.3) - DT, abs=DT + 1e-9)
    w.force = (-110.0, 0.0, 0.0)  # below the limit, above the release threshold: held
    w.run(3.0)
    assert w.out.level == Level.SLOW
    w.force = (-90.0, 0.0, 0.0)
    assert w.until(lambda o: o.state == "ok") == pytest.approx(1.0, abs=2 * DT + 1e-9)


def test_policy_off_disables_a_check():
    from dataclasses import replace

    from adaptive_guide.safety import CheckParams

    w = World(replace(P, tracker_lost=CheckParams("off", 0.0, 0.0)))
    w.sup.on_tracker_status(0.0, "lost")
    w.run(3.0)
    assert w.out.state == "ok"
    assert [c.message for c in w.out.checks if c.name == "tracker_lost"] == ["off"]


def test_time_running_back_does_not_release_a_stop():
    w = walking()
    w.sup.on_e_stop(w.t, True)
    w.run(1.0)
    w.t = 0.0  # a sim restart
    w.run(1.0)
    assert w.out.state == "estop" and w.out.alpha_limit == 0.0


def test_a_frozen_odom_resent_with_its_old_stamp_counts_as_silence():
    w = walking()
    sup, t = w.sup, w.t
    w.silent = {ODOM_TOPIC}  # the World's own odom off: fed stamped below
    stamp = 100.0
    for k in range(25):  # fresh stamps: alive
        stamp += DT
        assert sup.on_odom(t + k * DT, w.odom, stamp) is None
    frozen = stamp
    t0 = w.t = t + 25 * DT

    def feed_frozen(out_pred, max_s):
        while True:
            sup.on_odom(w.t, w.odom, frozen)  # held message: same stamp
            out = w.run(DT)
            if out_pred(out):
                return w.t - t0
            assert w.t - t0 < max_s, out.state

    assert feed_frozen(lambda o: o.state == "stop: odom silent", 1.0) == pytest.approx(
        timeout_of("odom"), abs=2 * DT + 1e-9
    )
    # two messages of one instant are no freeze; a stamp far in the past is a sim restart
    assert sup.on_topic("/x", 1.0, 5.0) and not sup.on_topic("/x", 1.0, 5.0)
    assert sup.on_topic("/x", 1.1, 5.02) and sup.on_topic("/x", 1.2, 0.5)
